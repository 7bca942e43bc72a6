# Optimization studies end to end: a verified optimum, three algorithms
# agreeing, kill/interrupt and resume, no overwrite of a recorded study.
test_optimize_exe = executable('test_optimize', 'test_optimize.c',
  dependencies: [flexpm_dep, dependency('cmocka')])
test('optimize', test_optimize_exe,
  args: [meson.project_source_root()],
  suite: 'optimize',
  timeout: 600)
# A multistart study serially and under mpirun -n 2 (skipped without MPI).
test('optimize_mpi', find_program('bash'),
  args: [files('test_optimize_mpi.sh'), flexpm_exe, meson.project_source_root(),
         mpi_dep.found() ? 'true' : 'false'],
  depends: flexpm_exe,
  suite: 'optimize',
  timeout: 600)
# A multistart study's starts on the threads of one process against one
# CPU: the same result files and study.db rows; killed, interrupted, resumed.
test('optimize_threads', find_program('bash'),
  args: [files('test_optimize_threads.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'optimize',
  timeout: 300)
# The prices of the active limits (optimum.json) against re-optimization
# with each limit relaxed by a small step.
test('prices',
  executable('test_prices', 'test_prices.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  args: [meson.project_source_root()],
  suite: 'optimize',
  timeout: 900)
# The co-design of the servo as built from a start near its optimum:
# SLSQP and Ipopt agree, the gains are off their bounds, and the sampled
# 10 kHz run of design.yaml settles (docs/servo.md §7).
test_optimize_servo_exe = executable('test_optimize_servo', 'test_optimize_servo.c',
  dependencies: [flexpm_dep, dependency('cmocka')])
test('optimize_servo', test_optimize_servo_exe,
  args: [meson.project_source_root()],
  suite: 'optimize',
  timeout: 600)
# Robust studies: cases against nominal studies, the worst-case aggregate's
# gradient at a switch, a scatter, the robust optimum in every scenario.
test('robust',
  executable('test_robust', 'test_robust.c', dependencies: [flexpm_dep, dependency('cmocka')],
    include_directories: include_directories('../../src/study')),   # cases_threads.h: white box
  args: [meson.project_source_root()],
  suite: 'optimize',
  timeout: 600)
# A robust study serially and under mpirun -n 2, its cases shared over the
# ranks (skipped without MPI).
test('robust_mpi', find_program('bash'),
  args: [files('test_robust_mpi.sh'), flexpm_exe, meson.project_source_root(),
         mpi_dep.found() ? 'true' : 'false'],
  depends: flexpm_exe,
  suite: 'optimize',
  timeout: 600)
