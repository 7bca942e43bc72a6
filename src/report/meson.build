# report: reads results directories only (and simulates designs again
# where a figure needs a trajectory) -> self-contained HTML + Markdown +
# SVG figures drawn with PLplot; the paper reproduction.
report_inc = include_directories('../../include/report')
# Where PLplot's drivers are, for the message about a bad PLPLOT_DRV_DIR.
plplot_drvdir = plplot_dep.get_variable(pkgconfig: 'drvdir', default_value: 'its drivers folder')
report_lib = static_library('fpm_report',
  files('report.c', 'helpers.c', 'figure.c', 'doc.c', 'trace.c', 'plots.c', 'report_front.c',
        'report_robust.c', 'report_yield.c',
        'report_sim.c', 'report_opt.c', 'report_sweep.c', 'reproduce.c'),
  include_directories: report_inc,
  c_args: ['-DFPM_PLPLOT_DRVDIR="' + plplot_drvdir + '"'],
  dependencies: [config_dep, io_dep, opt_dep, plplot_dep])
report_dep = declare_dependency(link_with: report_lib, include_directories: report_inc,
  dependencies: [config_dep, io_dep, opt_dep, plplot_dep])
