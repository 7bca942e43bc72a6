# Optimizer layer on analytic problems with known optima: every algorithm,
# bounds, constraints, scaling, failed evaluations, stops, bad arguments,
# multistart.
test('opt',
  executable('test_opt', 'test_opt.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'opt', timeout: 120)
