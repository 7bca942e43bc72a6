# pareto_voltage.yaml — what the PZT drive's voltage buys: the gains study
# (study_gains.yaml: k_p, k_d and the PZT gain k_f on the paper's
# manipulator with the patch near the link tip) re-optimized at each drive
# limit from 50 V to 400 V.  An epsilon-constraint front: each point is the
# best design whose commanded PZT voltage stays within that limit, so the
# objective (settling surrogate / 10 ms + residual / 20 um) against the
# limit is the front, and each point's voltage multiplier (optimum.json,
# "multiplier" of constraints.voltage_max) is the slope of the front there:
# the report draws it as a tangent.
#
#   flexpm sweep configs/pareto_voltage.yaml     # results/pareto_voltage/
#
# 200 V is the paper's amplifier (pzt.v_max of Table II).  Paths are
# relative to this file.

sweep:
  name: pareto_voltage
  system: tip_patch.yaml
  reoptimize: study_gains.yaml
  warm_start: neighbour            # each limit starts from the last one's optimum

axes:
  - key: problem.constraints.voltage_max     # [V]
    range: {from: 50, to: 400, count: 8}
