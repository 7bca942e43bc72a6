# expect: 2 :4:10: control: expected a mapping of keys (kp, kd), got '5'
# a section that is a scalar
base: ../../configs/paper.yaml
control: 5
