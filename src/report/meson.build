flexpm_sources += files('atomic.c', 'json.c', 'write_sim.c')
