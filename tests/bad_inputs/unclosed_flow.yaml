# expect: 2 YAML syntax error
# a flow sequence that is never closed
base: ../../configs/paper.yaml
manipulator:
  rail_angles_deg: [120, 270, 30
control:
  kp: 1
