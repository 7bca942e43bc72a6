subdir('config')
subdir('physics')
subdir('model')
