# front_stiffness.yaml — the re-optimized stiffness front of
# bench/bench_parallel.sh: the gains study (k_p, k_d, k_f) re-optimized at
# 40 values of Young's modulus (log, 73 to 730 GPa) of the tip-patch
# manipulator's links, warm-started along the axis: one chain of 40
# points, which `mpirun -n R` cuts into R segments by default.
sweep:
  name: front_stiffness
  system: ../configs/tip_patch.yaml
  reoptimize: ../configs/study_gains.yaml
axes:
  - key: link.youngs_modulus
    range: {from: 73e9, to: 730e9, count: 40, spacing: log}
