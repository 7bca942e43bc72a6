/* tolerance.c — the integrator tolerance's convergence study
 * (docs/performance.md §tolerance): for shipped configs, every trajectory
 * metric and its gradient with respect to the design parameters of the
 * co-design studies, at rtol = 1e-3 … 1e-10 (atol as the config has it),
 * against a reference at rtol 1e-12, atol 1e-15, with sensitivities (as
 * studies run) and without (as `simulate` runs); steps and time of each.
 *
 * Metric error: |m − m_ref| / |m_ref|, the largest over the defined
 * metrics (target ≤ 1e-3, 0.1 %).  Gradient error, per metric: the largest
 * |p_i (g_i − g_ref,i)| over the largest |p_i g_ref,i| (the gradient in
 * relative parameters, so that units do not matter), the largest over the
 * differentiable metrics (target ≤ 1e-4).  Each config ends with the
 * loosest rtol at which it meets both, and does at every tighter rtol.
 * About 30 s.
 *
 * usage: tolerance [SOURCE_ROOT (default .)]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/clock.h"
#include "flexpm/config.h"
#include "flexpm/sim.h"

static const char *const configs[] = {"aluminium.yaml", "aluminium_pzt.yaml", "tip_patch.yaml",
                                      "servo.yaml",     "servo_optimum.yaml", "stiff730.yaml",
                                      "paper.yaml"};
#define NCONFIGS (int)(sizeof configs / sizeof configs[0])

/* The design variables of problems/codesign_servo.yaml (those of
 * problems/codesign.yaml and more), where the config has them. */
static const char *const vars[] = {"pzt.a1",         "pzt.a2",     "control.kp",
                                   "control.kd",     "pzt.kf",     "link.width",
                                   "link.thickness", "control.ki", "control.derivative_filter_tau"};
#define NVARS (int)(sizeof vars / sizeof vars[0])

static const double rtols[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
#define NRTOLS (int)(sizeof rtols / sizeof rtols[0])

typedef struct {
  fpm_metric m[FPM_NMETRICS];
  double p[NVARS];
  int np;
  double seconds;
  long steps;
} run_result;

static void run(const char *root, const char *config, double rtol, double atol, int sens,
                run_result *r)
{
  char path[1200], set_r[64], set_a[64];
  snprintf(path, sizeof path, "%s/configs/%s", root, config);
  snprintf(set_r, sizeof set_r, "simulation.rtol=%.17g", rtol);
  snprintf(set_a, sizeof set_a, "simulation.atol=%.17g", atol);
  const char *sets[2] = {set_r, set_a};
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  int ids[NVARS];
  if (fpm_config_load(path, sets, atol > 0 ? 2 : 1, &cfg, &e) ||
      fpm_model_create(fpm_config_params(cfg), &m, &e) || fpm_sim_create(m, &s, &e))
    goto fail;
  const fpm_params *p = fpm_config_params(cfg);
  r->np = 0;
  for (int k = 0; k < NVARS; k++) {
    int id = fpm_design_find(vars[k]);
    if (id >= 0 && fpm_design_active(p, (fpm_design_id)id)) {
      r->p[r->np] = fpm_design_get(p, (fpm_design_id)id);
      ids[r->np++] = id;
    }
  }
  if (sens && fpm_sim_set_sensitivities(s, ids, r->np, &e)) goto fail;
  double t0 = fpm_clock_monotonic();
  if (fpm_sim_run(s, &e)) goto fail;
  r->seconds = fpm_clock_monotonic() - t0;
  r->steps = fpm_sim_get_stats(s)->steps;
  /* every metric: those that need no simulation (moving mass, Eq. (34))
   * are the same at every rtol, so they add no error */
  for (int id = 0; id < FPM_NMETRICS; id++)
    r->m[id] = *fpm_sim_get_metric(s, (fpm_metric_id)id);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  return;
fail:
  fprintf(stderr, "tolerance: %s at rtol %g: %s\n", config, rtol, e.msg);
  exit(1);
}

/* The errors of r against the reference, as the header says. */
static void errors(const run_result *r, const run_result *ref, double *em, double *eg,
                   const char **worst_m, const char **worst_g)
{
  *em = *eg = 0.0;
  for (int id = 0; id < FPM_NMETRICS; id++) {
    const fpm_metric *a = &r->m[id], *b = &ref->m[id];
    if (!a->defined || !b->defined) continue;
    double d = fabs(a->value - b->value) / fmax(fabs(b->value), 1e-300);
    if (d > *em) *em = d, *worst_m = fpm_metric_name((fpm_metric_id)id);
    if (!a->differentiable || !b->differentiable) continue;
    double num = 0.0, den = 0.0;
    for (int k = 0; k < r->np; k++) {
      num = fmax(num, fabs(r->p[k] * (a->grad[k] - b->grad[k])));
      den = fmax(den, fabs(r->p[k] * b->grad[k]));
    }
    if (den > 0.0 && num / den > *eg)
      *eg = num / den, *worst_g = fpm_metric_name((fpm_metric_id)id);
  }
}

int main(int argc, char **argv)
{
  const char *root = argc > 1 ? argv[1] : ".";
  printf("%-18s %6s %6s %7s %9s %-18s %9s %-18s %6s %7s %9s %-18s\n", "", "", "with", "sens", "",
         "", "", "", "plain", "run", "", "");
  printf("%-18s %6s %6s %7s %9s %-18s %9s %-18s %6s %7s %9s %-18s\n", "config", "rtol", "steps",
         "ms", "metric", "(worst)", "gradient", "(worst)", "steps", "ms", "metric", "(worst)");
  for (int c = 0; c < NCONFIGS; c++) {
    run_result ref, r;
    run_result plain_ref, plain;
    run(root, configs[c], 1e-12, 1e-15, 1, &ref);
    run(root, configs[c], 1e-12, 1e-15, 0, &plain_ref);
    double loosest = 0.0;
    int ok_below = 1;
    for (int k = NRTOLS - 1; k >= 0; k--) { /* tight to loose */
      run(root, configs[c], rtols[k], 0.0, 1, &r);
      run(root, configs[c], rtols[k], 0.0, 0, &plain);
      double em, eg, ep, unused;
      const char *wm = "-", *wg = "-", *wp = "-", *wu = "-";
      errors(&r, &ref, &em, &eg, &wm, &wg);
      errors(&plain, &plain_ref, &ep, &unused, &wp, &wu);
      ok_below = ok_below && em <= 1e-3 && ep <= 1e-3 && eg <= 1e-4;
      if (ok_below) loosest = rtols[k];
      printf("%-18s %6.0e %6ld %7.1f %9.2e %-18s %9.2e %-18s %6ld %7.1f %9.2e %-18s\n", configs[c],
             rtols[k], r.steps, 1e3 * r.seconds, em, wm, eg, wg, plain.steps, 1e3 * plain.seconds,
             ep, wp);
    }
    printf("%s: the loosest rtol meeting 0.1 %% (metrics, both runs) and 1e-4 (gradients) at "
           "every rtol below it: %g\n\n",
           configs[c], loosest);
  }
  return 0;
}
