/* kkt.c — post-optimality: the Lagrange multipliers of an optimum, from
 * the Karush–Kuhn–Tucker conditions at the final point (flexpm/opt.h), and
 * the first-order change of the optimum when its active limits move.
 *
 * In the scaled variables the optimizer sees (u = x / x_scale,
 * F = f / f_scale, C_j = c_j / c_scale_j) the conditions at a minimum are
 *
 *   ∇F + Σ_j μ_j ∇C_j + Σ_i (ν⁺_i − ν⁻_i) e_i = 0,   μ, ν ≥ 0,
 *
 * with μ_j = 0 for an inactive constraint and ν±_i = 0 away from a bound.
 * The multipliers of the active set are the non-negative least-squares
 * solution of this system (Lawson and Hanson's active-set NNLS, each step
 * a LAPACK least-squares solve); the norm of what is left, relative to
 * ‖∇F‖, is the KKT residual.  In the user's units λ_j = μ_j f_s / c_s,j
 * and ν_i = ν_i f_s / x_s,i, so that ∇f + Σ λ_j ∇c_j + ν⁺ − ν⁻ = 0, and a
 * limit b_j that enters c_j as ∂c_j/∂b_j has the price (the change of the
 * optimal objective per unit of b_j)
 * λ_j ∂c_j/∂b_j. */
#include "flexpm/lapack.h"
#include <math.h>
#include <string.h>

#include "opt_impl.h"

enum { MAXC = FPM_OPT_MAX_CONS + 2 * FPM_OPT_MAX_VARS };

/* The columns of the active set, scaled: constraint gradients, +e_i for an
 * upper bound, −e_i for a lower one; col[k] says which. */
typedef struct {
  int n, na;
  int kind[MAXC], index[MAXC];       /* 0 constraint j, 1 upper bound i, 2 lower bound i */
  double a[FPM_OPT_MAX_VARS * MAXC]; /* n × na, column-major */
} active_set;

static void add_column(active_set *A, int kind, int index, const double *col)
{
  int k = A->na++;
  A->kind[k] = kind;
  A->index[k] = index;
  memcpy(A->a + (size_t)k * A->n, col, (size_t)A->n * sizeof *col);
}

static void build(const fpm_opt_problem *p, const fpm_opt_result *r, const double *cjac, double tol,
                  fpm_opt_kkt *k, active_set *A)
{
  double col[FPM_OPT_MAX_VARS];
  A->n = p->n;
  A->na = 0;
  for (int j = 0; j < p->m; j++) {
    k->active_c[j] = fabs(r->c[j] / p->c_scale[j]) <= tol;
    if (!k->active_c[j]) continue;
    for (int i = 0; i < p->n; i++)
      col[i] = cjac[j * p->n + i] * p->x_scale[i] / p->c_scale[j];
    add_column(A, 0, j, col);
  }
  for (int i = 0; i < p->n; i++) {
    double w = 1e-6 * (p->ub[i] - p->lb[i]);
    k->active_ub[i] = isfinite(p->ub[i]) && r->x[i] >= p->ub[i] - w;
    k->active_lb[i] = !k->active_ub[i] && isfinite(p->lb[i]) && r->x[i] <= p->lb[i] + w;
    memset(col, 0, (size_t)p->n * sizeof *col);
    if (k->active_ub[i] || k->active_lb[i]) {
      col[i] = k->active_ub[i] ? 1.0 : -1.0;
      add_column(A, k->active_ub[i] ? 1 : 2, i, col);
    }
  }
}

/* Least squares min ‖B y − b‖ over the columns in P (np of them); y out. */
static int solve_passive(const active_set *A, const int *P, int np, const double *rhs, double *y)
{
  double B[FPM_OPT_MAX_VARS * MAXC], b[MAXC > FPM_OPT_MAX_VARS ? MAXC : FPM_OPT_MAX_VARS];
  double sv[MAXC];
  lapack_int rank, n = A->n, ldb = n > np ? n : np;
  for (int c = 0; c < np; c++)
    memcpy(B + (size_t)c * n, A->a + (size_t)P[c] * n, (size_t)n * sizeof *B);
  memcpy(b, rhs, (size_t)n * sizeof *b);
  for (int i = n; i < ldb; i++)
    b[i] = 0.0;
  if (fpm_lapack()->dgelsd(LAPACK_COL_MAJOR, n, np, 1, B, n, b, ldb, sv, 1e-12, &rank) != 0)
    return -1;
  memcpy(y, b, (size_t)np * sizeof *y);
  return 0;
}

/* Lawson–Hanson NNLS: min ‖a y − rhs‖, y ≥ 0. */
static int nnls(const active_set *A, const double *rhs, double *y)
{
  int in[MAXC] = {0}, P[MAXC], np = 0;
  double z[MAXC], w[MAXC], r[FPM_OPT_MAX_VARS];
  memset(y, 0, (size_t)A->na * sizeof *y);
  for (int iter = 0; iter < 3 * MAXC; iter++) {
    /* The gradient of ½‖rhs − a y‖²: w = aᵀ (rhs − a y). */
    for (int i = 0; i < A->n; i++) {
      r[i] = rhs[i];
      for (int c = 0; c < A->na; c++)
        r[i] -= A->a[(size_t)c * A->n + i] * y[c];
    }
    int best = -1;
    for (int c = 0; c < A->na; c++) {
      w[c] = 0.0;
      for (int i = 0; i < A->n; i++)
        w[c] += A->a[(size_t)c * A->n + i] * r[i];
      if (!in[c] && w[c] > 1e-14 && (best < 0 || w[c] > w[best])) best = c;
    }
    if (best < 0) return 0; /* optimal */
    in[best] = 1;
    for (;;) {
      np = 0;
      for (int c = 0; c < A->na; c++)
        if (in[c]) P[np++] = c;
      if (solve_passive(A, P, np, rhs, z) != 0) return -1;
      double alpha = 1.0;
      int neg = 0;
      for (int q = 0; q < np; q++)
        if (z[q] <= 0.0) {
          neg = 1;
          double a = y[P[q]] / (y[P[q]] - z[q]);
          if (a < alpha) alpha = a;
        }
      if (!neg) {
        for (int q = 0; q < np; q++)
          y[P[q]] = z[q];
        break;
      }
      for (int q = 0; q < np; q++) {
        y[P[q]] += alpha * (z[q] - y[P[q]]);
        if (y[P[q]] <= 1e-15) {
          y[P[q]] = 0.0;
          in[P[q]] = 0;
        }
      }
    }
  }
  return 0;
}

/* ‖∇F + a y‖ / ‖∇F‖ (absolute when ∇F = 0). */
static double residual(const active_set *A, const double *gF, const double *y)
{
  double rr = 0.0, gg = 0.0;
  for (int i = 0; i < A->n; i++) {
    double v = gF[i];
    for (int c = 0; c < A->na; c++)
      v += A->a[(size_t)c * A->n + i] * y[c];
    rr += v * v;
    gg += gF[i] * gF[i];
  }
  return gg > 0.0 ? sqrt(rr / gg) : sqrt(rr);
}

fpm_status fpm_opt_kkt_solve(const fpm_opt_problem *p, const fpm_opt_result *r, const double *grad,
                             const double *cjac, double tol, fpm_opt_kkt *k, fpm_error *err)
{
  active_set A;
  double gF[FPM_OPT_MAX_VARS], rhs[FPM_OPT_MAX_VARS], y[MAXC] = {0};
  memset(k, 0, sizeof *k);
  build(p, r, cjac, tol, k, &A);
  for (int i = 0; i < p->n; i++) {
    gF[i] = grad[i] * p->x_scale[i] / p->f_scale;
    rhs[i] = -gF[i];
  }
  k->from_solver = r->have_mult;
  if (r->have_mult) {
    /* The optimizer's own (Ipopt's), taken as they come. */
    for (int c = 0; c < A.na; c++) {
      int i = A.index[c];
      y[c] = A.kind[c] == 0 ? r->mult_c[i] * p->c_scale[i] / p->f_scale
        : A.kind[c] == 1    ? r->mult_ub[i] * p->x_scale[i] / p->f_scale
                            : r->mult_lb[i] * p->x_scale[i] / p->f_scale;
    }
  } else if (A.na > 0 && nnls(&A, rhs, y) != 0) {
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "optimizer: the KKT least squares failed");
  }
  for (int c = 0; c < A.na; c++) {
    int i = A.index[c];
    if (A.kind[c] == 0)
      k->mult_c[i] = y[c] * p->f_scale / p->c_scale[i];
    else if (A.kind[c] == 1)
      k->mult_ub[i] = y[c] * p->f_scale / p->x_scale[i];
    else
      k->mult_lb[i] = y[c] * p->f_scale / p->x_scale[i];
  }
  k->nactive = A.na;
  k->residual = residual(&A, gF, y);
  return FPM_OK;
}

int fpm_opt_kkt_step(const fpm_opt_problem *p, const fpm_opt_kkt *k, const double *cjac,
                     const double *dc, const double *dub, const double *dlb, double *dx)
{
  /* The active set stays active: ∇c_j · dx = −dc_j for an active
   * constraint, dx_i = dub_i or dlb_i at a bound.  Solved in the scaled
   * variables, least-norm when the active set leaves directions free. */
  double J[MAXC * FPM_OPT_MAX_VARS], b[MAXC > FPM_OPT_MAX_VARS ? MAXC : FPM_OPT_MAX_VARS];
  double sv[MAXC];
  lapack_int rows = 0, n = p->n, rank;
  for (int j = 0; j < p->m; j++) {
    if (!k->active_c[j]) continue;
    for (int i = 0; i < n; i++)
      J[rows + (size_t)i * MAXC] = cjac[j * n + i] * p->x_scale[i];
    b[rows++] = -dc[j];
  }
  for (int i = 0; i < n; i++) {
    if (!k->active_ub[i] && !k->active_lb[i]) continue;
    for (int q = 0; q < n; q++)
      J[rows + (size_t)q * MAXC] = q == i ? p->x_scale[i] : 0.0;
    b[rows++] = k->active_ub[i] ? dub[i] : dlb[i];
  }
  memset(dx, 0, (size_t)n * sizeof *dx);
  if (rows == 0) return 0;
  for (lapack_int r = rows; r < n; r++)
    b[r] = 0.0;
  if (fpm_lapack()->dgelsd(LAPACK_COL_MAJOR, rows, n, 1, J, MAXC, b, rows > n ? rows : n, sv, 1e-12,
                           &rank) != 0)
    return 0;
  for (int i = 0; i < n; i++)
    dx[i] = b[i] * p->x_scale[i];
  return rows == n && rank == n;
}
