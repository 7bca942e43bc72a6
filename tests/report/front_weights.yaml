# Three close weights of the residual term on the gains study, around
# w_R = 1 by a factor 1.05: the secant of the (R, S) front between the
# outer two is its own slope at the middle one, for tests/report/test_front.c
# (which frees k_p: with k_p on its bound the optimum is a vertex of the
# design space and no weight moves it).
sweep:
  name: front_weights
  system: ../../configs/tip_patch.yaml
  reoptimize: ../../configs/study_gains.yaml
  warm_start: neighbour
axes:
  - key: problem.objective.residual_rms.weight
    values: [0.9523809523809523, 1, 1.05]
