# The base layer: seeded random numbers and the normal quantile.
test('random',
  executable('test_random', 'test_random.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 60)
