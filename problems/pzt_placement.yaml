# pzt_placement.yaml — where to bond the PZT patch on each link.
#
# The paper's manipulator (configs/paper.yaml) makes the 2 mm / 10 ms move of
# Eq. (35); the design variables are the patch ends a1, a2, measured along the
# link from the slider joint B_i [m].  The paper's patch (a1 = 56 mm,
# a2 = 106 mm, xi = 0.28 ... 0.53) violates the sign condition Eq. (34) for
# mode 3 and, in the verified model, makes that mode unstable (README, "The
# paper's cases"); this problem moves the patch so that every modelled mode
# is damped and the platform settles fast.
#
# Units: SI (m, s, V, N, Pa, kg).  Objective: settling_surrogate / 0.01 s
# (a smooth measure of the settling, of the order of the 10 ms move) plus
# residual_rms / 20 um (the 20 um settling band, metrics.settle_band), both
# minimized with weight 1.
#
# Bounds and limits:
# - a1 in [5, 150] mm, a2 in [20, 195] mm: 5 mm clear of each joint of the
#   200 mm link (manipulator.link_length); a2 <= l is also checked on load.
# - patch_length 45 ... 55 mm: the patch of Table II is 50 mm long and stays
#   that long.  The optimizer needs an interval, not an equality (an equality
#   a2 - a1 = 50 mm would leave SLSQP no interior to move in), so +-5 mm
#   (10 %) is allowed: the patch slides along the link at nearly its length.
# - eq34_modes [1, 2]: the sign condition Eq. (34) for the modes the patch
#   must damp (docs/model.md §3: the paper's placement meets it for modes 1 and 2).
# - stability_margin 0.002: every closed-loop damping ratio >= 0.2 %; the
#   PD servo alone gives 0.04 ... 1 % on the 88 Hz modes (README), the
#   paper's placement -40 % on mode 3 at 888 Hz.
# - Start: a1 = 145 mm, a2 = 195 mm, near the link tip (xi 0.725 ... 0.975),
#   where every closed-loop mode is damped (configs/tip_patch.yaml: smallest
#   damping ratio 0.15 at k_f = 1500).  From the
#   paper's unstable placement a local optimizer stalls in the region it
#   starts in; the baseline reported in optimum.json is still the paper's.
name: pzt_placement
description: >
  PZT patch placement (a1, a2) on the paper's manipulator for the 2 mm / 10 ms
  move: fast settling with every closed-loop mode damped.

variables:
  - {name: pzt.a1, lower: 0.005, upper: 0.15, scale: 0.05, initial: 0.145}  # [m] patch start from B_i
  - {name: pzt.a2, lower: 0.02, upper: 0.195, scale: 0.05, initial: 0.195}  # [m] patch end from B_i

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}      # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}            # [m]

constraints:
  eq34_modes: [1, 2]                      # Eq. (34) margin >= 0 for modes 1 and 2
  patch_length: {min: 0.045, max: 0.055}  # [m] the 50 mm patch of Table II, +-5 mm
  stability_margin: 0.002                 # smallest closed-loop damping ratio
