# Sweeps: the shipped stiffness sweep, point order, Latin hypercube, rows
# against independent simulations, failed points, re-optimization, units of
# work and segments.
test_sweep_exe = executable('test_sweep', 'test_sweep.c', dependencies: [flexpm_dep, dependency('cmocka')],
  include_directories: include_directories('../../src/sweep'))   # units of work: white box
test('sweep', test_sweep_exe,
  args: [meson.project_source_root()],
  suite: 'sweep',
  timeout: 600)
# Serial and mpirun -n 2 runs give identical outputs with the same segments;
# the materials re-optimized on 2 ranks are all feasible (skipped without MPI).
test('sweep_mpi', find_program('bash'),
  args: [files('test_sweep_mpi.sh'), flexpm_exe, meson.project_source_root(),
         mpi_dep.found() ? 'true' : 'false'],
  depends: flexpm_exe,
  suite: 'sweep',
  timeout: 600)
# A sweep's units on the threads of one process against one CPU: the same
# sweep.csv, sweep.json and points; an interrupted threaded sweep.
test('sweep_threads', find_program('bash'),
  args: [files('test_sweep_threads.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'sweep',
  timeout: 300)
# The spec of a Monte Carlo sweep: bad specs, the yield of a small Latin
# hypercube (exact counts, the Wilson interval), same seed -> same bytes.
test_spec_exe = executable('test_spec', 'test_spec.c', dependencies: [flexpm_dep, dependency('cmocka')])
test('spec', test_spec_exe, args: [meson.project_source_root()], suite: 'sweep', timeout: 120)
