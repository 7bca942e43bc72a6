# Faults: optimizers in a failing region, SIGKILL at random moments and
# resume, a full disk, byte-identical reruns (test_faults.sh).
test('faults', find_program('bash'),
  args: [files('test_faults.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'faults',
  is_parallel: false,
  timeout: 900)
# Hostile input and unlucky timing: damaged databases and results, FIFOs,
# immutable files, long paths, signals at bad moments, concurrent runs
# (test_hostile.sh; one case per class of attack).
test('hostile', find_program('bash'),
  args: [files('test_hostile.sh'), flexpm_exe, meson.project_source_root(),
         mpi_dep.found() ? 'true' : 'false'],
  depends: flexpm_exe,
  suite: 'faults',
  is_parallel: false,
  timeout: 600)
