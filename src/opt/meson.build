# opt: a problem as numbers (n variables, bounds, f and its gradient, m
# constraints and their Jacobian), scaling, multistart and the best point,
# over a table of drivers (NLopt, Ipopt).  It knows nothing of the
# manipulator: it uses base alone.
opt_inc = include_directories('../../include/opt')
opt_lib = static_library('fpm_opt',
  files('optimize.c', 'threads.c', 'kkt.c', 'driver_nlopt.c', 'driver_ipopt.c'),
  include_directories: opt_inc,
  dependencies: [base_dep, nlopt_dep, ipopt_dep, threads_dep])
opt_dep = declare_dependency(link_with: opt_lib, include_directories: opt_inc,
  dependencies: [base_dep, nlopt_dep, ipopt_dep])
