# codesign_servo.yaml — patch, gains and cross-section of the servo as
# built (configs/servo.yaml): the co-design of problems/codesign.yaml plus
# the integral gain k_i and the derivative filter tau_f, on a 10 kHz axis
# with a 150 us loop delay, a 100 us current loop, a 200 N drive, 3 N s/m
# of rail friction and 1 N of cable drag per slider (docs/servo.md).
#
# The gain bounds are wide on purpose: on the ideal PD the co-design put
# k_p on its lower bound and k_d on its upper one (2000 of each); here the
# machine must set them.  k_d up to 30 000 N s/m (the loop delay and the
# current loop make it unstable near 2 kN s/m at the paper's k_p,
# docs/servo.md §5), k_p up to 2e7 N/m.
#
# Units: SI.  Objective: settling_surrogate / 0.01 s plus residual_rms /
# 20 um (the settling band), weight 1 each, as in problems/codesign.yaml.
#
# Bounds and limits:
# - a1, a2, kf, width, thickness and every constraint but the stability
#   margin as in problems/codesign.yaml (patch 5 mm clear of the joints,
#   20-80 mm long; 200 V, 200 N, yield 276 MPa / 2, buckling / 3, 1.6 kg).
# - kp [2000, 2e7] N/m, kd [50, 3e4] N s/m: a decade or more beyond what
#   the loop delay allows.
# - ki [1e3, 1e9] N/(m s): from an integral corner ki/kp far below 1 1/s
#   to far above the loop's bandwidth; k_i is a state of the model only for
#   k_i > 0, so the lower bound is not 0 (docs/servo.md §6).
# - derivative_filter_tau [10, 200] us: from a tenth of a sample to two
#   samples of the 10 kHz axis.
# - stability_margin 0.1: every closed-loop eigenvalue, the controller's
#   modes included, with a damping ratio >= 10 % (the ideal co-design used
#   0.2 %).  5 % is the floor a servo engineer accepts; at 5 % the optimum
#   sits where half a sample more delay (the sampled check with the 150 us
#   kept as computation delay) makes the 700 Hz servo mode unstable, and 10 %
#   keeps it stable there (docs/servo.md §7).
# - Start: a 1e6 N/m, 1000 N s/m position loop (about 300 Hz on the 0.3 kg
#   of a slider and its share of link and platform), ki 2e7 (corner
#   20 1/s), tau_f 20 us, kf 2000 V s/m, 3 mm links, the patch near the tip
#   (a1 = 145 mm, a2 = 195 mm).  The baseline of optimum.json is
#   configs/servo.yaml as it is (the paper's gains).
name: codesign_servo
description: >
  Co-design of the PZT patch (a1, a2), the PID gains (kp, kd, ki), the
  derivative filter, the PZT gain kf and the link cross-section of the
  paper's manipulator on a 10 kHz digital axis with loop delay, current
  loop, force limit, rail friction and cable drag: fast settling, every
  eigenvalue damped by at least 5 %, within the voltage, force, stress,
  buckling and mass limits.

variables:
  - {name: pzt.a1, lower: 0.005, upper: 0.17, scale: 0.05, initial: 0.145}  # [m]
  - {name: pzt.a2, lower: 0.02, upper: 0.195, scale: 0.05, initial: 0.195}  # [m]
  - {name: control.kp, lower: 2000, upper: 2e7, scale: 1e6, initial: 1e6}       # [N/m]
  - {name: control.kd, lower: 50, upper: 3e4, scale: 1000, initial: 1000}       # [N s/m]
  - {name: pzt.kf, lower: 0, upper: 6000, scale: 1500, initial: 2000}           # [V s/m]
  - {name: link.width, lower: 0.025, upper: 0.05, scale: 0.025}                 # [m] not below the 25 mm patch width
  - {name: link.thickness, lower: 0.0008, upper: 0.006, scale: 0.0015, initial: 0.003}  # [m]
  - {name: control.ki, lower: 1e3, upper: 1e9, scale: 1e7, initial: 2e7}        # [N/(m s)]
  - {name: control.derivative_filter_tau, lower: 1e-5, upper: 2e-4, scale: 3e-5, initial: 2e-5}  # [s]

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
