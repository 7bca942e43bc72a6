flexpm_sources += files('dense.c', 'embedded.c', 'multipliers.c', 'driver.c', 'linearize.c', 'stability.c')
