flexpm_sources += files('atomic.c', 'write_sim.c')
