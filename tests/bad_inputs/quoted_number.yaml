# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got '"100"' (a quoted string)
# a number in quotes is a string
base: ../../configs/paper.yaml
control:
  kp: "100"
