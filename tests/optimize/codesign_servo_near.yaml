# codesign_servo_near.yaml — problems/codesign_servo.yaml started near its
# optimum (Ipopt from the shipped start reached kp 2.08e6 N/m, kd 1201 N s/m,
# kf 4860 V s/m, ki 7.4e7 N/(m s), h 3.68 mm, a1 137 mm; each start below is
# a few % off), so that tests/optimize/test_optimize_servo.c can compare
# SLSQP and Ipopt from the same start within the CI budget.  Everything but
# the initial values is the shipped problem's.
name: codesign_servo
description: >
  Co-design of the PZT patch (a1, a2), the PID gains (kp, kd, ki), the
  derivative filter, the PZT gain kf and the link cross-section of the
  paper's manipulator on a 10 kHz digital axis with loop delay, current
  loop, force limit, rail friction and cable drag: fast settling, every
  eigenvalue damped by at least 5 %, within the voltage, force, stress,
  buckling and mass limits.

variables:
  - {name: pzt.a1, lower: 0.005, upper: 0.17, scale: 0.05, initial: 0.14}  # [m]
  - {name: pzt.a2, lower: 0.02, upper: 0.195, scale: 0.05, initial: 0.194}  # [m]
  - {name: control.kp, lower: 2000, upper: 2e7, scale: 1e6, initial: 2000000.0}       # [N/m]
  - {name: control.kd, lower: 50, upper: 3e4, scale: 1000, initial: 1250}       # [N s/m]
  - {name: pzt.kf, lower: 0, upper: 6000, scale: 1500, initial: 4700}           # [V s/m]
  - {name: link.width, lower: 0.025, upper: 0.05, scale: 0.025}                 # [m] not below the 25 mm patch width
  - {name: link.thickness, lower: 0.0008, upper: 0.006, scale: 0.0015, initial: 0.0037}  # [m]
  - {name: control.ki, lower: 1e3, upper: 1e9, scale: 1e7, initial: 70000000.0}        # [N/(m s)]
  - {name: control.derivative_filter_tau, lower: 1e-5, upper: 2e-4, scale: 3e-5, initial: 1.2e-05}  # [s]

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}   # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}         # [m]

constraints:
  eq34_modes: [1, 2]                      # Eq. (34) margin >= 0 for modes 1 and 2
  patch_length: {min: 0.02, max: 0.08}    # [m]
  voltage_max: 200                        # [V] peak PZT voltage (pzt.v_max)
  force_max: 200                          # [N] peak force command (the drive's limit)
  stress: {yield: 276e6, safety_factor: 2}   # [Pa] aluminium 6061-T6
  buckling_safety_factor: 3               # on the Euler load of a link
  moving_mass_max: 1.6                    # [kg]
  stability_margin: 0.1                   # smallest damping ratio of every eigenvalue

