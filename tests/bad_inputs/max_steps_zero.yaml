# expect: 2 :5:14: simulation.max_steps: expected an integer > 0, got '0'
# no integrator steps allowed
base: ../../configs/paper.yaml
simulation:
  max_steps: 0
