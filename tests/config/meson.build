# Config layer: loading, --set, round trip, one test per error class.
test_config_exe = executable('test_config', 'test_config.c',
  include_directories: include_directories('../../src/config'),
  dependencies: [flexpm_dep, dependency('cmocka')])
test('config', test_config_exe,
  args: [meson.project_source_root() / 'configs'],
  suite: 'config')
