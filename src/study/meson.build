# study/: the config layer (YAML -> fpm_params) and the study loader (study + problem files).
flexpm_sources += files('config.c', 'schema.c', 'yaml_tree.c', 'study.c', 'study_schema.c')
# The material library: configs/materials.yaml, built in as a C array by
# tools/embed_text.c, so flexpm needs no data files; editing it rebuilds.
flexpm_sources += files('materials.c')
flexpm_sources += custom_target('materials_yaml_h',
  input: meson.project_source_root() / 'configs' / 'materials.yaml',
  output: 'materials_yaml.h',
  command: [embed_text, 'fpm_materials_yaml', '@INPUT@', '@OUTPUT@'])
flexpm_sources += files('evaluate.c')   # a study's design problem for the optimizer (flexpm/design.h)
flexpm_sources += files('run.c', 'run_mpi.c')   # a study end to end (flexpm/run.h), over MPI ranks
flexpm_sources += files('sweep.c', 'sweep_run.c', 'sweep_mpi.c')   # parameter sweeps (flexpm/sweep.h)
