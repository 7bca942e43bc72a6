# robust_gains.yaml — a small robust study for the tests (test_robust.c,
# test_robust_mpi.sh): the gains study (k_p, k_d, k_f on tip_patch.yaml)
# over three moves, the third from another start point with a 100 g tool,
# worst case.  About 10 evaluations of 3 simulations.
study:
  name: robust_gains
  system: ../../configs/tip_patch.yaml
  problem: ../../problems/gains.yaml
  aggregate: worst

optimizer:
  algorithm: LD_SLSQP
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  max_evals: 40

scenarios:
  - {name: x, set: [trajectory.direction_deg=0]}
  - {name: d60, set: [trajectory.direction_deg=60]}
  - {name: d120_off_tool, set: [trajectory.direction_deg=120, trajectory.home_x=0.03,
                                trajectory.home_y=0.02, manipulator.platform_mass=0.3]}
