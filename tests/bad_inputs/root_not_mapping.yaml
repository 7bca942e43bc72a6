# expect: 2 :3:1: expected a mapping of sections (base, manipulator
# a document that is a sequence
- 1
- 2
