# material_design.yaml — the gains and the link cross-section for a given
# link material: what a fair comparison of materials re-optimizes at each
# one (configs/sweep_materials.yaml), so that each material is judged with
# its own best design rather than with the aluminium one.
#
# The system is the paper's manipulator with the patch near the link tip
# (configs/tip_patch.yaml), where the L-type feedback damps every modelled
# mode; the material comes from link.material (configs/materials.yaml).
#
# Units: SI.  Objective: settling_surrogate / 0.01 s plus residual_rms /
# 20 um (the settling band), weight 1 each, as in the other problems.
#
# Bounds and limits, as in problems/gains.yaml and problems/cross_section.yaml
# (see there for their sources), except the stress limit: `stress` gives no
# yield here, so the limit is the material's own link.yield_strength over
# the safety factor 2.
name: material_design
description: >
  Gains (kp, kd, kf) and link cross-section (width, thickness) for the link
  material of the system config: fast settling within the voltage, force,
  stress (the material's strength, factor 2), buckling and mass limits,
  every mode damped.

variables:
  - {name: control.kp, lower: 2000, upper: 40000, scale: 1e4}           # [N/m]
  - {name: control.kd, lower: 50, upper: 2000, scale: 500}              # [N s/m]
  - {name: pzt.kf, lower: 0, upper: 6000, scale: 1500}                  # [V s/m]
  - {name: link.width, lower: 0.025, upper: 0.05, scale: 0.025}         # [m] not below the patch
  - {name: link.thickness, lower: 0.0008, upper: 0.006, scale: 0.0015}  # [m]

objective:
  - {metric: settling_surrogate, weight: 1, scale: 0.01}   # [s]
  - {metric: residual_rms, weight: 1, scale: 2e-5}         # [m]

constraints:
  voltage_max: 200                        # [V] pzt.v_max
  force_max: 200                          # [N] assumed actuator rating
  stress: {safety_factor: 2}              # yield: the material's link.yield_strength
  buckling_safety_factor: 3
  moving_mass_max: 1.6                    # [kg]
  stability_margin: 0.002
