# Study loader: the shipped studies, --set routing, the source text, and one
# test per class of bad study or problem file.
test_study_exe = executable('test_study', 'test_study.c',
  dependencies: [flexpm_dep, dependency('cmocka')])
test('study', test_study_exe,
  args: [meson.project_source_root()],
  suite: 'study')
