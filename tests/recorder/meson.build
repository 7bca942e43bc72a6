# Case recorder (src/opt/recorder.c): round trip, lookup, metadata, open
# errors, busy and full databases, and a study killed with SIGKILL.
# Built only once src/opt is part of the library (src/meson.build), which
# is where recorder.c is compiled.
if fs.exists(meson.project_source_root() / 'src' / 'opt' / 'meson.build')
  test('recorder',
    executable('test_recorder', 'test_recorder.c',
      dependencies: [flexpm_dep, dependency('cmocka')]),
    suite: 'opt', timeout: 60)
endif
