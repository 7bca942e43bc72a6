# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got '12abc'
# a number with trailing garbage
base: ../../configs/paper.yaml
control:
  kp: 12abc
