/* test_gradients.c — every design parameter × every smooth metric: the
 * gradient from CVODES forward sensitivities against central finite
 * differences (flexpm/gradcheck.h), in both formulations, on designs that
 * are stable in closed loop, with and without PZT voltage saturation; the
 * settling-time jump detection on a constructed example; the withheld
 * gradients of an unstable loop; and the parameters that do not move the
 * model, left out of the integration without changing a bit.
 *
 * The reference (unsaturated): the analytic side runs at rtol 1e-12, the
 * finite differences at rtol 1e-13 (atol 1e-17), where every run's metric
 * carries integration noise of σ ≈ 1e-11 of itself, uncorrelated from one
 * p to the next (measured on the residual RMS: the scatter about a smooth
 * fit of 32 runs over p ± 8e-3 |p| is 9.5e-12 embedded, 2.9e-11 with the
 * multipliers; at rtol 1e-12 it is larger, and the multipliers keep
 * 2.3e-11 even at rtol 1e-14: their floor).  A stencil's error in
 * dm/dp, relative, is then ~σ / (h · ε) with ε = (p/m) dm/dp the metric's
 * elasticity, plus its truncation:
 *  - every parameter but the link thickness: the sixth-order central
 *    stencil with h = 1e-3 |p|.  Its worst entry is peak_voltage / pzt.a2
 *    at 6.2e-6, the same at rtol 1e-12, 1e-13 and 1e-14, i.e. truncation
 *    (at h = 3e-3 |p| it is 1.2e-3, so h cannot grow);
 *  - the link thickness: residual_rms has ε = 3e-3 in it, so the stencil's
 *    noise is 1.08 σ / (h ε) = 1e-5 (one sd) with the multipliers at
 *    h = 1e-3 |p| — the old failures, 1.2e-5 and 1.9e-5 — while its
 *    truncation forbids a larger h (sixth order: 1e-4 at h = 3e-3 |p|).
 *    Its reference is instead the slope of a least-squares odd polynomial
 *    of degree 9 through the half differences at p ± k · 5e-4 |p|,
 *    k = 1 … 16: 32 runs average the noise, and the degree holds the
 *    truncation over the ±8e-3 span (degree 5 leaves 1e-4, degree 7 and 9
 *    agree to 1e-6).  Measured against the converged analytic gradient
 *    (rtol 1e-13 and 1e-14 agree to 5e-9) on four independent sets of
 *    runs (both formulations, rtol 1e-13 and 1e-14): 1.8e-7 to 5.7e-7.
 * With both, the worst entry stays below 1e-5 by ~1.6x (the truncation of
 * peak_voltage / pzt.a2) and every residual_rms entry by > 3x, so 1e-5 is
 * a tolerance the analytic gradient must meet.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "flexpm/gradcheck.h"
#include "flexpm/sim.h"

/* Every design parameter whose term is in the model at p: the servo's
 * k_i, τ_f and τ_v (docs/servo.md) have no state at 0, where their
 * derivative is one-sided (tests/sens/test_servo_gradients.c checks them
 * where they are on). */
static int all_params(const fpm_params *p, int *ids)
{
  int n = 0;
  for (int k = 0; k < FPM_NDESIGN; k++)
    if (fpm_design_active(p, (fpm_design_id)k)) ids[n++] = k;
  return n;
}

/* Every metric but the Eq. (34) margins of modes above r. */
static int smooth_metrics(int r, int *ids)
{
  int n = 0;
  for (int k = 0; k < FPM_M_EQ34_MARGIN + r; k++)
    ids[n++] = k;
  return n;
}

/* The paper's manipulator with the first two modes: the PZT loop is
 * stable (test_modes.c: smallest damping ratio 0.0026). */
static void stable_design(fpm_params *p, fpm_formulation form)
{
  fpm_params_default(p);
  p->modes = 2;
  p->formulation = form;
  p->rtol = 1e-12;
  p->atol = 1e-16;
}

/* The gradcheck of every smooth metric in the parameters of p that are in
 * the model, but skip (or, with only = 1, in skip alone; skip < 0: none). */
static fpm_gradcheck_result *check_some(const fpm_params *p, const fpm_gradcheck_opts *o, int skip,
                                        int only)
{
  int all[FPM_NDESIGN], params[FPM_NDESIGN], metrics[FPM_NMETRICS], np = 0;
  int na = all_params(p, all), nm = smooth_metrics(p->modes, metrics);
  for (int k = 0; k < na; k++)
    if (only ? all[k] == skip : all[k] != skip) params[np++] = all[k];
  assert_true(np > 0);
  fpm_gradcheck_result *r = malloc(sizeof *r);
  fpm_error e;
  assert_non_null(r);
  if (fpm_gradcheck(p, params, np, metrics, nm, o, r, &e) != FPM_OK)
    fail_msg("gradcheck: %s", e.msg);
  return r;
}

static fpm_gradcheck_result *check(const fpm_params *p, const fpm_gradcheck_opts *o)
{
  return check_some(p, o, -1, 0);
}

static void report(const fpm_gradcheck_result *r, const char *what, double tol)
{
  int checked = 0;
  for (int j = 0; j < r->nm; j++)
    for (int k = 0; k < r->np; k++) {
      const fpm_gradcheck_entry *e = &r->e[j][k];
      checked += e->checked;
      if (e->checked && e->rel_err > tol)
        print_message("%s: %s / %s: analytic %.9e fd %.9e rel %.2e\n", what,
                      fpm_metric_name(r->metrics[j]), fpm_design_info_of(r->params[k])->name,
                      e->analytic, e->fd, e->rel_err);
    }
  print_message("%s: %d entries checked, worst relative error %.3e\n", what, checked, r->worst_rel);
}

static void unsaturated(fpm_formulation form)
{
  fpm_params p;
  fpm_gradcheck_opts o, ot;
  stable_design(&p, form);
  fpm_gradcheck_opts_default(&o); /* order 6, h = 1e-3 |p| */
  o.tol = 1e-5;
  o.fd_rtol = 1e-13; /* atol 1e-17 (scaled with rtol) */
  ot = o;            /* the thickness: see the top of the file */
  ot.points = 16;
  ot.degree = 9;
  ot.step = 5e-4;
  const char *name = form == FPM_FORM_EMBEDDED ? "embedded" : "multipliers";
  char tname[64];
  snprintf(tname, sizeof tname, "%s, link.thickness (fit)", name);
  fpm_gradcheck_result *r[2] = {check_some(&p, &o, FPM_DP_THICKNESS, 0),
                                check_some(&p, &ot, FPM_DP_THICKNESS, 1)};
  report(r[0], name, o.tol);
  report(r[1], tname, ot.tol);
  /* Everything here is smooth: all 11 × 11 entries are checked. */
  for (int q = 0; q < 2; q++) {
    for (int j = 0; j < r[q]->nm; j++)
      for (int k = 0; k < r[q]->np; k++)
        assert_true(r[q]->e[j][k].checked);
    assert_int_equal(r[q]->failures, 0);
    free(r[q]);
  }
}

static void embedded_unsaturated(void **st)
{
  (void)st;
  unsaturated(FPM_FORM_EMBEDDED);
}
static void multipliers_unsaturated(void **st)
{
  (void)st;
  unsaturated(FPM_FORM_MULTIPLIERS);
}

/* Gradients of one sensitivity run at the given tolerance. */
static void analytic_at(fpm_params p, double rtol, fpm_metric *out)
{
  int ids[FPM_NDESIGN], n = all_params(&p, ids);
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  p.rtol = rtol;
  p.atol = rtol * 1e-4;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, ids, n, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  for (int k = 0; k < FPM_NMETRICS; k++)
    out[k] = *fpm_sim_get_metric(s, k);
  fpm_sim_free(s);
  fpm_model_free(m);
}

/* With the voltage clamped at 2 V the right-hand side is continuous but
 * only piecewise smooth: the solution stays differentiable (sensitivities
 * need no jump where f is continuous), but the metrics are only C¹ in p,
 * so high-order stencils with large h do not apply, and the finite
 * differences scatter with the step and the tolerance (truncation falls
 * and integration noise grows as h shrinks).  Two checks:
 *  - the analytic gradient is converged: rtol 1e-10 and 1e-13 agree to
 *    1e-6 (measured: 8 digits), which no finite difference achieves here;
 *  - it lies within the range of the fourth-order references at rtol
 *    1e-13 over h = 1e-4, 3e-5, 1e-5 |p|, widened by 1e-4, and that range
 *    is itself narrower than 5e-3 (measured up to 2.4e-3). */
static void saturated(fpm_formulation form)
{
  static const double steps[3] = {1e-4, 3e-5, 1e-5};
  static fpm_metric loose[FPM_NMETRICS], tight[FPM_NMETRICS];
  fpm_params p;
  fpm_gradcheck_opts o;
  fpm_gradcheck_result *r[3];
  stable_design(&p, form);
  p.v_max = 2.0;
  analytic_at(p, 1e-10, loose);
  analytic_at(p, 1e-13, tight);
  p.rtol = 1e-13;
  p.atol = 1e-17;
  fpm_gradcheck_opts_default(&o);
  o.order = 4;
  for (int k = 0; k < 3; k++) {
    o.step = steps[k];
    r[k] = check(&p, &o);
  }
  double worst = 0.0, widest = 0.0, drift = 0.0;
  int nd = 0;
  for (int j = 0; j < r[0]->nm; j++)
    for (int k = 0; k < r[0]->np; k++) {
      const fpm_gradcheck_entry *e = &r[0]->e[j][k];
      int id = r[0]->metrics[j];
      if (!e->checked) {
        print_message("not checked: %s / %s: %s\n", fpm_metric_name(id),
                      fpm_design_info_of(r[0]->params[k])->name, e->note);
        nd++;
        continue;
      }
      double a = e->analytic, scale = fmax(fabs(a), e->floor), lo = INFINITY, hi = -INFINITY;
      drift = fmax(drift, fabs(loose[id].grad[k] - tight[id].grad[k]) / scale);
      for (int q = 0; q < 3; q++) {
        lo = fmin(lo, r[q]->e[j][k].fd);
        hi = fmax(hi, r[q]->e[j][k].fd);
      }
      double out = a < lo ? lo - a : a > hi ? a - hi : 0.0;
      worst = fmax(worst, out / scale);
      widest = fmax(widest, (hi - lo) / scale);
    }
  print_message("saturated (%s): analytic drift rtol 1e-10 → 1e-13 %.2e; outside the reference "
                "range by %.2e at most; reference spread up to %.2e; %d not differentiable\n",
                form == FPM_FORM_EMBEDDED ? "embedded" : "multipliers", drift, worst, widest, nd);
  /* Every metric stays differentiable: the voltage aggregate is of the
   * commanded voltage, which the clamp does not flatten. */
  assert_int_equal(nd, 0);
  assert_true(drift < 1e-6);
  assert_true(widest < 5e-3);
  assert_true(worst < 1e-4);
  for (int k = 0; k < 3; k++)
    free(r[k]);
}

static void embedded_saturated(void **st)
{
  (void)st;
  saturated(FPM_FORM_EMBEDDED);
}

/* The two formulations share only the model's terms: their sensitivity
 * runs must give the same gradients, with and without saturation. */
static void formulations_agree(void **st)
{
  (void)st;
  static fpm_metric emb[FPM_NMETRICS], mul[FPM_NMETRICS];
  for (int sat = 0; sat < 2; sat++) {
    fpm_params p;
    stable_design(&p, FPM_FORM_EMBEDDED);
    p.v_max = sat ? 2.0 : 200.0;
    analytic_at(p, 1e-11, emb);
    p.formulation = FPM_FORM_MULTIPLIERS;
    analytic_at(p, 1e-11, mul);
    double worst = 0.0;
    for (int id = 0; id < FPM_M_EQ34_MARGIN + 2; id++) {
      assert_int_equal(emb[id].differentiable, mul[id].differentiable);
      if (!emb[id].differentiable) continue;
      int ids[FPM_NDESIGN], n = all_params(&p, ids);
      for (int k = 0; k < n; k++) {
        double scale = fmax(fabs(emb[id].grad[k]),
                            1e-8 * fabs(emb[id].value) / fabs(fpm_design_get(&p, ids[k])));
        worst = fmax(worst, fabs(emb[id].grad[k] - mul[id].grad[k]) / scale);
      }
    }
    print_message("%s: embedded vs multipliers gradients, worst relative difference %.3e\n",
                  sat ? "saturated" : "unsaturated", worst);
    /* Both integrate to rtol 1e-11; the multipliers carry Baumgarte terms
     * instead of the projection, which moves the solution by ~1e-12. */
    assert_true(worst < 1e-6);
  }
}

/* Run the aluminium links without PZT (they ring after settling; the rigid
 * model is overdamped) with sensitivities to k_p and band b; output every
 * microsecond so that the sampled peaks are the true ones to ~1e-6. */
static fpm_metric settling_at_band(double band, double *peak_after)
{
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  p.settle_band = band;
  p.output_dt = 1e-6;
  int id = FPM_DP_KP;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, &id, 1, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  fpm_metric ts = *fpm_sim_get_metric(s, FPM_M_SETTLING_TIME);
  /* The largest local maximum of |e_x|, |e_y|, R|e_φ| after T_s (not the
   * value just after T_s, which is the band itself). */
  double R = fpm_model_circumradius(m), peak = 0.0;
  int c = fpm_sim_col(s, "ex");
  for (int k = 1; k + 1 < fpm_sim_nrows(s); k++) {
    const double *a = fpm_sim_row(s, k - 1), *b = fpm_sim_row(s, k), *d = fpm_sim_row(s, k + 1);
    for (int q = 0; q < 3; q++) {
      double f = q == 2 ? R : 1.0;
      double ea = f * fabs(a[c + q]), eb = f * fabs(b[c + q]), ed = f * fabs(d[c + q]);
      if (b[0] > ts.value && eb > ea && eb >= ed) peak = fmax(peak, eb);
    }
  }
  *peak_after = peak;
  fpm_sim_free(s);
  fpm_model_free(m);
  return ts;
}

/* The settling time jumps where an error peak touches the band.  Put the
 * band just above the largest peak after settling (the peak may then
 * cross it: T_s would jump later), and just below it (the last excursion
 * may vanish: T_s would jump earlier); both must be reported instead of a
 * gradient, while the 20 µm case is differentiable. */
static void settling_jump_detected(void **st)
{
  (void)st;
  double peak, dummy;
  fpm_metric ts = settling_at_band(20e-6, &peak);
  assert_true(ts.defined && ts.differentiable);
  assert_true(peak > 0.0 && peak < 20e-6);
  const double bands[2] = {peak * (1.0 + 3e-4), peak * (1.0 - 3e-4)};
  for (int k = 0; k < 2; k++) {
    ts = settling_at_band(bands[k], &dummy);
    print_message("band %.9e m (peak %.9e m): %s\n", bands[k], peak, ts.note);
    assert_true(ts.defined);
    assert_false(ts.differentiable);
    assert_non_null(strstr(ts.note, "not differentiable"));
  }
}

/* The paper's PZT design with r = 3 is unstable (mode 3, Eq. 34): the
 * trajectory gradients are withheld; the design-only ones are not. */
static void unstable_loop_withheld(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.horizon = 0.03;
  int ids[2] = {FPM_DP_KF, FPM_DP_A1};
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  double zmin;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, ids, 2, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  assert_false(fpm_sim_sens_stable(s, &zmin));
  assert_true(zmin < -0.3);
  for (int id = 0; id < FPM_M_MOVING_MASS; id++) {
    const fpm_metric *M = fpm_sim_get_metric(s, id);
    assert_false(M->differentiable);
    assert_non_null(strstr(M->note, "unstable"));
  }
  assert_true(fpm_sim_get_metric(s, FPM_M_MOVING_MASS)->differentiable);
  assert_true(fpm_sim_get_metric(s, FPM_M_EQ34_MARGIN + 2)->differentiable);
  fpm_sim_free(s);
  fpm_model_free(m);
}

/* One sensitivity run of p for the parameters ids, kept in full. */
typedef struct {
  fpm_metric metric[FPM_NMETRICS];
  fpm_sim_stats stats;
  int integrated, nrows;
  double *rows; /* nrows × (1 + 3n) */
} sens_run;

static void run_sens(const fpm_params *p, const int *ids, int n, sens_run *r)
{
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, ids, n, &e), FPM_OK);
  fpm_sim_record_sensitivities(s, 1);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  for (int id = 0; id < FPM_NMETRICS; id++)
    r->metric[id] = *fpm_sim_get_metric(s, id);
  r->stats = *fpm_sim_get_stats(s);
  r->integrated = fpm_sim_sens_integrated(s);
  r->nrows = fpm_sim_sens_nrows(s);
  const size_t nc = 1 + 3 * (size_t)n;
  r->rows = malloc(sizeof(double) * nc * (size_t)r->nrows);
  assert_non_null(r->rows);
  for (int k = 0; k < r->nrows; k++)
    memcpy(r->rows + nc * (size_t)k, fpm_sim_sens_row(s, k), sizeof(double) * nc);
  fpm_sim_free(s);
  fpm_model_free(m);
}

/* With the PZT off, pzt.a1, pzt.a2 and pzt.kf do not move the model: their
 * sensitivities are zero at every t, and CVODES integrates only the others.
 * A run for six parameters, three of them such, interleaved, must then give
 * bit for bit what a run for the other three gives (steps, gradients,
 * sensitivity rows), with every trajectory gradient of the three exactly
 * zero and their design-only gradients (the Eq. (34) margins) as a run of
 * those three alone gives them; with the PZT on, all are integrated. */
static void zero_directions_left_out(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  p.horizon = 0.05;
  const int all[6] = {FPM_DP_A1, FPM_DP_KP, FPM_DP_A2, FPM_DP_KD, FPM_DP_KF, FPM_DP_THICKNESS};
  const int live_at[3] = {1, 3, 5}, dead_at[3] = {0, 2, 4};
  const int live[3] = {FPM_DP_KP, FPM_DP_KD, FPM_DP_THICKNESS};
  const int dead[3] = {FPM_DP_A1, FPM_DP_A2, FPM_DP_KF};
  sens_run a, b, c;
  run_sens(&p, all, 6, &a);
  run_sens(&p, live, 3, &b);
  run_sens(&p, dead, 3, &c);
  assert_int_equal(a.integrated, 3);
  assert_int_equal(b.integrated, 3);
  assert_int_equal(c.integrated, 1); /* CVODES needs one */
  assert_memory_equal(&a.stats, &b.stats, sizeof a.stats);
  for (int id = 0; id < FPM_NMETRICS; id++) {
    const fpm_metric *A = &a.metric[id], *B = &b.metric[id], *C = &c.metric[id];
    assert_memory_equal(&A->value, &B->value, sizeof A->value);
    assert_int_equal(A->differentiable, B->differentiable);
    for (int j = 0; j < 3; j++) {
      assert_memory_equal(&A->grad[live_at[j]], &B->grad[j], sizeof(double));
      if (id < FPM_M_MOVING_MASS) assert_true(A->grad[dead_at[j]] == 0.0);
      assert_memory_equal(&A->grad[dead_at[j]], &C->grad[j], sizeof(double));
    }
  }
  assert_int_equal(a.nrows, b.nrows);
  assert_true(a.nrows > 100);
  for (int k = 0; k < a.nrows; k++) {
    const double *ra = a.rows + 19 * (size_t)k, *rb = b.rows + 10 * (size_t)k;
    assert_memory_equal(ra, rb, sizeof(double));
    for (int j = 0; j < 3; j++)
      for (int q = 0; q < 3; q++) {
        assert_memory_equal(&ra[1 + 3 * live_at[j] + q], &rb[1 + 3 * j + q], sizeof(double));
        assert_true(ra[1 + 3 * dead_at[j] + q] == 0.0);
      }
  }
  free(a.rows);
  free(b.rows);
  free(c.rows);
  p.pzt_enabled = 1;
  p.modes = 2;
  run_sens(&p, all, 6, &a);
  assert_int_equal(a.integrated, 6);
  free(a.rows);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(embedded_unsaturated),     cmocka_unit_test(multipliers_unsaturated),
    cmocka_unit_test(embedded_saturated),       cmocka_unit_test(formulations_agree),
    cmocka_unit_test(settling_jump_detected),   cmocka_unit_test(unstable_loop_withheld),
    cmocka_unit_test(zero_directions_left_out),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
