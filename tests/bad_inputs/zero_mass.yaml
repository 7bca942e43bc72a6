# expect: 2 :5:16: manipulator.slider_mass: expected a number > 0 [kg], got '0'
# a zero mass
base: ../../configs/paper.yaml
manipulator:
  slider_mass: 0
