# codesign_robust.yaml — the servo co-design (codesign_servo.yaml: the nine
# variables of problems/codesign_servo.yaml on the 10 kHz axis of
# servo.yaml) made to hold over the moves a die placer makes: the 2 mm /
# 10 ms move in six directions (every 60 deg), from two start points (the
# home pose and 30 mm / 20 mm off it), with the bare platform and with a
# 100 g tool at its centre (platform 0.3 kg; its inertia grows by the
# tool's own 5e-6 kg m^2, a 10 mm radius disc): 24 cases.  The objective is
# the worst case (a KS aggregate within ln(24)/2000 = 0.0016 of it), and
# every limit of the problem holds in every case.
#
#   flexpm optimize configs/codesign_robust.yaml        # results/codesign_robust/
#   mpirun -n 2 flexpm optimize configs/codesign_robust.yaml -o results/codesign_robust2
#
# It starts from the nominal optimum (servo_optimum.yaml), so optimum.json's
# "robust" block sets the nominal design's worst case (start) beside the
# robust one's (optimum): what robustness costs and what it buys.  Under
# mpirun the cases of every evaluation are shared over the ranks and the
# results are the serial run's, byte for byte.  Paths are relative to
# this file.

study:
  name: codesign_robust
  system: servo.yaml
  problem: ../problems/codesign_servo.yaml
  start: servo_optimum.yaml
  aggregate: worst

# SLSQP: Ipopt's line search wandered on this worst-case objective (f up
# to 4.6 from a start at 0.19 in its first 30 evaluations).  ctol 1e-5
# (scaled; a damping floor undercut by 1e-7 in zeta): SLSQP ends on the
# floors of the least damped modes, whose ordering changes between
# iterates, and at the default 1e-6 its last 24 iterates (3.6e-6 over at
# the end) were refused, leaving a point 1.6 % worse that is no KKT point.
# 41 evaluations, 3.4 min on one core (measured; docs/robust.md section 5).
optimizer:
  algorithm: LD_SLSQP
  xtol_rel: 1e-4
  ftol_rel: 1e-8
  ctol: 1e-5
  max_evals: 80

scenarios:
  - {name: d000_home, set: [trajectory.direction_deg=0]}
  - {name: d060_home, set: [trajectory.direction_deg=60]}
  - {name: d120_home, set: [trajectory.direction_deg=120]}
  - {name: d180_home, set: [trajectory.direction_deg=180]}
  - {name: d240_home, set: [trajectory.direction_deg=240]}
  - {name: d300_home, set: [trajectory.direction_deg=300]}
  - {name: d000_home_tool, set: [trajectory.direction_deg=0, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d060_home_tool, set: [trajectory.direction_deg=60, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d120_home_tool, set: [trajectory.direction_deg=120, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d180_home_tool, set: [trajectory.direction_deg=180, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d240_home_tool, set: [trajectory.direction_deg=240, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d300_home_tool, set: [trajectory.direction_deg=300, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d000_off, set: [trajectory.direction_deg=0, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d060_off, set: [trajectory.direction_deg=60, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d120_off, set: [trajectory.direction_deg=120, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d180_off, set: [trajectory.direction_deg=180, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d240_off, set: [trajectory.direction_deg=240, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d300_off, set: [trajectory.direction_deg=300, trajectory.home_x=0.03, trajectory.home_y=0.02]}
  - {name: d000_off_tool, set: [trajectory.direction_deg=0, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d060_off_tool, set: [trajectory.direction_deg=60, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d120_off_tool, set: [trajectory.direction_deg=120, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d180_off_tool, set: [trajectory.direction_deg=180, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d240_off_tool, set: [trajectory.direction_deg=240, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
  - {name: d300_off_tool, set: [trajectory.direction_deg=300, trajectory.home_x=0.03, trajectory.home_y=0.02, manipulator.platform_mass=0.3, manipulator.platform_inertia=1.7167e-4]}
