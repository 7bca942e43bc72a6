# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got a mapping
# a mapping where a number is expected
base: ../../configs/paper.yaml
control:
  kp: {a: 1}
