# codesign.yaml — patch placement, gains and cross-section together.
#
# The paper's manipulator (configs/paper.yaml) makes the 2 mm / 10 ms move of
# Eq. (35); the seven design variables are the patch ends a1, a2, the PD
# gains k_p, k_d (Eq. 31), the PZT gain k_f (Eq. 32) and the link width and
# thickness: the structure and its control designed at once, so that each
# can use what the other allows (a lighter link damped harder, a patch where
# the modes of the new link bend most).
#
# Units: SI.  Objective: settling_surrogate / 0.01 s plus residual_rms /
# 20 um (the settling band), weight 1 each.
#
# Bounds and limits (each explained in the problem it comes from):
# - a1 [5, 150] mm, a2 [20, 195] mm, 5 mm clear of the joints of the 200 mm
#   link (pzt_placement.yaml); the patch length may vary from 20 to 80 mm
#   here, a choice of patch size rather than the fixed 50 mm of Table II.
# - kp [2000, 40000] N/m, kd [50, 2000] N s/m, kf [0, 6000] V s/m around
#   Table III; 200 V drive limit (pzt.v_max), 200 N actuator rating (assumed)
#   (gains.yaml).
# - width [25, 50] mm (not below the patch), thickness [0.8, 6] mm around Table II; yield 276 MPa
#   (6061-T6, ASM / MatWeb) with factor 2, Euler buckling with factor 3,
#   moving mass <= 1.6 kg (cross_section.yaml).
# - eq34_modes [1, 2]: Eq. (34) for modes 1 and 2 (docs/model.md §3);
#   stability_margin 0.002: every closed-loop damping ratio >= 0.2 %.
# - Start: the paper's gains and cross-section with the patch near the link
#   tip, a1 = 150 mm, a2 = 190 mm (a1 up to 170 mm here), where every
#   closed-loop mode is damped (smallest damping ratio 0.12, a scan of
#   flexpm modes over the placements).  From the paper's placement, whose
#   mode 3 is unstable, SLSQP stalls in that infeasible region (it did so in
#   our runs); optimum.json still reports the paper's design as baseline.
name: codesign
description: >
  Co-design of the PZT patch (a1, a2), the gains (kp, kd, kf) and the link
  cross-section (width, thickness) of the paper's manipulator for the 2 mm /
  10 ms move: fast settling, every mode damped, within the voltage, force,
  stress, buckling and mass limits.

variables:
  - {name: pzt.a1, lower: 0.005, upper: 0.17, scale: 0.05, initial: 0.15}   # [m]
  - {name: pzt.a2, lower: 0.02, upper: 0.195, scale: 0.05, initial: 0.19}   # [m]
  - {name: control.kp, lower: 2000, upper: 40000, scale: 1e4}           # [N/m]
  - {name: control.kd, lower: 50, upper: 2000, scale: 500}              # [N s/m]
  - {name: pzt.kf, lower: 0, upper: 6000, scale: 1500}                  # [V s/m]
  - {name: link.width, lower: 0.025, upper: 0.05, scale: 0.025}         # [m] not below the 25 mm patch width
  - {name: link.thickness, lower: 0.0008, upper: 0.006, scale: 0.0015}  # [m]

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}   # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}         # [m]

constraints:
  eq34_modes: [1, 2]                      # Eq. (34) margin >= 0 for modes 1 and 2
  patch_length: {min: 0.02, max: 0.08}    # [m]
  voltage_max: 200                        # [V] peak PZT voltage (pzt.v_max)
  force_max: 200                          # [N] peak actuator force (assumed rating)
  stress: {yield: 276e6, safety_factor: 2}   # [Pa] aluminium 6061-T6
  buckling_safety_factor: 3               # on the Euler load of a link
  moving_mass_max: 1.6                    # [kg]
  stability_margin: 0.002                 # smallest closed-loop damping ratio
