# study/: the config layer (YAML -> fpm_params).
flexpm_sources += files('config.c', 'schema.c', 'yaml_tree.c')
