# metrics: metric names, settling-band and KS peak accumulators, and the
# metrics that need no simulation, with gradients.
metrics_inc = include_directories('../../include/metrics')
metrics_lib = static_library('fpm_metrics',
  files('settling.c', 'peaks.c', 'metrics.c'),
  include_directories: metrics_inc,
  dependencies: [model_dep])
metrics_dep = declare_dependency(link_with: metrics_lib, include_directories: metrics_inc,
  dependencies: [model_dep])
