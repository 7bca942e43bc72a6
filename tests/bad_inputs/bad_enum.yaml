# expect: 2 :5:10: model.gamma: expected one of: paper, exact, got 'exactly'
# a value that is not one of the choices
base: ../../configs/paper.yaml
model:
  gamma: exactly
