# Optimizer layer: fpm_optimize (scaling, multistart, best point) and its
# two drivers, NLopt and Ipopt.
flexpm_sources += files('optimize.c', 'driver_nlopt.c', 'driver_ipopt.c')

# The top-level meson.build defines opt_deps before subdir('src') and links
# libflexpm with it.  Appending is harmless if it already lists them (meson
# de-duplicates).  When MPI is added, it must come BEFORE ipopt in the
# library's dependencies: libdmumps_seq exports stub MPI_* symbols
# (TOOLCHAIN.md section 3, "Ipopt + MPI symbol clash").
if not is_variable('opt_deps')
  opt_deps = []
endif
opt_deps += [dependency('nlopt'), dependency('ipopt')]
flexpm_sources += files('recorder.c')   # the SQLite case recorder (flexpm/recorder.h)
