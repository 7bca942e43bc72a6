# study_gains.yaml — study: the PD gains kp, kd and the PZT gain kf of the
# paper's manipulator (problems/gains.yaml), links as in paper.yaml (Tables
# II and III, r = 3 modes), the patch near the tip (tip_patch.yaml): at the
# paper's placement mode 3 is unstable for any k_f > 0, and no gains satisfy
# the stability margin.
# Paths are relative to this file.

study:
  name: gains
  system: tip_patch.yaml
  problem: ../problems/gains.yaml

optimizer:
  algorithm: LD_SLSQP                    # gradient-based SQP (NLopt)
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  max_evals: 80
