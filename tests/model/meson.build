# Model layer: assumed modes and their integrals, kinematics, Jacobians,
# energies, equations-of-motion terms and inputs (src/model).
model_test_deps = [flexpm_dep, dependency('cmocka')]
foreach t : ['modes', 'kinematics', 'dynamics', 'inputs']
  exe = executable('test_model_' + t, 'test_' + t + '.c',
    dependencies: model_test_deps)
  test('model_' + t, exe, suite: 'model', timeout: 60)
endforeach
