# sweep: a sweep file (axes of values, ranges, materials) -> points ->
# rows of sweep.csv, sweep.json and sweep.db, each point simulated or
# re-optimized as a study, over MPI ranks.
sweep_inc = include_directories('../../include/sweep')
sweep_lib = static_library('fpm_sweep',
  files('sweep.c', 'sweep_units.c', 'sweep_run.c', 'sweep_threads.c', 'sweep_mpi.c', 'sweep_spec.c'),
  include_directories: sweep_inc,
  dependencies: [mpi_dep, study_dep])
sweep_dep = declare_dependency(link_with: sweep_lib, include_directories: sweep_inc,
  dependencies: [mpi_dep, study_dep])
