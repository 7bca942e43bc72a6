/* bench_servo.c — what the servo as built (docs/servo.md) costs: one
 * simulation and one sensitivity run (the 9 variables of
 * problems/codesign_servo.yaml) of configs/servo.yaml, as multiples of the
 * ideal configs/paper.yaml measured in the same run, and of
 * configs/tip_patch.yaml (the ideal PD with servo.yaml's patch: paper.yaml's
 * PZT loop is unstable and rides the 200 V clamp, which makes it slow); the
 * sampled 10 kHz controller; and the Coulomb friction F_c = 2 N at
 * smoothing velocities v_s = 1e-2, 1e-3, 1e-4 m/s (its tanh is a damper
 * F_c/v_s near rest), with the settling time each gives, at the servo
 * study's optimum and at the paper's gains (servo.yaml without drag and
 * integral, so that the creep of docs/servo.md §2 shows).  Medians of
 * repeated runs (rtol 1e-8).
 *
 * usage: bench_servo [SOURCE_ROOT (default .)] [min_seconds_per_case (default 2)]
 */
#include <stdio.h>
#include <stdlib.h>

#include "flexpm/config.h"
#include "flexpm/sim.h"
#include "bench_common.h"

typedef struct {
  const char *name, *config;
  const char *sets[12];
  int sens;
} bench_case;

/* The 9 design variables of problems/codesign_servo.yaml. */
static const char *const servo_vars[] = {
  "pzt.a1",         "pzt.a2",     "control.kp",
  "control.kd",     "pzt.kf",     "link.width",
  "link.thickness", "control.ki", "control.derivative_filter_tau"};

static double run_case(const char *root, const bench_case *c, double min_s, double base)
{
  char path[1200];
  int nsets = 0, ids[9], nids = 0;
  while (nsets < 12 && c->sets[nsets])
    nsets++;
  snprintf(path, sizeof path, "%s/configs/%s", root, c->config);
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  if (fpm_config_load(path, c->sets, nsets, &cfg, &e) ||
      fpm_model_create(fpm_config_params(cfg), &m, &e) || fpm_sim_create(m, &s, &e)) {
    fprintf(stderr, "bench_servo: %s: %s\n", c->name, e.msg);
    exit(1);
  }
  for (int k = 0; c->sens && k < 9; k++) {
    int id = fpm_design_find(servo_vars[k]);
    if (id >= 0 && fpm_design_active(fpm_config_params(cfg), (fpm_design_id)id)) ids[nids++] = id;
  }
  if (nids && fpm_sim_set_sensitivities(s, ids, nids, &e)) {
    fprintf(stderr, "bench_servo: %s: %s\n", c->name, e.msg);
    exit(1);
  }
  char who[128];
  snprintf(who, sizeof who, "bench_servo: %s", c->name);
  int n;
  double med = bench_median_run(s, min_s, 3, 200, who, &n);
  const fpm_sim_stats *st = fpm_sim_get_stats(s);
  const fpm_summary *S = fpm_sim_get_summary(s);
  char ts[32];
  if (S->settled)
    snprintf(ts, sizeof ts, "%.2f ms", 1e3 * S->settling_time);
  else
    snprintf(ts, sizeof ts, "never");
  printf("%-48s %9.2f %8.2f %4d %8ld %8ld %10s\n", c->name, 1e3 * med, base > 0 ? med / base : 1.0,
         n, st->steps, st->rhs_evals, ts);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  return med;
}

int main(int argc, char **argv)
{
  const char *root = argc > 1 ? argv[1] : ".";
  double min_s = argc > 2 ? atof(argv[2]) : 2.0;
  static const bench_case plain = {
    "paper.yaml, simulation (baseline)", "paper.yaml", {"simulation.rtol=1e-8"}, 0};
  static const bench_case sens = {
    "paper.yaml, sensitivities (7 of the 9)", "paper.yaml", {"simulation.rtol=1e-8"}, 1};
  static const bench_case cases[] = {
    {"servo.yaml, simulation", "servo.yaml", {"simulation.rtol=1e-8"}, 0},
    {"servo.yaml, sampled at 10 kHz (T = 100 us)",
     "servo.yaml",
     {"simulation.rtol=1e-8", "control.sample_rate=10000", "control.loop_delay=1e-4"},
     0},
#define OPTIMUM                                                                                    \
  "control.kp=2.077e6", "control.kd=1201", "control.ki=7.43e7",                                    \
    "control.derivative_filter_tau=1e-5", "pzt.kf=4860", "pzt.a1=0.137", "link.thickness=3.68e-3"
    {"servo optimum (docs/servo.md 7)", "servo.yaml", {"simulation.rtol=1e-8", OPTIMUM}, 0},
    {"servo optimum, F_c = 2 N, v_s = 1e-2 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", OPTIMUM, "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-2"},
     0},
    {"servo optimum, F_c = 2 N, v_s = 1e-3 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", OPTIMUM, "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-3"},
     0},
    {"servo optimum, F_c = 2 N, v_s = 1e-4 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", OPTIMUM, "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-4"},
     0},
    {"servo.yaml, F_c = 2 N, v_s = 1e-2 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-2", "manipulator.slider_disturbance=0",
      "control.ki=0"},
     0},
    {"servo.yaml, F_c = 2 N, v_s = 1e-3 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-3", "manipulator.slider_disturbance=0",
      "control.ki=0"},
     0},
    {"servo.yaml, F_c = 2 N, v_s = 1e-4 m/s",
     "servo.yaml",
     {"simulation.rtol=1e-8", "manipulator.rail_friction_coulomb=2",
      "manipulator.rail_friction_velocity=1e-4", "manipulator.slider_disturbance=0",
      "control.ki=0"},
     0},
  };
  static const bench_case sens_servo = {
    "servo.yaml, sensitivities (9)", "servo.yaml", {"simulation.rtol=1e-8"}, 1};
  static const bench_case tip = {
    "tip_patch.yaml, simulation", "tip_patch.yaml", {"simulation.rtol=1e-8"}, 0};
  static const bench_case tip_sens = {
    "tip_patch.yaml, sensitivities (7 of the 9)", "tip_patch.yaml", {"simulation.rtol=1e-8"}, 1};
  printf("%-48s %9s %8s %4s %8s %8s %10s\n", "case", "ms", "x paper", "runs", "steps", "rhs",
         "settling");
  double base = run_case(root, &plain, min_s, 0.0);
  double tbase = run_case(root, &tip, min_s, base);
  double first = 0.0;
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    double t = run_case(root, &cases[k], min_s, base);
    if (k == 0) first = t;
  }
  double sbase = run_case(root, &sens, min_s, base);
  double tsens = run_case(root, &tip_sens, min_s, base);
  double ss = run_case(root, &sens_servo, min_s, base);
  printf("servo.yaml: simulation %.2f x paper.yaml, %.2f x tip_patch.yaml; sensitivity run "
         "%.2f x paper.yaml's, %.2f x tip_patch.yaml's\n",
         first / base, first / tbase, ss / sbase, ss / tsens);
  return 0;
}
