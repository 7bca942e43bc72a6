# cli: the flexpm command: a command table, argument parsing, wiring of the
# layers; no physics.
cli_sources = files('main.c', 'args.c', 'cmd_simulate.c', 'cmd_modes.c', 'cmd_config.c', 'cmd_gradcheck.c', 'cmd_optimize.c', 'cmd_sweep.c', 'cmd_report.c', 'cmd_reproduce.c', 'signals.c', 'mpi.c')
