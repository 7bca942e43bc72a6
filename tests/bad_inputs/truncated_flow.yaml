# expect: 2 YAML syntax error
# configs/paper.yaml cut in the middle of a flow sequence
# paper.yaml — the manipulator of Kang & Mills (Robotica 2002) with the
# defaults of docs/model.md: aluminium links, r = 3 assumed modes,
# PD servo and L-type PZT feedback on.  Every key is given here; the case
# configs (rigid, aluminium, stiff730, aluminium_pzt) name it as their base.
# Units are SI; keys ending in _deg are in degrees.

manipulator:
  rail_angles_deg: [120, 27