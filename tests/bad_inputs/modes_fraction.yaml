# expect: 2 :5:10: model.modes: expected an integer from 0 to 8, got '3.5'
# a fractional number of modes
base: ../../configs/paper.yaml
model:
  modes: 3.5
