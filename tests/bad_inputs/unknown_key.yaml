# expect: 2 :5:3: model.bogus: unknown key (the keys of model are:
# a key that its section does not have
base: ../../configs/paper.yaml
model:
  bogus: 1
