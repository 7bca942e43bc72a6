# pareto_weights.yaml — settling against residual vibration on the servo
# as built: the servo co-design (codesign_servo.yaml: patch, PID gains,
# derivative filter, PZT gain and link cross-section, Ipopt) re-optimized
# for weights of the residual term w_R = 1, 2, 4 (the settling surrogate
# keeps weight 1).  A weighted-sum front: at each point the
# optimum trades settling surrogate S against residual R at the slope
# dS/dR = -(w_R / s_R) / (w_S / s_S), which the report draws as a tangent,
# and marks the points no other point beats in both.
#
#   flexpm sweep configs/pareto_weights.yaml     # results/pareto_weights/
#
# The first point is the co-design itself (from the study's own start,
# 110 evaluations); each next weight starts from the last one's optimum
# (45 and 159 evaluations): 314 in all, about 5.5 minutes of CPU.  The servo's loop
# delay holds k_p and k_d on the stability margin but leaves them free to
# slide along it: a heavier residual weight buys less residual with a
# little more damping (k_d), PZT gain and link thickness, for a slower
# settling (docs/sweeps.md, "Fronts").  (On the ideal PD of the gains
# study the optimum is a vertex, k_p and k_d on their bounds and k_f on
# the voltage limit, and no weight moves it.)
#
# Paths are relative to this file.

sweep:
  name: pareto_weights
  system: servo.yaml
  reoptimize: codesign_servo.yaml
  warm_start: neighbour            # each weight starts from the last one's optimum

axes:
  - key: problem.objective.residual_rms.weight
    values: [1, 2, 4]
