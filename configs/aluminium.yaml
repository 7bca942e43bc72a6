# aluminium.yaml — Fig. 4, dotted line, and the "no damping" curves of
# Figs. 5-8: flexible aluminium links (E = 73 GPa, r = 3), PD servo only,
# PZT feedback off.
base: paper.yaml

pzt:
  enabled: false                           # no damping
