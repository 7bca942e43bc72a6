# study_cross_section.yaml — study: the width and thickness of the links of
# the paper's manipulator (problems/cross_section.yaml), gains as in
# paper.yaml (Tables II and III, r = 3 modes), the patch near the tip
# (tip_patch.yaml), where the feedback damps every mode.
# Paths are relative to this file.

study:
  name: cross_section
  system: tip_patch.yaml
  problem: ../problems/cross_section.yaml

optimizer:
  algorithm: LD_SLSQP                    # gradient-based SQP (NLopt)
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  max_evals: 80
