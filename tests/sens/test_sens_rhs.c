/* test_sens_rhs.c — the sensitivity right-hand sides of both formulations
 * (∂f/∂y s + ∂f/∂p), and the tangents of the constraint forces λ, against
 * central differences of the right-hand sides,
 * at random states along the move, for every design parameter, both
 * kinetic energies and r = 0, 1, 3.
 *
 * Step h = 1e-6 of each variable's scale: truncation O(h²) and rounding
 * O(eps/h) both stay near 1e-10 of the accelerations, so 1e-6 relative to
 * the largest term catches any missing term (an O(1) error) with margin.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "embedded.h"
#include "multipliers.h"

static double urand(uint64_t *s)
{
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return ((*s >> 11) * (1.0 / 9007199254740992.0)) * 2.0 - 1.0;
}

static fpm_model *make(const fpm_params *p)
{
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  return m;
}

/* A random embedded state near the home pose: small pose offsets,
 * deflections and rates of the size seen along the move. */
static void random_y(const fpm_model *m, uint64_t *g, double *y)
{
  const int nz = 3 + 3 * m->r;
  y[0] = 2e-3 * urand(g);
  y[1] = 2e-4 * urand(g);
  y[2] = m->p.home_phi + 1e-3 * urand(g);
  for (int k = 3; k < nz; k++)
    y[k] = 3e-4 * urand(g);
  for (int k = 0; k < 3; k++)
    y[nz + k] = 0.3 * urand(g);
  for (int k = 3; k < nz; k++)
    y[nz + k] = 0.3 * urand(g);
}

/* z̈ into acc[0..nz) and the constraint forces λ into acc[nz..nz+6). */
static double rhs_embedded(const fpm_model *m, double t, const double *y, double *acc)
{
  fpm_embedded_work *w = calloc(1, sizeof *w);
  fpm_error e;
  assert_int_equal(fpm_embedded_primal(m, t, y, w, &e), FPM_OK);
  const int nz = 3 + 3 * m->r;
  double amax = 0.0;
  for (int k = 0; k < nz; k++) {
    acc[k] = w->zdd[k];
    amax = fmax(amax, fabs(acc[k]));
  }
  memcpy(acc + nz, w->lambda, sizeof w->lambda);
  free(w);
  return amax;
}

/* Largest |λ| (6 values at v), for scaling the force comparisons. */
static double lam_scale(const double *v)
{
  double s = 0.0;
  for (int k = 0; k < 6; k++)
    s = fmax(s, fabs(v[k]));
  return s;
}

static void embedded_case(int r, fpm_kinetic_energy ke, double v_max, double *worst_state,
                          double *worst_param)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = r;
  p.kinetic_energy = ke;
  p.v_max = v_max;
  fpm_model *m = make(&p);
  const int nz = 3 + 3 * r, ny = 2 * nz;
  uint64_t g = 42 + (uint64_t)r;
  fpm_embedded_work *w = calloc(1, sizeof *w);
  for (int trial = 0; trial < 4; trial++) {
    double t = 0.001 + 0.002 * trial, y[66], s[66], yp[66], ym[66], sdot[66], dq[33], dqd[33];
    double ap[40], am[40], dlam[6];
    fpm_error e;
    random_y(m, &g, y);
    assert_int_equal(fpm_embedded_primal(m, t, y, w, &e), FPM_OK);
    /* State direction. */
    for (int k = 0; k < ny; k++)
      s[k] = urand(&g) * (k < 3 ? 1e-3 : k < nz ? 1e-4 : 0.1);
    fpm_model_dot md0;
    memset(&md0, 0, sizeof md0);
    fpm_embedded_tangent(m, w, s, &md0, sdot, dq, dqd, dlam);
    const double h = 1e-6;
    for (int k = 0; k < ny; k++) {
      yp[k] = y[k] + h * s[k];
      ym[k] = y[k] - h * s[k];
    }
    double amax = fmax(rhs_embedded(m, t, yp, ap), rhs_embedded(m, t, ym, am));
    for (int k = 0; k < nz; k++)
      *worst_state =
        fmax(*worst_state, fabs((ap[k] - am[k]) / (2 * h) - sdot[nz + k]) / fmax(amax, 1e-30));
    /* δλ against the difference of the recovered forces, relative to the
     * largest force change in the direction (h-scaled) or the forces. */
    double lmax = fmax(lam_scale(ap + nz), lam_scale(dlam));
    for (int k = 0; k < 6; k++)
      *worst_state = fmax(*worst_state, fabs((ap[nz + k] - am[nz + k]) / (2 * h) - dlam[k]) / lmax);
    /* Each design parameter, s = 0. */
    memset(s, 0, sizeof s);
    for (int id = 0; id < FPM_NDESIGN; id++) {
      if (!fpm_design_active(&p, (fpm_design_id)id))
        continue; /* a servo term that is off: no state, nothing to compare (h = 0) */
      double v = fpm_design_get(&p, (fpm_design_id)id), hp = 1e-6 * fabs(v);
      fpm_params pp = p, pm = p;
      fpm_design_set(&pp, (fpm_design_id)id, v + hp);
      fpm_design_set(&pm, (fpm_design_id)id, v - hp);
      fpm_model *mp = make(&pp), *mm = make(&pm);
      fpm_model_dot md;
      fpm_design_model_dot(m, (fpm_design_id)id, &md);
      fpm_embedded_tangent(m, w, s, &md, sdot, dq, dqd, dlam);
      amax = fmax(rhs_embedded(mp, t, y, ap), rhs_embedded(mm, t, y, am));
      double err = 0.0, lmax = lam_scale(ap + nz);
      for (int k = 0; k < nz; k++)
        err = fmax(err, fabs((ap[k] - am[k]) / (2 * hp) - sdot[nz + k]) * fabs(v) / amax);
      for (int k = 0; k < 6; k++)
        err = fmax(err, fabs((ap[nz + k] - am[nz + k]) / (2 * hp) - dlam[k]) * fabs(v) / lmax);
      if (err > 1e-6)
        print_message("r %d ke %d v_max %g: %s: %.3e\n", r, ke, v_max, fpm_design_info_of(id)->name,
                      err);
      *worst_param = fmax(*worst_param, err);
      fpm_model_free(mp);
      fpm_model_free(mm);
    }
  }
  free(w);
  fpm_model_free(m);
}

static void embedded_sens_rhs(void **st)
{
  (void)st;
  double ws = 0.0, wp = 0.0;
  const int rs[] = {0, 1, 3};
  for (int ri = 0; ri < 3; ri++)
    for (int ke = 0; ke < 2; ke++)
      embedded_case(rs[ri], (fpm_kinetic_energy)ke, 1e9, &ws, &wp);
  print_message("embedded: state directions %.3e, parameter directions %.3e\n", ws, wp);
  assert_true(ws < 1e-6);
  assert_true(wp < 1e-6);
}

/* A full (q, q̇) near the manifold: consistent coordinates plus a small
 * violation, since the multiplier right-hand side is defined everywhere. */
static void random_full(const fpm_model *m, uint64_t *g, double *y)
{
  const int n = m->n, nz = 3 + 3 * m->r;
  double z[66];
  fpm_error e;
  random_y(m, g, z);
  assert_int_equal(fpm_model_complete_state(m, z, z + nz, y, y + n, &e), FPM_OK);
  for (int k = 0; k < 2 * n; k++)
    y[k] += 1e-7 * urand(g);
}

/* q̈ into acc[0..n) and λ into acc[n..n+6). */
static double rhs_mult(const fpm_model *m, double t, const double *y, double *acc, double alpha)
{
  fpm_mult_work *w = calloc(1, sizeof *w);
  fpm_error e;
  w->alpha = alpha;
  assert_int_equal(fpm_multipliers_primal(m, t, y, w, &e), FPM_OK);
  double amax = 0.0;
  for (int k = 0; k < m->n; k++) {
    acc[k] = w->acc[k];
    amax = fmax(amax, fabs(acc[k]));
  }
  memcpy(acc + m->n, w->lambda, sizeof w->lambda);
  free(w);
  return amax;
}

static void mult_case(int r, fpm_kinetic_energy ke, double alpha, double *worst_state,
                      double *worst_param)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = r;
  p.kinetic_energy = ke;
  p.v_max = 1e9;
  p.formulation = FPM_FORM_MULTIPLIERS;
  p.baumgarte = alpha;
  fpm_model *m = make(&p);
  const int n = m->n, ny = 2 * n;
  uint64_t g = 4242 + (uint64_t)r;
  fpm_mult_work *w = calloc(1, sizeof *w);
  for (int trial = 0; trial < 4; trial++) {
    double t = 0.001 + 0.002 * trial, y[66], s[66], yp[66], ym[66], sdot[66], ap[40], am[40];
    double dlam[6];
    fpm_error e;
    random_full(m, &g, y);
    w->alpha = alpha;
    assert_int_equal(fpm_multipliers_primal(m, t, y, w, &e), FPM_OK);
    for (int k = 0; k < ny; k++)
      s[k] = urand(&g) * (k < n ? 1e-4 : 0.1);
    fpm_model_dot md0;
    memset(&md0, 0, sizeof md0);
    fpm_multipliers_tangent(m, y, w, s, &md0, sdot, dlam);
    const double h = 1e-6;
    for (int k = 0; k < ny; k++) {
      yp[k] = y[k] + h * s[k];
      ym[k] = y[k] - h * s[k];
    }
    double amax = fmax(rhs_mult(m, t, yp, ap, alpha), rhs_mult(m, t, ym, am, alpha));
    for (int k = 0; k < n; k++)
      *worst_state = fmax(*worst_state, fabs((ap[k] - am[k]) / (2 * h) - sdot[n + k]) / amax);
    double lmax = fmax(lam_scale(ap + n), lam_scale(dlam));
    for (int k = 0; k < 6; k++)
      *worst_state = fmax(*worst_state, fabs((ap[n + k] - am[n + k]) / (2 * h) - dlam[k]) / lmax);
    memset(s, 0, sizeof s);
    for (int id = 0; id < FPM_NDESIGN; id++) {
      if (!fpm_design_active(&p, (fpm_design_id)id))
        continue; /* a servo term that is off: no state, nothing to compare (h = 0) */
      double v = fpm_design_get(&p, (fpm_design_id)id), hp = 1e-6 * fabs(v);
      fpm_params pp = p, pm = p;
      fpm_design_set(&pp, (fpm_design_id)id, v + hp);
      fpm_design_set(&pm, (fpm_design_id)id, v - hp);
      fpm_model *mp = make(&pp), *mm = make(&pm);
      fpm_model_dot md;
      fpm_design_model_dot(m, (fpm_design_id)id, &md);
      fpm_multipliers_tangent(m, y, w, s, &md, sdot, dlam);
      amax = fmax(rhs_mult(mp, t, y, ap, alpha), rhs_mult(mm, t, y, am, alpha));
      double err = 0.0, lmax = lam_scale(ap + n);
      for (int k = 0; k < n; k++)
        err = fmax(err, fabs((ap[k] - am[k]) / (2 * hp) - sdot[n + k]) * fabs(v) / amax);
      for (int k = 0; k < 6; k++)
        err = fmax(err, fabs((ap[n + k] - am[n + k]) / (2 * hp) - dlam[k]) * fabs(v) / lmax);
      if (err > 1e-6)
        print_message("mult r %d ke %d: %s: %.3e\n", r, ke, fpm_design_info_of(id)->name, err);
      *worst_param = fmax(*worst_param, err);
      fpm_model_free(mp);
      fpm_model_free(mm);
    }
  }
  free(w);
  fpm_model_free(m);
}

static void multipliers_sens_rhs(void **st)
{
  (void)st;
  double ws = 0.0, wp = 0.0;
  const int rs[] = {0, 1, 3};
  for (int ri = 0; ri < 3; ri++)
    for (int ke = 0; ke < 2; ke++)
      mult_case(rs[ri], (fpm_kinetic_energy)ke, ke ? 0.0 : 500.0, &ws, &wp);
  print_message("multipliers: state directions %.3e, parameter directions %.3e\n", ws, wp);
  assert_true(ws < 1e-6);
  assert_true(wp < 1e-6);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(embedded_sens_rhs),
    cmocka_unit_test(multipliers_sens_rhs),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
