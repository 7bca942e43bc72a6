# robust_switch.yaml — two cases whose worst changes with the PZT gain
# (test_robust.c): a fast move (4 ms) that the PZT loop must damp, and the
# paper's move with a 100 g tool.  At k_p = k_d = 2000 the fast move is the
# worst case without PZT feedback (k_f = 0: 0.96 against 0.90) and the
# tool's move with it (k_f = 1000: 0.52 against 0.72).
study:
  name: robust_switch
  system: ../../configs/tip_patch.yaml
  problem: ../../problems/gains.yaml

scenarios:
  - {name: fast, set: [trajectory.duration=0.004]}
  - {name: tool, set: [manipulator.platform_mass=0.3]}
