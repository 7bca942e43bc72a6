/* test_restart_jacobian.c — the Jacobian kept across a restart (driver.c
 * reinit_here, newton.c fpm_newton_linsys): where a run restarts CVODES at
 * a clamp switch or a sampled command, the Newton iteration goes on with
 * the Jacobian made before it (fpm_sim_set_fresh_jacobian_at_restart).
 *
 *   - where nothing restarts after t = 0 (aluminium, no PZT) the run is the
 *     same bits either way;
 *   - where it restarts (the paper's saturating patch in both formulations,
 *     a controller sampled at 2 kHz, the patch near the tip with
 *     sensitivities), it makes fewer Jacobians, and
 *     every metric, the trajectory and the gradients agree with the fresh
 *     Jacobians' run within the integrator's tolerance: rtol 1e-8, and for
 *     the saturating case the 6.3e-6 by which its metrics at rtol 1e-8 differ
 *     from a reference at 1e-12 (docs/performance.md, Tolerances), twice;
 *   - runs of one sim repeat bit for bit (no Jacobian of the last run is
 *     kept into the next).
 */
#include <string.h>

#include "simtest.h"

typedef struct {
  fpm_model *m;
  fpm_sim *s;
} run;

static void run_once(run *r, const fpm_params *p, int fresh, const char *const *sens, int ns)
{
  fpm_error e;
  if (fpm_model_create(p, &r->m, &e) != FPM_OK) fail_msg("model: %s", e.msg);
  if (fpm_sim_create(r->m, &r->s, &e) != FPM_OK) fail_msg("sim: %s", e.msg);
  fpm_sim_set_fresh_jacobian_at_restart(r->s, fresh);
  if (ns > 0) {
    int ids[FPM_NDESIGN];
    for (int k = 0; k < ns; k++)
      assert_true((ids[k] = fpm_design_find(sens[k])) >= 0);
    if (fpm_sim_set_sensitivities(r->s, ids, ns, &e) != FPM_OK) fail_msg("sens: %s", e.msg);
  }
  if (fpm_sim_run(r->s, &e) != FPM_OK) fail_msg("run: %s", e.msg);
}

static void run_free(run *r)
{
  fpm_sim_free(r->s);
  fpm_model_free(r->m);
}

static int same_rows(const run *a, const run *b)
{
  int n = fpm_sim_nrows(a->s), nc = fpm_sim_ncols(a->s);
  if (n != fpm_sim_nrows(b->s)) return 0;
  for (int k = 0; k < n; k++)
    if (memcmp(fpm_sim_row(a->s, k), fpm_sim_row(b->s, k), sizeof(double) * (size_t)nc) != 0)
      return 0;
  return 1;
}

/* The largest relative difference of the metrics (and, with ns > 0, of
 * their gradients, relative to the largest |p_i g_i| of each metric). */
static double metric_diff(const run *a, const run *b, int ns, double *grad_diff)
{
  double d = 0.0, g = 0.0;
  for (int id = 0; id < FPM_M_MOVING_MASS; id++) {
    const fpm_metric *u = fpm_sim_get_metric(a->s, (fpm_metric_id)id);
    const fpm_metric *v = fpm_sim_get_metric(b->s, (fpm_metric_id)id);
    assert_int_equal(u->defined, v->defined);
    if (!u->defined) continue;
    d = fmax(d, fabs(u->value - v->value) / fmax(fabs(u->value), 1e-300));
    if (!u->differentiable || !v->differentiable) continue;
    double big = 0.0, diff = 0.0;
    for (int k = 0; k < ns; k++) {
      big = fmax(big, fabs(u->grad[k]));
      diff = fmax(diff, fabs(u->grad[k] - v->grad[k]));
    }
    if (big > 0.0) g = fmax(g, diff / big);
  }
  if (grad_diff) *grad_diff = g;
  return d;
}

/* fresh against kept: returns the kept run's and fresh run's Jacobians. */
static void compare(const fpm_params *p, const char *what, double tol, const char *const *sens,
                    int ns, long *jac_kept, long *jac_fresh)
{
  run a, b;
  run_once(&a, p, 1, sens, ns);
  run_once(&b, p, 0, sens, ns);
  const fpm_sim_stats *u = fpm_sim_get_stats(a.s), *v = fpm_sim_get_stats(b.s);
  double gd, md = metric_diff(&a, &b, ns, &gd);
  double pose = sim_pose_diff(&(simrun){a.m, a.s}, &(simrun){b.m, b.s});
  printf("  %s: Jacobians %ld fresh, %ld kept; steps %ld, %ld; metrics %.2e, gradients %.2e, "
         "pose %.2e m apart\n",
         what, u->jac_evals, v->jac_evals, u->steps, v->steps, md, gd, pose);
  assert_true(md <= tol);
  assert_true(gd <= tol);
  assert_true(pose <= tol * p->stroke);
  *jac_fresh = u->jac_evals;
  *jac_kept = v->jac_evals;
  run_free(&a);
  run_free(&b);
}

static void no_restart(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  run a, b;
  run_once(&a, &p, 1, NULL, 0);
  run_once(&b, &p, 0, NULL, 0);
  assert_true(same_rows(&a, &b));
  assert_int_equal(fpm_sim_get_stats(a.s)->jac_evals, fpm_sim_get_stats(b.s)->jac_evals);
  run_free(&a);
  run_free(&b);
}

static void saturating(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p); /* the paper's patch: the voltage saturates */
  long kept, fresh;
  compare(&p, "paper, saturating, embedded", 2 * 6.3e-6, NULL, 0, &kept, &fresh);
  assert_true(3 * kept < fresh);
  assert_true(kept > 50); /* and CVODES still makes new ones where it would (173) */
  p.formulation = FPM_FORM_MULTIPLIERS;
  compare(&p, "paper, saturating, multipliers", 2 * 6.3e-6, NULL, 0, &kept, &fresh);
  assert_true(3 * kept < fresh);
}

static void sampled_controller(void **st)
{
  (void)st;
  fpm_params p;
  params_sampled_2khz(&p);
  long kept, fresh;
  compare(&p, "servo sampled at 2 kHz", 1e-6, NULL, 0, &kept, &fresh);
  assert_true(kept < fresh);
}

/* The patch near the tip (configs/tip_patch.yaml): its voltage clamps for
 * a while during the move, and the gradients are differentiable. */
static void tip_patch_gradients(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.a1 = 0.145;
  p.a2 = 0.195;
  static const char *const sens[] = {"control.kp", "control.kd", "pzt.kf", "link.thickness"};
  long kept, fresh;
  compare(&p, "tip patch, 4 sensitivities", 1e-6, sens, 4, &kept, &fresh);
  assert_true(kept < fresh);
}

/* The sampled controller restarts at t = 0 too (its first sample), where
 * the Jacobian of the previous run must not be kept. */
static void repeated(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.horizon = 0.03;
  p.sample_rate = 2000.0;
  run a, b;
  run_once(&a, &p, 0, NULL, 0);
  run_once(&b, &p, 0, NULL, 0);
  fpm_error e;
  for (int k = 0; k < 2; k++)
    assert_int_equal(fpm_sim_run(b.s, &e), FPM_OK);
  assert_true(fpm_sim_get_stats(a.s)->clamp_switches > 10);
  assert_true(same_rows(&a, &b));
  assert_int_equal(fpm_sim_get_stats(a.s)->jac_evals, fpm_sim_get_stats(b.s)->jac_evals);
  run_free(&a);
  run_free(&b);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(no_restart),         cmocka_unit_test(saturating),
    cmocka_unit_test(sampled_controller), cmocka_unit_test(tip_patch_gradients),
    cmocka_unit_test(repeated),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
