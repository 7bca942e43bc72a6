# expect: 2 :5:10: model.modes: expected an integer from 0 to 8, got '9'
# more assumed modes than supported
base: ../../configs/paper.yaml
model:
  modes: 9
