# One folder per layer, lowest first; each may use only those above it in
# this list (docs/architecture.md).
subdir('base')
subdir('model')
subdir('metrics')
subdir('sim')
subdir('io')
subdir('opt')
subdir('config')
subdir('study')
subdir('sweep')
subdir('report')
subdir('cli')   # the command: cli_sources, linked at the top level
