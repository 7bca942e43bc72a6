# expect: 2 :6:2: YAML syntax error: did not find expected key
# bad indentation
base: ../../configs/paper.yaml
model:
  modes: 3
 gamma: paper
