# expect: 2 :3:7: base: expected a file name, got a sequence
# base given as a sequence
base: [paper.yaml]
