# study: a study file (problem + system + optimizer) -> the design problem
# as numbers for the optimizer (evaluate.c) -> evaluations recorded in
# study.db -> optimum.json and design.yaml (run.c), over MPI ranks for
# multistart (run_mpi.c).
study_inc = include_directories('../../include/study')
study_lib = static_library('fpm_study',
  files('study.c', 'cases.c', 'problem.c', 'problem_set.c', 'evaluate.c', 'study_eval.c', 'cases_json.c',
        'prices.c', 'gain_limits.c', 'run.c', 'run_mpi.c', 'cases_mpi.c', 'cases_threads.c', 'starts_threads.c',
        'mpi_work.c'),
  include_directories: study_inc,
  dependencies: [mpi_dep, threads_dep, config_dep, io_dep, opt_dep])
study_dep = declare_dependency(link_with: study_lib, include_directories: study_inc,
  dependencies: [mpi_dep, threads_dep, config_dep, io_dep, opt_dep])
