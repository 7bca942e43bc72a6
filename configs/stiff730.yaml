# stiff730.yaml — Fig. 4, dash-dot line: an imaginary material ten times
# stiffer than the aluminium alloy (E = 730 GPa) with the same density,
# r = 3, PD servo only, PZT feedback off.
base: paper.yaml

link:
  material: aluminium_x10                  # label only
  youngs_modulus: 730e9                    # [Pa] 10 x 73 GPa (Fig. 4 caption)

pzt:
  enabled: false                           # no damping
