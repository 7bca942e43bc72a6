# Library sources, one folder per stage (see README "Architecture").
subdir('model')
subdir('sim')
subdir('metrics')
subdir('study')
subdir('report')
cli_sources = files()
subdir('cli')
