# Metrics layer: the KS peak aggregates against their definition in long
# double, on both sides of the one-exponential pair's limit.
test('peaks',
  executable('test_peaks', 'test_peaks.c', dependencies: [flexpm_dep, dependency('cmocka')]),
  suite: 'metrics', timeout: 30)
