# expect: 2 :4:1: unknown section 'models' (known: base, manipulator
# a section name that does not exist
base: ../../configs/paper.yaml
models:
  modes: 3
