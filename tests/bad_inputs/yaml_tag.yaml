# expect: 2 :5:7: YAML tags are not supported
# an explicit tag
base: ../../configs/paper.yaml
control:
  kp: !!float 1
