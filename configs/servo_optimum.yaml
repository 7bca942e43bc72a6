# servo_optimum.yaml — the nominal optimum of the servo co-design
# (configs/codesign_servo.yaml, docs/servo.md §7) as a config: the design
# that settles fastest on the 2 mm / 10 ms move along X from the home pose,
# with the platform alone.  Values rounded to 5 significant digits from
# results/codesign_servo/design.yaml as of 2026-12-22; since 2026-12-25
# (the Jacobian kept across the clamps' restarts) Ipopt ends 0.16 % higher
# in k_f (4865) and 3e-4 relative or less in the others, within its
# tolerance (the objective 1.3e-6 apart), and this design stays as it
# was.  The robust co-design (configs/codesign_robust.yaml) starts here and
# compares its optimum with this one over every move it must make.
base: servo.yaml

control:
  kp: 2.0770e6                 # [N/m]
  kd: 1201.1                   # [N s/m]
  ki: 7.4293e7                 # [N/(m s)]
  derivative_filter_tau: 1e-5  # [s] on the lower bound of the study

pzt:
  kf: 4860.0                   # [V s/m]
  a1: 0.13703                  # [m]
  a2: 0.195                    # [m] on the upper bound (5 mm from the joint)

link:
  width: 0.025                 # [m] on the lower bound (the patch width)
  thickness: 0.0036760         # [m]
