# sweep_stiffness.yaml — Figure 4's comparison as one sweep: the rigid model
# (r = 0), the paper's 73 GPa aluminium links, the imaginary 730 GPa links,
# and a logarithmic range of Young's modulus between them (9 values, both
# ends included), all at the same density, PD servo only (aluminium.yaml:
# the "no damping" case of Figs. 4-8).
#
#   flexpm sweep configs/sweep_stiffness.yaml     # results/stiffness/sweep.csv
#
# Paths are relative to this file.

sweep:
  name: stiffness
  system: aluminium.yaml                 # 73 GPa links, r = 3, PZT off

axes:
  - key: link.youngs_modulus             # [Pa]
    rigid: true                          # the rigid model as the first case
    range: {from: 73e9, to: 730e9, count: 9, spacing: log}
