# codesign_servo.yaml — study: co-design of the servo as built.  The patch
# (a1, a2), the PID gains (kp, kd, ki), the derivative filter, the PZT gain
# and the link cross-section together, on configs/servo.yaml: the paper's
# manipulator on a 10 kHz axis with its loop delay, current loop, force
# limit, rail friction and cable drag (problems/codesign_servo.yaml
# explains the bounds and limits).  The system keeps the paper's r = 3.
# Check the optimum on the sampled controller:
#   flexpm simulate results/codesign_servo/design.yaml --set control.sample_rate=10000
# Paths are relative to this file.

study:
  name: codesign_servo
  system: servo.yaml                           # the axis, the move, the metrics
  problem: ../problems/codesign_servo.yaml     # variables, objective, constraints

optimizer:
  algorithm: IPOPT                       # interior point (converges here in ~110 evaluations;
                                         # SLSQP from this start spends 120 and stops 0.1 V
                                         # over the voltage limit, docs/servo.md §7)
  xtol_rel: 1e-4                         # relative step on the scaled variables
  ftol_rel: 1e-8                         # relative change of the objective
  max_evals: 160                         # simulations (with sensitivities) per start
