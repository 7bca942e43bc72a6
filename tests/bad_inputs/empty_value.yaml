# expect: 2 :5:6: control.kp: expected a number >= 0 [N/m], got
# a key with no value
base: ../../configs/paper.yaml
control:
  kp:
