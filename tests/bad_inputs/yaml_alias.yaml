# expect: 2 :6:7: YAML aliases are not supported
# anchors and aliases
base: ../../configs/paper.yaml
control:
  kp: &k 1
  kd: *k
