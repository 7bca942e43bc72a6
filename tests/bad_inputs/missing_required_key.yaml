# expect: 2 missing_required_key.yaml: control.kd: missing required value (a number >= 0 [N s/m])
# a complete config without base: that omits control.kd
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
  platform_side: 0.100                     # [m] s, regular triangle (Table I)
  platform_vertex_angles_deg: [-30, 90, 210]  # [deg] phi_i in the platform frame (docs/model.md §1)
  slider_mass: 0.2                         # [kg] m_s (Table II)
  platform_mass: 0.2                       # [kg] m_p (Table II)
  platform_inertia: auto                   # [kg m^2] I_p; auto = m_p s^2/12 (docs/model.md §2)

link:
  material: aluminium                      # label only (Table II: aluminium alloy)
  density: 2770                            # [kg/m^3] (Table II)
  youngs_modulus: 73e9                     # [Pa] E (Table II: 73 GPa)
  width: 0.025                             # [m] b (Table II: 25 mm)
  thickness: 0.0015                        # [m] h (Table II: 1.5 mm)

model:
  modes: 3                                 # assumed modes r per link, 0 = rigid (paper: r = 3)
  kinetic_energy: paper                    # paper: Eq. (16) as printed | full (docs/model.md §2)
  gamma: paper                             # paper: (j + 1/4) pi | exact: tan g = tanh g (docs/model.md §2)
  formulation: embedded                    # embedded: independent coordinates | multipliers: Eq. (18)
  baumgarte: 0                             # [1/s] constraint stabilization, multipliers only

control:
  kp: 10000                                # [N/m] k_p, Eq. (31) (Table III)

pzt:
  enabled: true                            # L-type feedback, Eq. (32): the paper's active damping
  kf: 1500                                 # [V s/m] k_f (Table III)
  a1: 0.056                                # [m] patch start from B_i (docs/model.md §3)
  a2: 0.106                                # [m] patch end from B_i, 50 mm patch (docs/model.md §3)
  v_max: 200                               # [V] saturation (docs/model.md §3)
  saturate: true                           # clamp V to +-v_max (docs/model.md §3)
  youngs_modulus: 69e9                     # [Pa] E_p (Table II: 69 GPa)
  d31: 179e-12                             # [m/V] d_31 (Table II)
  width: 0.025                             # [m] b_p (Table II: 25 mm)
  thickness: 0.00075                       # [m] t_p (Table II: 0.75 mm)

trajectory:
  home_x: 0                                # [m] home pose x_p (docs/model.md §1)
  home_y: 0                                # [m] home pose y_p (docs/model.md §1)
  home_phi_deg: 10                         # [deg] home orientation phi (docs/model.md §1)
  stroke: 0.002                            # [m] x_f of Eq. (35): 2 mm (docs/model.md §4)
  duration: 0.010                          # [s] t_f of Eq. (35): 10 ms (docs/model.md §4)
  direction_deg: 0                         # [deg] the move is along X (docs/model.md §4)

simulation:
  horizon: 0.100                           # [s] 100 ms (docs/model.md §4)
  rtol: 1e-8                               # relative tolerance of the integrator
  atol: 1e-12                              # absolute tolerance of the integrator
  output_dt: 1e-4                          # [s] output sample interval
  max_steps: 100000                        # integrator steps per output interval

metrics:
  settle_band: 20e-6                       # [m] 20 um settling band, 1 % of the stroke (docs/model.md §4)
