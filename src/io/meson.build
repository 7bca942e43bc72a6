# io: every result file is written here — the all-or-nothing atomic commit,
# exact JSON, the simulation's trajectory.csv and summary.json, and the
# SQLite case recorder (study.db, sweep.db).
io_inc = include_directories('../../include/io')
io_lib = static_library('fpm_io',
  files('atomic.c', 'claim.c', 'json.c', 'csv.c', 'write_sim.c', 'recorder.c'),
  include_directories: io_inc,
  dependencies: [sim_dep, cjson_dep, sqlite_dep])
io_dep = declare_dependency(link_with: io_lib, include_directories: io_inc,
  dependencies: [sim_dep, cjson_dep, sqlite_dep])
