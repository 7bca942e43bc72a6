flexpm_sources += files('settling.c')
