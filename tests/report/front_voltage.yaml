# Two limits of the voltage front (configs/pareto_voltage.yaml), each with
# its neighbours 1 V either side: the central difference of f* there is
# the front's own slope, for tests/report/test_front.c.
sweep:
  name: front_voltage
  system: ../../configs/tip_patch.yaml
  reoptimize: ../../configs/study_gains.yaml
  warm_start: neighbour
axes:
  - key: problem.constraints.voltage_max     # [V]
    values: [99, 100, 101, 299, 300, 301]
