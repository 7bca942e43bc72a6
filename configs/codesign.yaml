# codesign.yaml — study: co-design of the paper's manipulator.  The PZT patch
# (a1, a2), the gains (kp, kd, kf) and the link cross-section (width,
# thickness) are optimized together for the 2 mm / 10 ms move
# (problems/codesign.yaml explains the bounds and limits).  The system is
# paper.yaml as it is, with model.modes at the paper's r = 3, so that the
# third mode the paper's patch destabilizes is in the model.
# Paths are relative to this file.

study:
  name: codesign
  system: paper.yaml                     # the manipulator, the move, the metrics
  problem: ../problems/codesign.yaml     # variables, objective, constraints

optimizer:
  algorithm: LD_SLSQP                    # gradient-based SQP (NLopt)
  xtol_rel: 1e-4                         # relative step on the scaled variables
  ftol_rel: 1e-8                         # relative change of the objective
  max_evals: 80                          # simulations (with sensitivities) per start
