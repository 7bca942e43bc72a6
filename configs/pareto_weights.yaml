# pareto_weights.yaml — settling against residual vibration: the gains
# study (study_gains.yaml) re-optimized for weights of the residual term
# from 0.1 to 10 (the settling surrogate keeps weight 1).  A weighted-sum
# front: at each point the optimum trades settling surrogate S against
# residual R at the slope -(w_R / s_R) / (w_S / s_S), which the report draws
# as a tangent, and marks the points no other point beats in both.
#
#   flexpm sweep configs/pareto_weights.yaml     # results/pareto_weights/
#
# Paths are relative to this file.

sweep:
  name: pareto_weights
  system: tip_patch.yaml
  reoptimize: study_gains.yaml
  warm_start: neighbour

axes:
  - key: problem.objective.residual_rms.weight
    range: {from: 0.1, to: 10, count: 7, spacing: log}
