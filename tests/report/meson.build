# Reports: the figure and document writers (unit), and every kind of
# report end to end, parsed, checked for escaping, rendered by Chromium.
test_figure_exe = executable('test_figure', 'test_figure.c',
  include_directories: include_directories('../../src/report'),
  dependencies: [flexpm_dep, dependency('cmocka')])
test('figure', test_figure_exe, suite: 'report', timeout: 60)
test('report', find_program('bash'),
  args: [files('test_report.sh'), flexpm_exe, meson.project_source_root()],
  depends: flexpm_exe,
  suite: 'report',
  timeout: 600)
# The tangents of the two kinds of front against the fronts' own slopes
# (two small sweeps of the gains study at tight optimizer tolerances).
test_front_exe = executable('test_front', 'test_front.c',
  include_directories: include_directories('../../src/report'),
  dependencies: [flexpm_dep, dependency('cmocka')])
test('front', test_front_exe, args: [meson.project_source_root()], suite: 'report', timeout: 300)
