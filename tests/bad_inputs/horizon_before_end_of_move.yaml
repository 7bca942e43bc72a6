# expect: 2 :5:12: trajectory.duration (0.010) must not exceed simulation.horizon (0.005)
# a horizon shorter than the move
base: ../../configs/paper.yaml
simulation:
  horizon: 0.005
