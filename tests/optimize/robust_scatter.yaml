# robust_scatter.yaml — a scatter for the tests (test_robust.c): the gains
# study over 4 Latin-hypercube samples of the link's modulus (truncated
# normal) and of k_d itself (a relative tolerance of +-5 %), mean objective.
study:
  name: robust_scatter
  system: ../../configs/tip_patch.yaml
  problem: ../../problems/gains.yaml
  aggregate: mean

scatter:
  samples: 4
  seed: 3
  keys:
    link.youngs_modulus: {distribution: normal, mean: 73e9, sd: 2e9, min: 69e9, max: 77e9}
    control.kd: {distribution: uniform, min: 0.95, max: 1.05, relative: true}
