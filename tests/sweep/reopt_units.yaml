# Re-optimization with warm starts over two axes: two units of work (one
# per density), each a chain of two platform masses.
sweep:
  name: reopt_units
  system: ../../configs/tip_patch.yaml
  reoptimize: ../../configs/study_gains.yaml
axes:
  - key: link.density
    values: [2770, 3000]
  - key: manipulator.platform_mass
    values: [0.2, 0.25]
