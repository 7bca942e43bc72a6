# expect: 2 :5:16: manipulator.link_length: expected a number > 0 [m], got '-0.2'
# a negative length
base: ../../configs/paper.yaml
manipulator:
  link_length: -0.2
