# servo.yaml — the paper's manipulator on a 10 kHz digital axis, as it is
# built (docs/servo.md): the PD of Eq. (31) becomes a PID with a filtered
# derivative behind a loop delay, a current loop of finite bandwidth and the
# drive's force limit; the rails have viscous friction and the cable chains
# drag each slider; the PZT amplifier has a lag.  The patch sits near the
# link tip, where the L-type loop damps all three modelled modes
# (configs/tip_patch.yaml; the paper's placement pumps mode 3,
# docs/model.md §7).  Everything else is configs/paper.yaml.
#
# The controller is modelled continuously (control.sample_rate 0): the
# sampled loop of a 10 kHz drive is its continuous model with the delay
# T + 1/(2 f_s) (docs/servo.md §4), and studies need the continuous model
# for their gradients.  Check a design on the sampled controller with
#   flexpm simulate DIR/design.yaml --set control.sample_rate=10000 \
#     --set control.loop_delay=1e-4
# (the same axis: 100 us of computation, plus the hold's half sample), or
# without the second --set (150 us of computation: 50 us of margin).
base: paper.yaml

control:
  kp: 10000                    # [N/m] Table III; a design variable of the servo study
  kd: 500                      # [N s/m] Table III; a design variable of the servo study
  ki: 2e5                      # [N/(m s)] integral corner k_i/k_p = 20 1/s, a decade below
                               # the position loop: removes the cable drag's offset
  derivative_filter_tau: 3e-5  # [s] 30 us: a first-order filter at 5.3 kHz, half the
                               # sample rate, in the 20-50 us of docs/servo.md §6
  loop_delay: 1.5e-4           # [s] one sample of computation (100 us at 10 kHz) plus
                               # the zero-order hold's half sample (50 us)
  delay_pade_order: 2          # [2/2] Pade: phase within 1 deg of the delay up to 1.5 kHz
  actuator_tau: 1e-4           # [s] current loop of 1.6 kHz bandwidth, typical of a linear
                               # motor drive (1-3 kHz, docs/servo.md §6)
  force_max: 200               # [N] the drive's peak force, the 200 N actuator rating of
                               # problems/gains.yaml (an assumed rating; the paper states none)

manipulator:
  rail_friction_viscous: 3     # [N s/m] a linear guide with its seals, "a few N s/m"
  rail_friction_coulomb: 0     # [N] left out of the design: its tanh smoothing acts as a
                               # damper F_c/v_s that is an artefact (docs/servo.md §2)
  slider_disturbance: 1        # [N] cable chain drag on each slider, in the 0.5-2 N of a
                               # chain of this size (docs/servo.md §6)

pzt:
  a1: 0.145                    # [m] patch start from B_i: near the tip (tip_patch.yaml)
  a2: 0.195                    # [m] patch end from B_i (50 mm patch, Table II)
  amplifier_tau: 3e-5          # [s] 30 us: a PZT amplifier driving the ~100 nF of a
                               # 50 x 25 x 0.75 mm patch (10-50 us, docs/servo.md §6)
