# Optimization studies end to end: a verified optimum, three algorithms
# agreeing, kill/interrupt and resume, no overwrite of a recorded study.
test_optimize_exe = executable('test_optimize', 'test_optimize.c',
  dependencies: [flexpm_dep, dependency('cmocka')])
test('optimize', test_optimize_exe,
  args: [meson.project_source_root()],
  suite: 'optimize',
  timeout: 600)
