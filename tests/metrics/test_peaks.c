/* test_peaks.c — the KS aggregates of the peak quantities (src/metrics/
 * peaks.c) against their definition, evaluated directly in long double:
 *
 *   KS(|x|) = (1/ρ) ln Σ_k [exp(ρ x_k) + exp(−ρ x_k)],
 *   dKS/dp  = Σ_k sinh(ρ x_k) dx_k/dp / Σ_k cosh(ρ x_k),
 *
 * over samples that grow from zero to 1.2 v_max, so that the voltage's
 * ρ·c reaches 480 (exp(ρ·c) alone would be 1e208: the running shift must
 * keep every term at most 1), the force stays small, the deflection passes
 * through zero.  Values within 1e-14 of their scale, gradients within 1e-12
 * relative, the exact maxima exact. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "flexpm/model.h"
#include "flexpm/peaks.h"

enum { N = 400, CH = 3 };

typedef struct {
  long double c, s, g; /* running max, Σ cosh-like sum, Σ sinh·dx */
  double max;
} ref_ks;

/* Add the pair ±x (derivative dx) to the reference, in the shifted form
 * that long double holds without overflow for ρ|x| up to 11000. */
static void ref_add(ref_ks *r, double rho, double x, double dx)
{
  long double a = fabsl((long double)x);
  if (a > r->c) {
    long double f = expl(rho * (r->c - a));
    r->s *= f;
    r->g *= f;
    r->c = a;
  }
  long double wp = expl(rho * (a - r->c)), wm = expl(-rho * (a + r->c));
  r->s += wp + wm;
  r->g += (x > 0 ? wp - wm : wm - wp) * dx;
  r->max = fmax(r->max, (double)a);
}

static double ref_value(const ref_ks *r, double rho)
{
  return (double)(r->c + logl(r->s) / rho);
}

static void test_ks_against_definition(void **state)
{
  (void)state;
  fpm_params p;
  fpm_params_default(&p);
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  const int r = m->r;
  fpm_peaks pk;
  fpm_peaks_init(&pk, m, 1);
  ref_ks rv = {-1.0L, 0, 0, 0}, rf = {-1.0L, 0, 0, 0}, rw = {-1.0L, 0, 0, 0};
  rv.c = rf.c = rw.c = -INFINITY;
  const double rho_v = p.ks_rho / p.v_max, rho_f = p.ks_rho / p.force_ref,
               rho_w = p.ks_rho / p.deflection_ref;
  static double dq[1][9 + 3 * FPM_MAX_MODES];
  double dF[1][3], dV[1][3];
  fpm_model_dot md;
  memset(&md, 0, sizeof md);
  /* ISO C before C23 does not convert double (*)[n] to const double (*)[n] */
  fpm_peaks_dsample d = {(const double(*)[9 + 3 * FPM_MAX_MODES]) dq, (const double(*)[3])dF,
                         (const double(*)[3])dV, &md};
  for (int k = 0; k < N; k++) {
    double s = (double)k / (N - 1), q[9 + 3 * FPM_MAX_MODES] = {0};
    fpm_inputs u;
    memset(&u, 0, sizeof u);
    memset(dq, 0, sizeof dq);
    for (int i = 0; i < CH; i++) {
      u.V_cmd[i] = 1.2 * p.v_max * s * sin(7.0 * s + i);
      u.F_cmd[i] = 0.6 * p.force_ref * cos(5.0 * s + 2.0 * i); /* ρ|F| ≤ 240 */
      dV[0][i] = 3.0 + s * i;
      dF[0][i] = -1.0 + s;
      for (int j = 0; j < r; j++) {
        q[FPM_Q_ETA(r, i, j)] = 0.8e-3 * sin(11.0 * s + j + i) / (j + 1);
        dq[0][FPM_Q_ETA(r, i, j)] = 0.01 * (j + 1);
      }
    }
    fpm_peaks_add(&pk, m, q, &u, &d);
    for (int i = 0; i < CH; i++) {
      ref_add(&rv, rho_v, u.V_cmd[i], dV[0][i]);
      ref_add(&rf, rho_f, u.F_cmd[i], dF[0][i]);
      double w = 0.0, dw = 0.0;
      for (int j = 0; j < r; j++) {
        w += q[FPM_Q_ETA(r, i, j)];
        dw += dq[0][FPM_Q_ETA(r, i, j)];
      }
      ref_add(&rw, rho_w, w, dw);
    }
  }
  assert_true(rho_v * rv.max > 300.0); /* the large-exponent case is reached */
  const struct {
    const fpm_ks *k;
    const ref_ks *r;
    double rho;
  } c[] = {{&pk.ks[FPM_PEAK_V], &rv, rho_v},
           {&pk.ks[FPM_PEAK_F], &rf, rho_f},
           {&pk.ks[FPM_PEAK_W], &rw, rho_w}};
  for (size_t t = 0; t < sizeof c / sizeof c[0]; t++) {
    double v = fpm_ks_value(c[t].k), want = ref_value(c[t].r, c[t].rho), g;
    assert_true(fabs(v - want) <= 1e-14 * c[t].r->max);
    assert_true(v >= c[t].r->max); /* an upper bound */
    assert_true(c[t].k->max == c[t].r->max);
    fpm_ks_gradient(c[t].k, 1, &g);
    double gwant = (double)(c[t].r->g / c[t].r->s);
    assert_true(fabs(g - gwant) <= 1e-12 * fabs(gwant));
  }
  fpm_model_free(m);
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_ks_against_definition)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
