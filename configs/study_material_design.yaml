# study_material_design.yaml — study: gains and cross-section of the links
# for the material of the system config (problems/material_design.yaml) on
# the tip-patch manipulator.  configs/sweep_materials.yaml re-runs it for
# every material of configs/materials.yaml; on its own it optimizes the
# aluminium links.
# Paths are relative to this file.

study:
  name: material_design
  system: tip_patch.yaml
  problem: ../problems/material_design.yaml

optimizer:
  algorithm: LD_SLSQP
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  max_evals: 80
