flexpm_sources += files('settling.c', 'peaks.c', 'metrics.c')
