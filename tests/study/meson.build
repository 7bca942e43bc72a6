# Study loader: the shipped studies, --set routing, the source text, and one
# test per class of bad study or problem file.
test_study_exe = executable('test_study', 'test_study.c',
  dependencies: [flexpm_dep, dependency('cmocka')])
test('study', test_study_exe,
  args: [meson.project_source_root()],
  suite: 'study')
# The serial numbering of study.db after starts on threads (white box).
test('start_order',
  executable('test_start_order', 'test_start_order.c',
    dependencies: [flexpm_dep, dependency('cmocka'), dependency('sqlite3')],
    include_directories: include_directories('../../src/study')),
  suite: 'study')
