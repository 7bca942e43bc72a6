# stiff730.yaml — Fig. 4, dash-dot line: an imaginary material ten times
# stiffer than the aluminium alloy (E = 730 GPa) with the same density,
# r = 3, PD servo only, PZT feedback off.
base: paper.yaml

link:
  material: aluminium_730                  # configs/materials.yaml: E = 730 GPa, 10 x 73 GPa (Fig. 4 caption)

pzt:
  enabled: false                           # no damping
