# expect: 2 :4:1: base: duplicate key (first at line 3, column 1)
# two base keys
base: ../../configs/paper.yaml
base: ../../configs/paper.yaml
