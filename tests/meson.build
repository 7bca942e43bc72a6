subdir('config')
subdir('physics')
subdir('model')
subdir('cli')
