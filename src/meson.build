# Library sources, one folder per stage (see README "Architecture").
subdir('model')
subdir('sim')
subdir('metrics')
subdir('study')
subdir('report')
subdir('sens')
cli_sources = files()
subdir('cli')
