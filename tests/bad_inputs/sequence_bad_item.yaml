# expect: 2 :5:26: manipulator.rail_angles_deg (item 2): expected a finite number [deg], got 'abc'
# a sequence with a non-number item
base: ../../configs/paper.yaml
manipulator:
  rail_angles_deg: [120, abc, 30]
