# expect: 2 :5:20: manipulator.rail_angles_deg: expected a sequence of 3 finite numbers [deg], got '120'
# a scalar where a sequence is expected
base: ../../configs/paper.yaml
manipulator:
  rail_angles_deg: 120
