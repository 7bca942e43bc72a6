# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got 'nan'
# strtod's not-a-number
base: ../../configs/paper.yaml
control:
  kp: nan
