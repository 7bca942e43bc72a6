flexpm_sources += files('design.c', 'embedded_sens.c', 'multipliers_sens.c')
