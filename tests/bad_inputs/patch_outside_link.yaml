# expect: 2 :5:7: pzt.a2 (0.25) must not exceed manipulator.link_length (0.200): patch outside the link
# a PZT patch that ends beyond the link tip
base: ../../configs/paper.yaml
pzt:
  a2: 0.25
