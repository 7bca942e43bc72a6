# expect: 2 :5:13: link.material: expected a label of 1 to
# an empty material label
base: ../../configs/paper.yaml
link:
  material: ""
