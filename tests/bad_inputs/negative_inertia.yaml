# expect: 2 :5:21: manipulator.platform_inertia: expected a number > 0 [kg m^2] or auto, got '-1'
# a negative inertia (auto or a positive number)
base: ../../configs/paper.yaml
manipulator:
  platform_inertia: -1
