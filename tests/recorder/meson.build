# Case recorder (src/io/recorder.c): round trip, lookup, metadata, open
# errors, busy and full databases, and a study killed with SIGKILL.
test('recorder',
  executable('test_recorder', 'test_recorder.c',
    dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'io', timeout: 60)
# Result files written whole or not at all (src/io/atomic.c): group commit,
# abort, a file-size limit, a directory in the way.
test('atomic',
  executable('test_atomic', 'test_atomic.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'io', timeout: 30)
