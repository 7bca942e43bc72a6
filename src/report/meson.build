flexpm_sources += files('figure.c', 'doc.c', 'trace.c', 'plots.c',
                        'report.c', 'report_sim.c', 'report_opt.c', 'report_sweep.c',
                        'reproduce.c')
