# model: parameters, assumed modes, kinematics, dynamics, servo and PZT
# inputs, and the design-parameter table: pure functions of fpm_params.
model_inc = include_directories('../../include/model')
model_lib = static_library('fpm_model',
  files('params.c', 'design.c', 'modes.c', 'chain.c', 'model.c', 'tangent.c', 'servo.c'),
  include_directories: model_inc,
  dependencies: [base_dep])
model_dep = declare_dependency(link_with: model_lib, include_directories: model_inc,
  dependencies: [base_dep])
