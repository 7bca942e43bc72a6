# A Latin hypercube of 5 points over two ranges (one logarithmic).
sweep:
  name: lhs
  system: ../../configs/rigid.yaml
  design: latin_hypercube
  samples: 5
  seed: 3
axes:
  - key: control.kp
    range: {from: 5000, to: 20000, count: 2}
  - key: control.kd
    range: {from: 100, to: 1000, count: 2, spacing: log}
