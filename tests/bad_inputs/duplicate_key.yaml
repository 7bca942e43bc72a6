# expect: 2 :6:3: model.modes: duplicate key (first at line 5, column 3)
# the same key twice in one section
base: ../../configs/paper.yaml
model:
  modes: 3
  modes: 2
