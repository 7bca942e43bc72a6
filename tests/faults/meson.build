# Faults: optimizers in a failing region, SIGKILL at random moments and
# resume, a full disk, byte-identical reruns (test_faults.sh).
test('faults', find_program('bash'),
  args: [files('test_faults.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'faults',
  is_parallel: false,
  timeout: 900)
