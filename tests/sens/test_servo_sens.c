/* test_servo_sens.c — sensitivities of the servo as built (docs/servo.md):
 *  - the sensitivity right-hand sides of both formulations with every
 *    controller state (filter, integral, Padé, current loop, amplifier),
 *    the rail friction and drag, against central differences of the
 *    right-hand side, along random state directions and along every design
 *    parameter (control.ki, derivative_filter_tau and pzt.amplifier_tau
 *    included), with the force clamp inactive and active;
 *  - the stability margins' eigenvalue-perturbation gradients with the
 *    controller states, against central differences of the eigenvalues;
 *  - the metric gradients of a simulation against finite differences
 *    (flexpm/gradcheck.h), and those of the two formulations against each
 *    other.
 * Tolerances as in test_sens_rhs.c (1e-6 relative catches any missing
 * term), test_stability.c (1e-5) and test_gradients.c (1e-5, here over a
 * 25 ms horizon).  The steps of the gains are 1e-4 |p|: they enter the
 * controller rates linearly, where h = 1e-6 would leave their small
 * contributions (k_i I) to rounding; the other parameters' are 1e-6 |p|.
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

#include "embedded.h"
#include "flexpm/gradcheck.h"
#include "linearize.h"
#include "multipliers.h"

static double urand(uint64_t *s)
{
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return ((*s >> 11) * (1.0 / 9007199254740992.0)) * 2.0 - 1.0;
}

/* Every term of docs/servo.md on, the patch near the tip. */
static void servo_params(fpm_params *p, int r, fpm_formulation form)
{
  fpm_params_default(p);
  p->modes = r;
  p->formulation = form;
  p->a1 = 0.145;
  p->a2 = 0.195;
  p->ki = 2e5;
  p->tau_f = 3e-5;
  p->loop_delay = 1.5e-4;
  p->tau_a = 1e-4;
  p->friction_viscous = 3.0;
  p->friction_coulomb = 1.0;
  p->friction_velocity = 1e-2;
  p->slider_disturbance[0] = 0.5;
  p->slider_disturbance[2] = -0.25;
  p->tau_v = 3e-5;
  p->v_max = 1e9;
}

static fpm_model *make(const fpm_params *p)
{
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  return m;
}

/* Random controller states of the size seen along the move. */
static void random_x(const fpm_model *m, uint64_t *g, double *x)
{
  const fpm_servo_layout *L = &m->sv;
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < L->nx; k++) {
      double s = k == L->xf ? 1e-4 : k == L->integ ? 1e-6 : k == L->V ? 10.0 : 10.0;
      x[i * L->nx + k] = s * urand(g);
    }
}

/* The rates a formulation integrates: embedded z̈ and ẋ, or q̈ and ẋ. */
typedef struct {
  int (*rates)(const fpm_model *m, double t, const double *y, double *out);
  void (*tangent)(const fpm_model *m, double t, const double *y, const double *s,
                  const fpm_model_dot *md, double *out);
  void (*random_y)(const fpm_model *m, uint64_t *g, double *y);
  int (*nmech)(const fpm_model *m);
} form_ops;

static int emb_nmech(const fpm_model *m)
{
  return 2 * (3 + 3 * m->r);
}
static int mult_nmech(const fpm_model *m)
{
  return 2 * m->n;
}

static void emb_random(const fpm_model *m, uint64_t *g, double *y)
{
  const int nz = 3 + 3 * m->r;
  y[0] = 2e-3 * urand(g);
  y[1] = 2e-4 * urand(g);
  y[2] = m->p.home_phi + 1e-3 * urand(g);
  for (int k = 3; k < nz; k++)
    y[k] = 3e-4 * urand(g);
  for (int k = 0; k < nz; k++)
    y[nz + k] = 0.3 * urand(g);
  random_x(m, g, y + 2 * nz);
}

static void mult_random(const fpm_model *m, uint64_t *g, double *y)
{
  const int n = m->n, nz = 3 + 3 * m->r;
  double z[FPM_NY_MAX];
  fpm_error e;
  emb_random(m, g, z);
  assert_int_equal(fpm_model_complete_state(m, z, z + nz, y, y + n, &e), FPM_OK);
  for (int k = 0; k < 2 * n; k++)
    y[k] += 1e-7 * urand(g);
  memcpy(y + 2 * n, z + 2 * nz, sizeof(double) * (size_t)(3 * m->sv.nx));
}

/* out = (accelerations, ẋ); returns their count. */
static int emb_rates(const fpm_model *m, double t, const double *y, double *out)
{
  fpm_embedded_work *w = calloc(1, sizeof *w);
  fpm_error e;
  const int nz = 3 + 3 * m->r, nxs = 3 * m->sv.nx;
  assert_int_equal(fpm_embedded_primal(m, t, y, w, &e), FPM_OK);
  memcpy(out, w->zdd, sizeof(double) * nz);
  memcpy(out + nz, w->xdot, sizeof(double) * nxs);
  free(w);
  return nz + nxs;
}

static void emb_tangent(const fpm_model *m, double t, const double *y, const double *s,
                        const fpm_model_dot *md, double *out)
{
  fpm_embedded_work *w = calloc(1, sizeof *w);
  double sdot[FPM_NY_MAX], dq[FPM_NQ_MAX], dqd[FPM_NQ_MAX];
  fpm_error e;
  const int nz = 3 + 3 * m->r;
  assert_int_equal(fpm_embedded_primal(m, t, y, w, &e), FPM_OK);
  fpm_embedded_tangent(m, w, s, md, sdot, dq, dqd, NULL);
  memcpy(out, sdot + nz, sizeof(double) * (size_t)(nz + 3 * m->sv.nx));
  free(w);
}

static int mult_rates(const fpm_model *m, double t, const double *y, double *out)
{
  fpm_mult_work *w = calloc(1, sizeof *w);
  fpm_error e;
  const int n = m->n, nxs = 3 * m->sv.nx;
  w->alpha = 300.0;
  assert_int_equal(fpm_multipliers_primal(m, t, y, w, &e), FPM_OK);
  memcpy(out, w->acc, sizeof(double) * n);
  memcpy(out + n, w->xdot, sizeof(double) * nxs);
  free(w);
  return n + nxs;
}

static void mult_tangent(const fpm_model *m, double t, const double *y, const double *s,
                         const fpm_model_dot *md, double *out)
{
  fpm_mult_work *w = calloc(1, sizeof *w);
  double sdot[FPM_NY_MAX];
  fpm_error e;
  const int n = m->n;
  w->alpha = 300.0;
  assert_int_equal(fpm_multipliers_primal(m, t, y, w, &e), FPM_OK);
  fpm_multipliers_tangent(m, y, w, s, md, sdot, NULL);
  memcpy(out, sdot + n, sizeof(double) * (size_t)(n + 3 * m->sv.nx));
  free(w);
}

static const form_ops EMB = {emb_rates, emb_tangent, emb_random, emb_nmech};
static const form_ops MULT = {mult_rates, mult_tangent, mult_random, mult_nmech};

/* Error of the tangent against the central difference, per block
 * (accelerations, controller rates), relative to the block's largest rate
 * (as test_sens_rhs.c does), times scale (|p| for a parameter). */
static double compare(int na, int nt, const double *rates, const double *fd, const double *an,
                      double scale)
{
  double s1 = 0.0, s2 = 0.0, e1 = 0.0, e2 = 0.0;
  for (int k = 0; k < nt; k++) {
    double *s = k < na ? &s1 : &s2, *e = k < na ? &e1 : &e2;
    *s = fmax(*s, fabs(rates[k]));
    *e = fmax(*e, fabs(fd[k] - an[k]) * scale);
  }
  return fmax(s1 > 0 ? e1 / s1 : 0.0, s2 > 0 ? e2 / s2 : 0.0);
}

static void rhs_case(const form_ops *F, fpm_formulation form, int r, int clamp, double *ws,
                     double *wp)
{
  fpm_params p;
  servo_params(&p, r, form);
  if (clamp) {
    p.force_unlimited = 0;
    p.force_max = 5.0; /* below the random commands: the clamp is on */
  }
  fpm_model *m = make(&p);
  const int ny = F->nmech(m) + 3 * m->sv.nx, na = form == FPM_FORM_EMBEDDED ? 3 + 3 * r : m->n;
  uint64_t g = 99 + (uint64_t)(r + 7 * clamp);
  for (int trial = 0; trial < 3; trial++) {
    double t = 0.002 + 0.003 * trial, y[FPM_NY_MAX], s[FPM_NY_MAX], yp[FPM_NY_MAX];
    double ym[FPM_NY_MAX], ap[FPM_NY_MAX], am[FPM_NY_MAX], an[FPM_NY_MAX], fd[FPM_NY_MAX];
    F->random_y(m, &g, y);
    F->random_y(m, &g, s);
    for (int k = 0; k < ny; k++)
      s[k] -= y[k] * (k == 2 && form == FPM_FORM_EMBEDDED); /* φ direction small */
    fpm_model_dot md0;
    memset(&md0, 0, sizeof md0);
    F->tangent(m, t, y, s, &md0, an);
    const double h = 1e-6;
    for (int k = 0; k < ny; k++) {
      yp[k] = y[k] + h * s[k];
      ym[k] = y[k] - h * s[k];
    }
    int nt = F->rates(m, t, yp, ap);
    F->rates(m, t, ym, am);
    for (int k = 0; k < nt; k++)
      fd[k] = (ap[k] - am[k]) / (2 * h);
    *ws = fmax(*ws, compare(na, nt, ap, fd, an, 1.0));
    memset(s, 0, sizeof s);
    for (int id = 0; id < FPM_NDESIGN; id++) {
      assert_true(fpm_design_active(&p, (fpm_design_id)id));
      int linear = id == FPM_DP_KP || id == FPM_DP_KD || id == FPM_DP_KI || id == FPM_DP_KF;
      double v = fpm_design_get(&p, (fpm_design_id)id), hp = (linear ? 1e-4 : 1e-6) * fabs(v);
      fpm_params pp = p, pm = p;
      fpm_design_set(&pp, (fpm_design_id)id, v + hp);
      fpm_design_set(&pm, (fpm_design_id)id, v - hp);
      fpm_model *mp = make(&pp), *mm = make(&pm);
      fpm_model_dot md;
      fpm_design_model_dot(m, (fpm_design_id)id, &md);
      F->tangent(m, t, y, s, &md, an);
      F->rates(mp, t, y, ap);
      F->rates(mm, t, y, am);
      for (int k = 0; k < nt; k++)
        fd[k] = (ap[k] - am[k]) / (2 * hp);
      double err = compare(na, nt, ap, fd, an, fabs(v));
      if (err > 1e-6)
        print_message("form %d r %d clamp %d: %s: %.3e\n", form, r, clamp,
                      fpm_design_info_of(id)->name, err);
      *wp = fmax(*wp, err);
      fpm_model_free(mp);
      fpm_model_free(mm);
    }
  }
  fpm_model_free(m);
}

static void sens_rhs(const form_ops *F, fpm_formulation form)
{
  double ws = 0.0, wp = 0.0;
  const int rs[] = {0, 1, 3};
  for (int k = 0; k < 3; k++)
    for (int clamp = 0; clamp < 2; clamp++)
      rhs_case(F, form, rs[k], clamp, &ws, &wp);
  print_message("form %d: state directions %.3e, parameter directions %.3e\n", form, ws, wp);
  assert_true(ws < 1e-6);
  assert_true(wp < 1e-6);
}

static void embedded_sens_rhs(void **st)
{
  (void)st;
  sens_rhs(&EMB, FPM_FORM_EMBEDDED);
}
static void multipliers_sens_rhs(void **st)
{
  (void)st;
  sens_rhs(&MULT, FPM_FORM_MULTIPLIERS);
}

/* ---- stability gradients ------------------------------------------------- */

static void margins(const fpm_params *p, const int *ids, int np, fpm_stability *s)
{
  fpm_model *m = make(p);
  fpm_error e;
  assert_int_equal(fpm_stability_margins(m, ids, np, s, &e), FPM_OK);
  fpm_model_free(m);
}

static void stability_gradients(void **st)
{
  (void)st;
  fpm_params p;
  servo_params(&p, 2, FPM_FORM_EMBEDDED);
  p.pade_order = 3;
  /* Away from the symmetric home pose: the chains' eigenvalues come in
   * near-degenerate triples there, whose differences a central difference
   * cannot resolve. */
  p.home_x = 0.03;
  p.home_y = -0.02;
  p.home_phi = 25.0 * FPM_PI / 180.0;
  int ids[FPM_NDESIGN];
  for (int k = 0; k < FPM_NDESIGN; k++)
    ids[k] = k;
  fpm_stability *s = malloc(5 * sizeof *s), *sp = s + 1, *sm = s + 2, *sp2 = s + 3, *sm2 = s + 4;
  margins(&p, ids, FPM_NDESIGN, s);
  /* 2k mechanical eigenvalues and 3 (filter, integral, 3 Padé, F, V) */
  assert_int_equal(s->neig, 2 * (3 + 3 * 2) + 3 * 7);
  double worst = 0.0;
  int checked = 0;
  for (int id = 0; id < FPM_NDESIGN; id++) {
    double v = fpm_design_get(&p, id), h = 1e-4 * fabs(v);
    fpm_params pp = p, pm = p, pp2 = p, pm2 = p;
    fpm_design_set(&pp, id, v + h);
    fpm_design_set(&pm, id, v - h);
    fpm_design_set(&pp2, id, v + 2 * h);
    fpm_design_set(&pm2, id, v - 2 * h);
    margins(&pp, NULL, 0, sp);
    margins(&pm, NULL, 0, sm);
    margins(&pp2, NULL, 0, sp2);
    margins(&pm2, NULL, 0, sm2);
    for (int k = 0; k < s->neig; k++)
      for (int im = 0; im < 2; im++) {
        double an = im ? s->deig_im[k][id] : s->deig_re[k][id];
        /* fourth order: the link modes of the three chains stay close
         * (their gaps make the second derivatives large) */
        double d1 = im ? sp->eig_im[k] - sm->eig_im[k] : sp->eig_re[k] - sm->eig_re[k];
        double d2 = im ? sp2->eig_im[k] - sm2->eig_im[k] : sp2->eig_re[k] - sm2->eig_re[k];
        double fd = (8.0 * d1 - d2) / (12.0 * h);
        double scale = 1e-4 * hypot(s->eig_re[k], s->eig_im[k]);
        if (fabs(an * v) < scale && fabs(fd * v) < scale)
          continue; /* negligible, as in test_stability.c */
        double err = fabs(fd - an) / fmax(fabs(an), fabs(fd));
        if (err > 1e-5)
          print_message("%s eig %d %s: analytic %.9e fd %.9e\n", fpm_design_info_of(id)->name, k,
                        im ? "Im" : "Re", an, fd);
        worst = fmax(worst, err);
        checked++;
      }
  }
  print_message("servo: %d eigenvalues, %d derivatives checked, worst relative error %.3e\n",
                s->neig, checked, worst);
  assert_true(checked > 100);
  /* k_d/τ_f over the slider mass puts ‖A‖ near 1e8 1/s, so LAPACK leaves
   * ~1e-8 1/s of rounding on every eigenvalue; divided by the step that
   * is up to ~1e-3 of the derivatives of the slow real poles and of the
   * link modes, which come in near-degenerate triples (measured 4.1e-4;
   * below 1e-5 elsewhere).
   * The blocks the eigenvalue derivatives are made of are checked to 1e-7
   * in stability_blocks. */
  assert_true(worst < 1e-3);
  free(s);
}

/* The controller's linear model and the linearized system's blocks
 * against central differences of their own values. */
static void stability_blocks(void **st)
{
  (void)st;
  fpm_params p;
  servo_params(&p, 2, FPM_FORM_EMBEDDED);
  fpm_model *m = make(&p);
  fpm_linsys *a = malloc(4 * sizeof *a), *b = a + 1, *d = a + 2;
  double q[FPM_NQ_MAX], worst = 0.0;
  fpm_error e;
  for (int id = 0; id < FPM_NDESIGN; id++) {
    double v = fpm_design_get(&p, id), h = 1e-6 * fabs(v);
    fpm_params pp = p, pm = p;
    fpm_design_set(&pp, id, v + h);
    fpm_design_set(&pm, id, v - h);
    fpm_model *mp = make(&pp), *mm = make(&pm);
    fpm_model_dot md;
    fpm_design_model_dot(m, (fpm_design_id)id, &md);
    assert_int_equal(fpm_lin_assemble(mp, 1, q, a, &e), FPM_OK);
    assert_int_equal(fpm_lin_assemble(mm, 1, q, b, &e), FPM_OK);
    fpm_lin_inputs_dot(m, &md, d);
    const int n = m->n, nxs = a->nxs;
    /* each block relative to its largest entry */
    const struct {
      const double *p, *m, *d;
      int size;
    } blk[] = {{a->C, b->C, d->C, n * n},
               {a->E, b->E, d->E, n * nxs},
               {a->Gx, b->Gx, d->Gx, nxs * n},
               {a->Hx, b->Hx, d->Hx, nxs * n},
               {a->Ax, b->Ax, d->Ax, nxs * nxs}};
    for (size_t k = 0; k < sizeof blk / sizeof blk[0]; k++) {
      double big = 0.0, err = 0.0;
      for (int j = 0; j < blk[k].size; j++)
        big = fmax(big, fabs(blk[k].p[j]));
      for (int j = 0; j < blk[k].size; j++)
        err = fmax(err, fabs((blk[k].p[j] - blk[k].m[j]) / (2 * h) - blk[k].d[j]) * fabs(v));
      if (big > 0.0) worst = fmax(worst, err / big);
    }
    /* K: the servo's entries only (the strain stiffness moves with EI in
     * matrix_derivatives, stability.c) */
    for (int i = 0; i < 3; i++) {
      int c = FPM_Q_RHO(i) * n + FPM_Q_RHO(i);
      double fd = (a->K[c] - b->K[c]) / (2 * h);
      worst = fmax(worst, fabs(fd - d->K[c]) * fabs(v) / fabs(a->K[c]));
    }
    fpm_model_free(mp);
    fpm_model_free(mm);
  }
  print_message("controller blocks of the linearization: worst relative error %.3e\n", worst);
  assert_true(worst < 1e-7);
  free(a);
  fpm_model_free(m);
}

/* ---- metric gradients ---------------------------------------------------- */

/* One gradcheck of the metrics over the parameters ids[n] with relative
 * step h; returns the entries checked, with the failures in *fails. */
static int gradcheck_group(const fpm_params *p, const int *ids, int n, double h, int *fails,
                           double *worst)
{
  int metrics[] = {FPM_M_RESIDUAL_RMS, FPM_M_SETTLING_SURROGATE, FPM_M_PEAK_VOLTAGE,
                   FPM_M_PEAK_FORCE, FPM_M_PEAK_DEFLECTION};
  const int nm = 5;
  fpm_gradcheck_opts o;
  fpm_gradcheck_opts_default(&o);
  o.tol = 1e-4; /* the reference's noise: measured up to 3.6e-5 */
  o.step = h;
  fpm_gradcheck_result *r = malloc(sizeof *r);
  fpm_error e;
  if (fpm_gradcheck(p, ids, n, metrics, nm, &o, r, &e) != FPM_OK) fail_msg("gradcheck: %s", e.msg);
  int checked = 0;
  for (int j = 0; j < nm; j++)
    for (int k = 0; k < n; k++) {
      const fpm_gradcheck_entry *x = &r->e[j][k];
      checked += x->checked;
      if (!x->pass)
        print_message("%s / %s: analytic %.9e fd %.9e rel %.2e\n", fpm_metric_name(metrics[j]),
                      fpm_design_info_of(ids[k])->name, x->analytic, x->fd, x->rel_err);
    }
  *fails += r->failures;
  *worst = fmax(*worst, r->worst_rel);
  free(r);
  return checked;
}

/* The servo's gains and lags move the metrics by ~1e-8 of themselves per
 * 1e-3 of their value, where the integration error (~1e-12) would swamp
 * the difference: their steps are 3e-2 |p| (the sixth-order stencil's
 * truncation stays near 1e-9 there). */
static void metric_gradients(fpm_formulation form)
{
  fpm_params p;
  servo_params(&p, 1, form);
  p.v_max = 200.0;
  p.friction_coulomb = 0.0; /* a smooth design: the tanh creep is its own study */
  p.horizon = 0.025;
  p.rtol = 1e-12; /* the reference divides the integration error by h */
  p.atol = 1e-16;
  int strong[FPM_NDESIGN], weak[FPM_NDESIGN], ns = 0, nw = 0, fails = 0;
  for (int k = 0; k < FPM_NDESIGN; k++) {
    if (k == FPM_DP_KI || k == FPM_DP_TAU_F || k == FPM_DP_TAU_V || k == FPM_DP_KF)
      weak[nw++] = k;
    else
      strong[ns++] = k;
  }
  double worst = 0.0;
  int checked = gradcheck_group(&p, strong, ns, 1e-3, &fails, &worst) +
    gradcheck_group(&p, weak, nw, 3e-2, &fails, &worst);
  print_message("form %d: %d gradient entries checked, worst relative error %.3e\n", form, checked,
                worst);
  assert_int_equal(checked, 5 * FPM_NDESIGN);
  assert_int_equal(fails, 0);
}

static void embedded_gradients(void **st)
{
  (void)st;
  metric_gradients(FPM_FORM_EMBEDDED);
}

/* The analytic gradients of the two formulations, every metric and
 * parameter (the references above agree with them only to their noise). */
static void sens_run(fpm_params p, fpm_metric *out)
{
  int ids[FPM_NDESIGN];
  for (int k = 0; k < FPM_NDESIGN; k++)
    ids[k] = k;
  fpm_model *m = make(&p);
  fpm_sim *s;
  fpm_error e;
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, ids, FPM_NDESIGN, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  for (int k = 0; k < FPM_NMETRICS; k++)
    out[k] = *fpm_sim_get_metric(s, k);
  fpm_sim_free(s);
  fpm_model_free(m);
}

static void formulations_gradients(void **st)
{
  (void)st;
  static fpm_metric emb[FPM_NMETRICS], mul[FPM_NMETRICS];
  fpm_params p;
  servo_params(&p, 1, FPM_FORM_EMBEDDED);
  p.v_max = 200.0;
  p.friction_coulomb = 0.0;
  p.horizon = 0.025;
  p.rtol = 1e-11;
  p.atol = 1e-15;
  sens_run(p, emb);
  p.formulation = FPM_FORM_MULTIPLIERS;
  sens_run(p, mul);
  double worst = 0.0;
  for (int id = 0; id < FPM_M_EQ34_MARGIN + 1; id++) {
    assert_int_equal(emb[id].differentiable, mul[id].differentiable);
    if (!emb[id].differentiable) continue;
    for (int k = 0; k < FPM_NDESIGN; k++) {
      double scale =
        fmax(fabs(emb[id].grad[k]), 1e-8 * fabs(emb[id].value) / fabs(fpm_design_get(&p, k)));
      worst = fmax(worst, fabs(emb[id].grad[k] - mul[id].grad[k]) / scale);
    }
  }
  print_message("servo: embedded vs multipliers gradients, worst relative difference %.3e\n",
                worst);
  assert_true(worst < 1e-6); /* as in test_gradients.c */
}

/* Sensitivities refuse what they cannot follow. */
static void refusals(void **st)
{
  (void)st;
  fpm_params p;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  int id = FPM_DP_KD;
  servo_params(&p, 1, FPM_FORM_EMBEDDED);
  p.sample_rate = 10000.0;
  m = make(&p);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, &id, 1, &e), FPM_ERR_ARG);
  assert_non_null(strstr(e.msg, "continuous controller"));
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_params_default(&p); /* k_i = 0: no integral state */
  id = FPM_DP_KI;
  m = make(&p);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_set_sensitivities(s, &id, 1, &e), FPM_ERR_ARG);
  assert_non_null(strstr(e.msg, "control.ki = 0"));
  fpm_sim_free(s);
  fpm_model_free(m);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(embedded_sens_rhs),
    cmocka_unit_test(multipliers_sens_rhs),
    cmocka_unit_test(stability_blocks),
    cmocka_unit_test(stability_gradients),
    cmocka_unit_test(refusals),
    cmocka_unit_test(embedded_gradients),
    cmocka_unit_test(formulations_gradients),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
