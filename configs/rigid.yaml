# rigid.yaml — Fig. 4, solid line: the rigid-body model (r = 0), PD servo
# only.  Everything else is the paper's manipulator (paper.yaml).
base: paper.yaml

model:
  modes: 0                                 # rigid links

pzt:
  enabled: false                           # no link deflection to damp
