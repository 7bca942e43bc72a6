# The gains study re-optimized at two link densities, warm-started.
sweep:
  name: reopt
  system: ../../configs/tip_patch.yaml
  reoptimize: ../../configs/study_gains.yaml
axes:
  - key: link.density
    values: [2770, 3000]
