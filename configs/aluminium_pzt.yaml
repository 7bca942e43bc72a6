# aluminium_pzt.yaml — Figs. 5-10, "active damping": aluminium links
# (r = 3) with the PD servo and the L-type PZT feedback of Eq. (32) on.
# This equals paper.yaml; it names the case explicitly.
base: paper.yaml

pzt:
  enabled: true                            # active damping (Figs. 5-10)
