# Case recorder (src/io/recorder.c): round trip, lookup, metadata, open
# errors, busy and full databases, and a study killed with SIGKILL.
test('recorder',
  executable('test_recorder', 'test_recorder.c',
    dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'io', timeout: 60)
