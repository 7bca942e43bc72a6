subdir('config')
subdir('physics')
