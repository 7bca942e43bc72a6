# study_pzt_placement.yaml — study: where to put the 50 mm PZT patch on the
# links of the paper's manipulator (problems/pzt_placement.yaml), gains and
# cross-section as in paper.yaml (Tables II and III, r = 3 modes).
# Paths are relative to this file.

study:
  name: pzt_placement
  system: paper.yaml
  problem: ../problems/pzt_placement.yaml

optimizer:
  algorithm: LD_SLSQP                    # gradient-based SQP (NLopt)
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  max_evals: 80
