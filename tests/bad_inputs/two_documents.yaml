# expect: 2 :6:1: a second YAML document starts here (one is allowed)
# more than one document
base: ../../configs/paper.yaml
control:
  kp: 1
---
control:
  kd: 1
