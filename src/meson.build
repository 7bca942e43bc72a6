fs = import('fs')
# Library sources, one folder per stage (see README "Architecture").
subdir('model')
subdir('sim')
subdir('metrics')
subdir('study')
subdir('report')
subdir('sens')
if fs.exists('opt/meson.build')
  subdir('opt')
endif
cli_sources = files()
subdir('cli')
