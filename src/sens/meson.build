flexpm_sources += files('design.c', 'embedded_sens.c')
