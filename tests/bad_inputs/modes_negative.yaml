# expect: 2 :5:10: model.modes: expected an integer from 0 to 8, got '-1'
# a negative number of modes
base: ../../configs/paper.yaml
model:
  modes: -1
