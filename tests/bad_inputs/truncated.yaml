# expect: 2 :15:1: YAML syntax error: could not find expected ':'
# configs/paper.yaml cut in the middle of a key of the manipulator mapping
# paper.yaml — the manipulator of Kang & Mills (Robotica 2002) with the
# defaults of docs/model.md: aluminium links, r = 3 assumed modes,
# PD servo and L-type PZT feedback on.  Every key is given here; the case
# configs (rigid, aluminium, stiff730, aluminium_pzt) name it as their base.
# Units are SI; keys ending in _deg are in degrees.

manipulator:
  rail_angles_deg: [120, 270, 30]          # [deg] rail directions alpha_i (Table I)
  rail_offset: 0.400                       # [m] D, rail start A_i = -D a_i (docs/model.md §1)
  rail_stroke: 0.400                       # [m] slider travel rho_i in [0, stroke] (Table I)
  link_length: 0.200                       # [m] l (Table I)
  platf