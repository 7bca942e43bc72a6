# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got '010'
# octal-looking leading zero
base: ../../configs/paper.yaml
control:
  kp: 010
