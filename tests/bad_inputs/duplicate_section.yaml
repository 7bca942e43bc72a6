# expect: 2 :8:1: model: duplicate section (first at line 4, column 1)
# the same section twice
base: ../../configs/paper.yaml
model:
  modes: 3
control:
  kp: 1
model:
  modes: 2
