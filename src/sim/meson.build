# sim: the CVODES driver, the two formulations with their tangents and
# forward sensitivities, linearization and stability margins, gradcheck.
sim_inc = include_directories('../../include/sim')
sim_lib = static_library('fpm_sim',
  files('dense.c', 'embedded.c', 'embedded_sens.c', 'multipliers.c', 'multipliers_sens.c',
        'driver.c', 'samples.c', 'newton.c', 'nls_sens.c', 'vector.c', 'sampled.c', 'sensitivity.c', 'linearize.c', 'stability.c', 'loop.c',
        'gradcheck.c'),
  include_directories: sim_inc,
  dependencies: [metrics_dep, sundials_deps, threads_dep])
sim_dep = declare_dependency(link_with: sim_lib, include_directories: sim_inc,
  dependencies: [metrics_dep, sundials_deps, threads_dep])
