# cli: the flexpm command: a command table, argument parsing, wiring of the
# layers; no physics.
# The commands of one run, in both builds (main.c says why there are two).
cli_lean_sources = files('main.c', 'args.c', 'cmd_simulate.c', 'cmd_modes.c', 'cmd_config.c', 'cmd_gradcheck.c', 'signals.c')
cli_sources = cli_lean_sources + files('cmd_optimize.c', 'cmd_sweep.c', 'cmd_report.c', 'cmd_reproduce.c', 'mpi.c')
