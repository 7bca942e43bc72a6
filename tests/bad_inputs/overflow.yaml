# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got '1e999'
# a number that overflows a double
base: ../../configs/paper.yaml
control:
  kp: 1e999
