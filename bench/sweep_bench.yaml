# sweep_bench.yaml — the benchmark sweep of bench/bench_sweep.sh: 24 values
# of Young's modulus (log, 7.3 GPa to 7.3 TPa) for the aluminium links
# without PZT, one point per unit of work.
sweep:
  name: sweep_bench
  system: ../configs/aluminium.yaml
axes:
  - key: link.youngs_modulus
    range: {from: 7.3e9, to: 7.3e12, count: 24, spacing: log}
