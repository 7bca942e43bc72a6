# The base layer: seeded random numbers and the normal quantile; the fast
# %.15g against printf's; TCP_NODELAY on loopback connections only; the
# CPUs a process may use; LAPACK loaded on first use.
test('random',
  executable('test_random', 'test_random.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 60)
test('numbers',
  executable('test_numbers', 'test_numbers.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 120)
test('sockets',
  executable('test_sockets', 'test_sockets.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 30)
test('cpus',
  executable('test_cpus', 'test_cpus.c', dependencies: [base_dep, dependency('cmocka')]),
  suite: 'base', timeout: 30)
# LAPACK on first use: the test links base alone, so that only the loader
# can bring LAPACK in; lapack_missing is the loader built to look for a
# library that does not exist.
lapack_missing = executable('lapack_missing', 'lapack_missing.c', '../../src/base/lapack.c',
  c_args: '-DFPM_LAPACKE_SONAME="libfpm-no-such-lapacke.so.0"',
  include_directories: include_directories('../../include/base'),
  dependencies: [lapacke_headers, dl_dep, threads_dep])
test('lapack',
  executable('test_lapack', 'test_lapack.c', dependencies: [base_dep, dependency('cmocka')]),
  args: [flexpm_exe, lapack_missing], suite: 'base', timeout: 30)
