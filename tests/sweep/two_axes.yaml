# Two axes, full factorial: 2 x 3 points, the first axis varying slowest.
sweep:
  name: two_axes
  system: ../../configs/rigid.yaml
axes:
  - key: control.kp
    values: [8000, 12000]
  - key: control.kd
    range: {from: 300, to: 700, count: 3}
