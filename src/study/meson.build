# study/: the config layer (YAML -> fpm_params) and the study loader (study + problem files).
flexpm_sources += files('config.c', 'schema.c', 'yaml_tree.c', 'files.c', 'study.c', 'study_schema.c')
flexpm_sources += files('evaluate.c')   # a study's design problem for the optimizer (flexpm/design.h)
flexpm_sources += files('run.c')   # a study end to end (flexpm/run.h)
