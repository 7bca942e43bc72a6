# montecarlo_servo.yaml — does the servo co-design hold for the parts a
# shop delivers and the tools a user mounts?  Its optimum
# (servo_optimum.yaml) simulated over a scatter of the links' Young's
# modulus and thickness and of the platform's mass, 64 samples on a Latin
# hypercube, against the spec the design must meet: settled within 9.5 ms
# (the optimum: 9.34 ms) and less than 1 um of residual vibration (0.53 um).
#
#   flexpm sweep configs/montecarlo_servo.yaml     # results/montecarlo_servo/
#
# The report gives the yield with its 95 % interval, the spec that fails
# most and the distribution of settling time and residual against the spec
# (docs/sweeps.md, "Monte Carlo: the yield against a spec").
#
# The scatter (uniform over each range, assumed, not measured):
# - link.youngs_modulus 69 ... 77 GPa: the 73 GPa of Table II +- 5.5 %;
# - link.thickness 3.576 ... 3.776 mm: the optimum's 3.676 mm +- 0.1 mm;
# - manipulator.platform_mass 0.2 ... 0.3 kg: the platform alone (Table II)
#   up to a 100 g tool on it.
# The optimum sits on its limits (the 10 % damping floor of the 658 Hz servo
# mode, the 200 V drive): it was designed for the nominal part and no tool.
# Paths are relative to this file.

sweep:
  name: montecarlo_servo
  system: servo_optimum.yaml
  design: latin_hypercube
  samples: 64
  seed: 1

axes:
  - key: link.youngs_modulus         # [Pa]
    range: {from: 69e9, to: 77e9, count: 2}
  - key: link.thickness              # [m]
    range: {from: 0.003576, to: 0.003776, count: 2}
  - key: manipulator.platform_mass   # [kg]
    range: {from: 0.2, to: 0.3, count: 2}

spec:
  settling_time_max: 0.0095          # [s]
  residual_rms_max: 1e-6             # [m]
