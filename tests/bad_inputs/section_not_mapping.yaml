# expect: 2 :4:10: control: expected a mapping of keys (kp, kd, ki, derivative_filter_tau, force_max, loop_delay, delay_pade_order, actuator_tau, sample_rate), got '5'
# a section that is a scalar
base: ../../configs/paper.yaml
control: 5
