# The gains study re-optimized along one numeric axis, warm-started: one
# chain of three points, which `mpirun -n 2` cuts into two segments by
# default (tests/sweep/test_sweep_mpi.sh).
sweep:
  name: reopt_chain
  system: ../../configs/tip_patch.yaml
  reoptimize: ../../configs/study_gains.yaml
axes:
  - key: link.density
    values: [2770, 2885, 3000]
