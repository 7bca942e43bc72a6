# expect: 2 :5:9: simulation.rtol: expected a number >= 1e-15 and <= 0.1, got '0.5'
# a relative tolerance that is no tolerance
base: ../../configs/paper.yaml
simulation:
  rtol: 0.5
