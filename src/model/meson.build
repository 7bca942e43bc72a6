flexpm_sources += files('params.c', 'modes.c', 'chain.c', 'model.c', 'tangent.c')
