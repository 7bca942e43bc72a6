# A sweep whose first point fails at run time (CVODES runs out of steps)
# and whose second runs: the failure is recorded and the sweep goes on.
sweep:
  name: fail_point
  system: ../../configs/rigid.yaml
axes:
  - key: simulation.max_steps
    values: [5, 100000]
