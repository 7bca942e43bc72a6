# expect: 2 :5:7: pzt.a1 (0.106) must be less than pzt.a2 (0.106)
# a PZT patch of zero length (a1 >= a2)
base: ../../configs/paper.yaml
pzt:
  a1: 0.106
