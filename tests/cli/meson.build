# End-to-end and bad-input tests of the flexpm command line (test_cli.sh);
# the bad-input catalogue is tests/bad_inputs/*.yaml.
test('cli', find_program('bash'),
  args: [files('test_cli.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'cli',
  timeout: 300)
