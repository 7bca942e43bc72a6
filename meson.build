# flexpm — design tool for structurally-flexible planar parallel manipulators.
project('flexpm', 'c',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.0.0',
  default_options: ['c_std=c11', 'warning_level=3', 'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments('-D_POSIX_C_SOURCE=200809L', language: 'c')

m_dep = cc.find_library('m')
# SUNDIALS ships no pkg-config file on Debian: its libraries are found by name.
sundials_deps = [m_dep]
foreach n : ['sundials_cvodes', 'sundials_nvecserial', 'sundials_sunmatrixdense',
             'sundials_sunlinsoldense']
  sundials_deps += cc.find_library(n)
endforeach
yaml_dep = dependency('yaml-0.1')
cjson_dep = dependency('libcjson')
# LAPACK is loaded when first needed (src/base/lapack.c): flexpm compiles
# against LAPACKE's header and does not link it; the tests that call
# LAPACK themselves link lapack_dep.
lapack_dep = [dependency('lapacke'), dependency('lapack')]
lapacke_headers = dependency('lapacke').partial_dependency(compile_args: true, includes: true)
dl_dep = dependency('dl')
nlopt_dep = dependency('nlopt')
ipopt_dep = dependency('ipopt')
sqlite_dep = dependency('sqlite3')
# MPI first in every link: Ipopt's MUMPS brings MPI stubs that must not win
# (libdmumps_seq exports stub MPI_Init and friends; linked after MPI, they lose).
mpi_dep = dependency('mpi', language: 'c', required: get_option('mpi'))
plplot_dep = dependency('plplot')   # figures of the reports (SVG driver)
threads_dep = dependency('threads') # rank 0's dispatcher, the sample worker, the cases' and starts' helpers

conf = configuration_data()
conf.set_quoted('FPM_VERSION', meson.project_version())
conf.set10('FPM_HAVE_MPI', mpi_dep.found())
configure_file(output: 'fpm_version.h', configuration: conf)
version_inc = include_directories('.')

subdir('tools')
# The layers, lowest first (docs/architecture.md): each folder of src/ is a
# static library that links only the layers below it, and sees only their
# interfaces (include/<layer>/flexpm/*.h), so an upward include fails here.
subdir('src')

# Everything: the command and the tests.  MPI first (see above).
flexpm_dep = declare_dependency(dependencies: [mpi_dep, report_dep, sweep_dep])

# flexpm-full has every command; flexpm, the one users run, has those of one
# run without MPI, NLopt, Ipopt and PLplot, and hands the others to
# flexpm-full (src/cli/main.c).
flexpm_full_exe = executable('flexpm-full', cli_sources, dependencies: flexpm_dep, install: true)
flexpm_exe = executable('flexpm', cli_lean_sources, c_args: '-DFPM_CLI_LEAN=1',
  dependencies: [config_dep, io_dep], include_directories: version_inc, install: true)

subdir('tests')
subdir('bench')
