# base: the status record, exact number text, the clock, input files and
# paths, loopback sockets without Nagle, LAPACK loaded on first use, the
# CPUs a process may use.  Below every other layer; depends on nothing of
# flexpm.
base_lib = static_library('fpm_base',
  files('status.c', 'numbers.c', 'clock.c', 'files.c', 'random.c', 'sockets.c',
        'lapack.c', 'cpus.c'),
  include_directories: [include_directories('../../include/base'), version_inc],
  dependencies: [m_dep, lapacke_headers, dl_dep, threads_dep])
base_dep = declare_dependency(link_with: base_lib,
  include_directories: [include_directories('../../include/base'), version_inc],
  dependencies: [m_dep, lapacke_headers, dl_dep, threads_dep])
