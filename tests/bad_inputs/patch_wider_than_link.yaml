# expect: 2 :5:10: pzt.width (0.03) must not exceed link.width (0.025): patch wider than the link
# a PZT patch wider than the link
base: ../../configs/paper.yaml
pzt:
  width: 0.03
