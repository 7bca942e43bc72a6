# The base layer: seeded random numbers and the normal quantile; the fast
# %.15g against printf's.
test('random',
  executable('test_random', 'test_random.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 60)
test('numbers',
  executable('test_numbers', 'test_numbers.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'base', timeout: 120)
