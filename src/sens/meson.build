flexpm_sources += files('design.c', 'embedded_sens.c', 'multipliers_sens.c', 'sens_run.c', 'gradcheck.c')
