# gains.yaml — the servo and PZT feedback gains.
#
# The study's system (configs/study_gains.yaml: the paper's manipulator with
# the patch near the link tip, configs/tip_patch.yaml) makes the 2 mm /
# 10 ms move of Eq. (35); the design variables are the PD gains k_p, k_d of
# Eq. (31) and the L-type PZT gain k_f of Eq. (32).  With the patch where
# the paper put it (a1 = 56 mm, a2 = 106 mm) the PZT loop pumps mode 3 for
# any k_f > 0 (README, "The paper's cases"), so no gains meet the stability
# margin there.  This problem looks for gains that settle fast and keep
# every mode damped within the actuators' limits.
#
# Units: SI.  Objective: settling_surrogate / 0.01 s plus residual_rms /
# 20 um (the settling band), weight 1 each.
#
# Bounds and limits:
# - kp in [2000, 40000] N/m: 1/5 to 4x Table III; kd in [50, 2000] N s/m:
#   1/10 to 4x Table III; kf in [0, 6000] V s/m: from the PZT loop off to 4x
#   Table III.
# - voltage_max 200 V: the patch's drive limit pzt.v_max (docs/model.md §3).  With
#   pzt.saturate on the voltage is clamped there anyway; the constraint keeps
#   the design off the clamp, where the loop is linear and the gradients hold.
# - force_max 200 N: the linear actuators' peak force (an assumed rating; the
#   paper states none).  The KS aggregate bounds the peak over the move.
# - stability_margin 0.002: every closed-loop damping ratio >= 0.2 % (the PD
#   servo alone gives 0.04 ... 1 % on the 88 Hz modes, README).
name: gains
description: >
  Servo (kp, kd) and PZT feedback (kf) gains of the paper's manipulator for the
  2 mm / 10 ms move: fast settling, every mode damped, within 200 V and 200 N.

variables:
  - {name: control.kp, lower: 2000, upper: 40000, scale: 1e4}   # [N/m]
  - {name: control.kd, lower: 50, upper: 2000, scale: 500}      # [N s/m]
  - {name: pzt.kf, lower: 0, upper: 6000, scale: 1500}          # [V s/m]

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}        # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}              # [m]

constraints:
  voltage_max: 200          # [V] peak PZT voltage (pzt.v_max)
  force_max: 200            # [N] peak actuator force (assumed rating)
  stability_margin: 0.002   # smallest closed-loop damping ratio
