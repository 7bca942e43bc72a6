# config: YAML text -> validated fpm_params.  The one table of config keys
# (schema.c), the YAML node tree with positions (yaml_tree.c), the reader
# of fixed-shape files with the layer's messages (yaml_read.c), bases and
# --set (config.c), and the material library.
config_inc = include_directories('../../include/config')
# The material library: configs/materials.yaml, built in as a C array by
# tools/embed_text.c, so flexpm needs no data files; editing it rebuilds.
materials_yaml_h = custom_target('materials_yaml_h',
  input: meson.project_source_root() / 'configs' / 'materials.yaml',
  output: 'materials_yaml.h',
  command: [embed_text, 'fpm_materials_yaml', '@INPUT@', '@OUTPUT@'])
config_lib = static_library('fpm_config',
  files('config.c', 'schema.c', 'yaml_tree.c', 'yaml_read.c', 'materials.c'), materials_yaml_h,
  include_directories: config_inc,
  dependencies: [model_dep, yaml_dep])
config_dep = declare_dependency(link_with: config_lib, include_directories: config_inc,
  dependencies: [model_dep, yaml_dep])
