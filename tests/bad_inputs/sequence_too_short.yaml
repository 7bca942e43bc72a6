# expect: 2 :5:20: manipulator.rail_angles_deg: expected a sequence of 3 finite numbers [deg], got a sequence of 2 items
# a sequence of the wrong length
base: ../../configs/paper.yaml
manipulator:
  rail_angles_deg: [120, 270]
