flexpm_sources += files('status.c', 'params.c', 'modes.c', 'chain.c', 'model.c', 'tangent.c')
