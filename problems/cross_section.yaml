# cross_section.yaml — the links' cross-section.
#
# The study's system (configs/study_cross_section.yaml: the paper's gains of
# Table III with the patch near the link tip, configs/tip_patch.yaml) makes
# the 2 mm / 10 ms move of Eq. (35); the design variables are
# the width b and thickness h of the three aluminium links.  A thicker link
# is stiffer (EI ~ b h^3) and heavier (~ b h); this problem trades the two
# for fast settling within the strength, buckling and mass limits.
#
# Units: SI.  Objective: settling_surrogate / 0.01 s plus residual_rms /
# 20 um (the settling band), weight 1 each.
#
# Bounds and limits:
# - width in [25, 50] mm (not below the 25 mm patch width), thickness in
#   [0.8, 6] mm, around Table II's 25 x 1.5 mm.
# - stress: yield 276 MPa, the tensile yield strength of aluminium 6061-T6
#   (ASM Aerospace Specification Metals / MatWeb, "Aluminum 6061-T6"; the
#   paper's aluminium is not a named alloy), with a safety factor of 2: the
#   peak bending stress E h/2 |w''| stays below 138 MPa.
# - buckling_safety_factor 3: the peak axial compression of a link stays below
#   1/3 of its Euler load pi^2 E I / l^2 (pinned-pinned, I = b h^3 / 12),
#   the usual margin for slender struts with imperfect joints.
# - moving_mass_max 1.6 kg: sliders, links, patches and platform; the paper's
#   design moves about 0.88 kg.  Within these bounds a link weighs at most
#   0.17 kg (1.32 kg in all), so the limit only bites when the bounds, the
#   material or the masses change (say --set link.density=...).
# - stability_margin 0.002: every closed-loop damping ratio >= 0.2 %.
name: cross_section
description: >
  Link width and thickness of the paper's manipulator for the 2 mm / 10 ms
  move: fast settling within stress (6061-T6, factor 2), buckling (factor 3)
  and moving-mass (1.6 kg) limits, every mode damped.

variables:
  - {name: link.width, lower: 0.025, upper: 0.05, scale: 0.025}         # [m] b, not below the 25 mm patch width
  - {name: link.thickness, lower: 0.0008, upper: 0.006, scale: 0.0015}  # [m] h

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}   # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}         # [m]

constraints:
  stress: {yield: 276e6, safety_factor: 2}   # [Pa] aluminium 6061-T6
  buckling_safety_factor: 3                  # on the Euler load of a link
  moving_mass_max: 1.6                       # [kg]
  stability_margin: 0.002                    # smallest closed-loop damping ratio
