# The base layer: seeded random numbers and the normal quantile; the fast
# %.15g against printf's; TCP_NODELAY on loopback connections only.
test('random',
  executable('test_random', 'test_random.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 60)
test('numbers',
  executable('test_numbers', 'test_numbers.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 120)
test('sockets',
  executable('test_sockets', 'test_sockets.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 30)
