# expect: 2 :5:7: control.kp: expected a number >= 0 [N/m], got '.inf'
# YAML's infinity
base: ../../configs/paper.yaml
control:
  kp: .inf
