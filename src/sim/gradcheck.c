/* gradcheck.c — analytic gradients against central finite differences
 * (flexpm/gradcheck.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "flexpm/gradcheck.h"
#include "flexpm/sim.h"

void fpm_gradcheck_opts_default(fpm_gradcheck_opts *o)
{
  o->step = 1e-3;
  o->order = 6;
  o->tol = 1e-4;
  o->fd_rtol = 0.0;
  o->fd_atol = 0.0;
  o->points = 0;
  o->degree = 0;
}

#define FIT_MAX_POINTS 32
#define FIT_MAX_TERMS 8

/* The slope at 0 of the least-squares odd polynomial c_0 x + c_1 x^3 + …
 * (nt terms) through the half differences d[k-1] at x = k/n, k = 1 … n,
 * divided by h n (the fit is in x = offset/(n h)); normal equations by
 * Gaussian elimination with partial pivoting (nt ≤ 8, well conditioned on
 * [0, 1]). */
static double fit_slope(const double *d, int n, int nt, double h)
{
  double A[FIT_MAX_TERMS][FIT_MAX_TERMS + 1] = {{0}};
  for (int k = 1; k <= n; k++) {
    double x = (double)k / n, phi[FIT_MAX_TERMS];
    for (int i = 0; i < nt; i++)
      phi[i] = i == 0 ? x : phi[i - 1] * x * x;
    for (int i = 0; i < nt; i++) {
      for (int j = 0; j < nt; j++)
        A[i][j] += phi[i] * phi[j];
      A[i][nt] += phi[i] * d[k - 1];
    }
  }
  for (int i = 0; i < nt; i++) {
    int piv = i;
    for (int r = i + 1; r < nt; r++)
      if (fabs(A[r][i]) > fabs(A[piv][i])) piv = r;
    for (int c = 0; c <= nt; c++) {
      double t = A[i][c];
      A[i][c] = A[piv][c];
      A[piv][c] = t;
    }
    for (int r = i + 1; r < nt; r++) {
      double f = A[r][i] / A[i][i];
      for (int c = i; c <= nt; c++)
        A[r][c] -= f * A[i][c];
    }
  }
  double x[FIT_MAX_TERMS];
  for (int i = nt - 1; i >= 0; i--) {
    double v = A[i][nt];
    for (int c = i + 1; c < nt; c++)
      v -= A[i][c] * x[c];
    x[i] = v / A[i][i];
  }
  return x[0] / (h * n);
}

/* One simulation; the metrics go to vals (and the run's metric records to
 * full, when given, for the analytic side). */
static fpm_status run_once(const fpm_params *p, const int *params, int np, const int *metrics,
                           int nm, double *vals, int *defined, fpm_metric *full, fpm_error *err)
{
  fpm_model *m = NULL;
  fpm_sim *s = NULL;
  fpm_status st = fpm_model_create(p, &m, err);
  if (st == FPM_OK) st = fpm_sim_create(m, &s, err);
  if (st == FPM_OK && full) st = fpm_sim_set_sensitivities(s, params, np, err);
  if (st == FPM_OK) st = fpm_sim_run(s, err);
  for (int k = 0; st == FPM_OK && k < nm; k++) {
    const fpm_metric *M = fpm_sim_get_metric(s, metrics[k]);
    vals[k] = M->value;
    if (defined) defined[k] = M->defined;
    if (full) full[k] = *M;
  }
  fpm_sim_free(s);
  fpm_model_free(m);
  return st;
}

/* Central difference of every metric in parameter id. */
static fpm_status difference(const fpm_params *p, int id, const int *metrics, int nm,
                             const fpm_gradcheck_opts *o, double *fd, double *h_out, fpm_error *err)
{
  double v = fpm_design_get(p, id), h = o->step * (fabs(v) > 0.0 ? fabs(v) : 1.0);
  /* the offsets h, −h, 2h, −2h, … */
  double off[2 * FIT_MAX_POINTS];
  double f[2 * FIT_MAX_POINTS][FPM_NMETRICS];
  int fit = o->points > 0, nrun = fit ? 2 * o->points : o->order;
  if (fit &&
      (o->points > FIT_MAX_POINTS || o->degree < 1 || o->degree % 2 == 0 ||
       (o->degree + 1) / 2 > o->points || (o->degree + 1) / 2 > FIT_MAX_TERMS))
    return fpm_error_set(err, FPM_ERR_ARG, 0.0, 0,
                         "gradcheck: a fit needs 1..%d points and an odd degree below "
                         "2 points (at most %d), got %d points, degree %d",
                         FIT_MAX_POINTS, 2 * FIT_MAX_TERMS - 1, o->points, o->degree);
  for (int k = 0; k < nrun; k++)
    off[k] = (k % 2 ? -1.0 : 1.0) * (k / 2 + 1) * h;
  for (int k = 0; k < nrun; k++) {
    fpm_params q = *p;
    if (o->fd_rtol > 0.0) {
      q.atol = o->fd_atol > 0.0 ? o->fd_atol : p->atol * (o->fd_rtol / p->rtol);
      q.rtol = o->fd_rtol;
    }
    fpm_design_set(&q, id, v + off[k]);
    fpm_status st = run_once(&q, NULL, 0, metrics, nm, f[k], NULL, NULL, err);
    if (st != FPM_OK) {
      size_t len = strlen(err->msg);
      snprintf(err->msg + len, sizeof err->msg - len, " (finite difference in %s at %.9g)",
               fpm_design_info_of(id)->name, v + off[k]);
      return st;
    }
  }
  /* Central stencils of order 2, 4 and 6 (Richardson extrapolation of the
   * simple central difference). */
  for (int j = 0; j < nm; j++) {
    double d1 = f[0][j] - f[1][j];
    if (fit) {
      double d[FIT_MAX_POINTS];
      for (int k = 0; k < o->points; k++)
        d[k] = 0.5 * (f[2 * k][j] - f[2 * k + 1][j]);
      fd[j] = fit_slope(d, o->points, (o->degree + 1) / 2, h);
    } else if (nrun == 2)
      fd[j] = d1 / (2.0 * h);
    else if (nrun == 4)
      fd[j] = (8.0 * d1 - (f[2][j] - f[3][j])) / (12.0 * h);
    else
      fd[j] = (45.0 * d1 - 9.0 * (f[2][j] - f[3][j]) + (f[4][j] - f[5][j])) / (60.0 * h);
  }
  *h_out = h;
  return FPM_OK;
}

static void compare(fpm_gradcheck_entry *e, const fpm_metric *M, int k, double pval, double fval,
                    const fpm_gradcheck_opts *o)
{
  e->analytic = M->grad[k];
  e->abs_err = fabs(e->analytic - e->fd);
  /* Gradients smaller than 1e-8 |f|/|p| change the metric by less than
   * 1e-8 of itself for a 100 % change of the parameter: numerically zero. */
  e->floor = 1e-8 * fabs(fval) / (fabs(pval) > 0.0 ? fabs(pval) : 1.0);
  double den = fmax(fmax(fabs(e->analytic), fabs(e->fd)), e->floor);
  e->rel_err = den > 0.0 ? e->abs_err / den : 0.0;
  e->checked = M->differentiable;
  snprintf(e->note, sizeof e->note, "%s", M->note);
  e->pass = !e->checked || e->rel_err <= o->tol;
}

fpm_status fpm_gradcheck(const fpm_params *p, const int *params, int np, const int *metrics, int nm,
                         const fpm_gradcheck_opts *o, fpm_gradcheck_result *res, fpm_error *err)
{
  fpm_metric full[FPM_NMETRICS];
  double fd[FPM_NMETRICS];
  memset(res, 0, sizeof *res);
  res->np = np;
  res->nm = nm;
  memcpy(res->params, params, sizeof(int) * (size_t)np);
  memcpy(res->metrics, metrics, sizeof(int) * (size_t)nm);
  fpm_status st = run_once(p, params, np, metrics, nm, res->values, res->defined, full, err);
  for (int k = 0; st == FPM_OK && k < np; k++) {
    double h = 0.0;
    st = difference(p, params[k], metrics, nm, o, fd, &h, err);
    for (int j = 0; st == FPM_OK && j < nm; j++) {
      fpm_gradcheck_entry *e = &res->e[j][k];
      e->fd = fd[j];
      e->step = h;
      compare(e, &full[j], k, fpm_design_get(p, params[k]), res->values[j], o);
      if (e->checked) {
        res->worst_rel = fmax(res->worst_rel, e->rel_err);
        res->failures += !e->pass;
      }
    }
  }
  return st;
}
