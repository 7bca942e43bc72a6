# servo_codesign.yaml — the optimum of the servo co-design
# (codesign_servo.yaml, Ipopt, 110 evaluations; docs/servo.md §7) as a
# config: configs/servo.yaml with the nine optimized values, copied from
# its design.yaml in the digits that read back exactly.  The design that
# configs/montecarlo_servo.yaml evaluates over a scatter of parts.
base: servo.yaml

control:
  kp: 2076978.1920382595                       # [N/m]
  kd: 1201.114926398034                        # [N s/m]
  ki: 74293496.76871283                        # [N/(m s)]
  derivative_filter_tau: 1.0000000005199584e-05   # [s]

pzt:
  kf: 4859.983560022102                        # [V s/m]
  a1: 0.1370336393797529                       # [m]
  a2: 0.19499999995949574                      # [m]

link:
  width: 0.02500000002082762                   # [m]
  thickness: 0.0036759552874474893             # [m]
