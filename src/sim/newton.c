/* newton.c — CVODES's Newton systems with the kinematic rows eliminated.
 *
 * Both formulations integrate y = (p, v, x): coordinates p, their rates
 * v = ṗ, and the controller states x (docs/servo.md).  Their analytic
 * Jacobians therefore start with the rows [0 I 0], and CVODES's Newton
 * matrix M = I − γJ is
 *
 *       [ I        −γI       0    ]          δp = b_p + γ δv,
 *   M = [ M_vp     M_vv      M_vx ]   ⇒   [ M_vv + γ M_vp   M_vx ] [δv]   [b_v − M_vp b_p]
 *       [ M_xp     M_xv      M_xx ]       [ M_xv + γ M_xp   M_xx ] [δx] = [b_x − M_xp b_p].
 *
 * The reduced matrix K has ny − nk rows instead of ny: with r = 3 modes
 * its LU costs an eighth of M's and each solve a quarter.  γ is read from
 * M itself (M_pv = −γ I), so CVODES's Jacobian reuse and its γ updates
 * apply unchanged.  K is factored by the LU of dense.h (SUNDIALS's dense
 * solver is that algorithm, but Debian builds it without optimization).
 * M itself is formed by fpm_newton_linsys from the saved analytic
 * Jacobian, in one pass.
 */
#include <stdlib.h>

#include <sunmatrix/sunmatrix_dense.h>

#include "dense.h"
#include "newton.h"
#include "sim_impl.h"

typedef struct {
  int nk, ny;
  double gamma; /* γ of the matrix last set up */
  double *K;    /* the reduced matrix, row-major, LU-factored */
  int *piv;
  double *bk; /* reduced right-hand side and unknown */
  sunindextype last_flag;
} newton_content;

#define CONTENT(S) ((newton_content *)(S)->content)

static SUNLinearSolver_Type newton_type(SUNLinearSolver S)
{
  (void)S;
  return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID newton_id(SUNLinearSolver S)
{
  (void)S;
  return SUNLINEARSOLVER_CUSTOM;
}

static int newton_setup(SUNLinearSolver S, SUNMatrix A)
{
  newton_content *c = CONTENT(S);
  const int nk = c->nk, nr = c->ny - nk;
  double **M = SM_COLS_D(A);
  const double g = -M[nk][0]; /* M_pv = −γ I */
  c->gamma = g;
  for (int j = 0; j < nr; j++) {
    const double *Mj = M[nk + j] + nk, *Mp = j < nk ? M[j] + nk : NULL;
    for (int i = 0; i < nr; i++)
      c->K[i * nr + j] = Mp ? Mj[i] + g * Mp[i] : Mj[i]; /* + γ M_{·p} in the v columns */
  }
  c->last_flag = fpm_lu_factor(nr, c->K, c->piv);
  return c->last_flag ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

static int newton_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
  newton_content *c = CONTENT(S);
  const int nk = c->nk, nr = c->ny - nk;
  double **M = SM_COLS_D(A), *bk = c->bk;
  const double *bv = N_VGetArrayPointer(b);
  double *xv = N_VGetArrayPointer(x);
  (void)tol;
  for (int i = 0; i < nr; i++)
    bk[i] = bv[nk + i];
  for (int j = 0; j < nk; j++) {
    const double *Mp = M[j] + nk, bp = bv[j];
    for (int i = 0; i < nr; i++)
      bk[i] -= Mp[i] * bp;
  }
  fpm_lu_solve(nr, c->K, c->piv, bk);
  /* x may alias b: the p rows of b are read before they are written */
  for (int j = 0; j < nk; j++)
    xv[j] = bv[j] + c->gamma * bk[j];
  for (int i = 0; i < nr; i++)
    xv[nk + i] = bk[i];
  return SUNLS_SUCCESS;
}

void fpm_newton_solve_multi(SUNLinearSolver S, SUNMatrix A, N_Vector *b, int nb)
{
  enum { NB = FPM_NDESIGN + 1 };
  newton_content *c = CONTENT(S);
  const int nk = c->nk, nr = c->ny - nk;
  double **M = SM_COLS_D(A), B[FPM_NY_MAX * NB];
  for (int c0 = 0; c0 < nb; c0 += NB) {
    const int w = nb - c0 < NB ? nb - c0 : NB;
    /* newton_solve's operations on each column, the columns side by side */
    const double *bv[NB];
    for (int q = 0; q < w; q++)
      bv[q] = N_VGetArrayPointer(b[c0 + q]);
    for (int i = 0; i < nr; i++)
      for (int q = 0; q < w; q++)
        B[i * w + q] = bv[q][nk + i];
    for (int j = 0; j < nk; j++) {
      const double *Mp = M[j] + nk;
      double bp[NB];
      for (int q = 0; q < w; q++)
        bp[q] = bv[q][j];
      for (int i = 0; i < nr; i++)
        for (int q = 0; q < w; q++)
          B[i * w + q] -= Mp[i] * bp[q];
    }
    fpm_lu_solve_multi(nr, c->K, c->piv, B, w);
    for (int q = 0; q < w; q++) {
      double *xv = N_VGetArrayPointer(b[c0 + q]);
      for (int j = 0; j < nk; j++)
        xv[j] += c->gamma * B[j * w + q];
      for (int i = 0; i < nr; i++)
        xv[nk + i] = B[i * w + q];
    }
  }
}

double fpm_newton_gamma(SUNLinearSolver S)
{
  return CONTENT(S)->gamma;
}

static sunindextype newton_last_flag(SUNLinearSolver S)
{
  return CONTENT(S)->last_flag;
}

static int newton_free(SUNLinearSolver S)
{
  if (!S) return SUNLS_SUCCESS;
  newton_content *c = S->content;
  if (c) {
    free(c->K);
    free(c->piv);
    free(c->bk);
    free(c);
  }
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

int fpm_newton_linsys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                      sunbooleantype *jcur, sunrealtype gamma, void *ud, N_Vector tmp1,
                      N_Vector tmp2, N_Vector tmp3)
{
  fpm_rhs_ctx *ctx = ud;
  const int ny = ctx->ny;
  if (!jok && ctx->keep_jac) jok = SUNTRUE; /* the first set-up after a restart */
  ctx->keep_jac = 0;
  *jcur = !jok; /* not current: a Newton failure makes CVODES ask for a new one */
  if (!jok) {
    int flag = ctx->ops->jac(t, y, fy, ctx->jac_saved, ud, tmp1, tmp2, tmp3);
    if (flag != 0) return flag;
  }
  double **J = SM_COLS_D(ctx->jac_saved), **M = SM_COLS_D(A);
  for (int j = 0; j < ny; j++) {
    for (int i = 0; i < ny; i++)
      M[j][i] = -gamma * J[j][i];
    M[j][j] += 1.0;
  }
  return 0;
}

SUNLinearSolver fpm_newton_solver(N_Vector y, int nk, SUNContext ctx)
{
  const int ny = (int)N_VGetLength(y), nr = ny - nk;
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  newton_content *c = calloc(1, sizeof *c);
  if (!S || !c) {
    free(c);
    if (S) SUNLinSolFreeEmpty(S);
    return NULL;
  }
  S->content = c;
  S->ops->gettype = newton_type;
  S->ops->getid = newton_id;
  S->ops->setup = newton_setup;
  S->ops->solve = newton_solve;
  S->ops->lastflag = newton_last_flag;
  S->ops->free = newton_free;
  c->nk = nk;
  c->ny = ny;
  c->K = malloc(sizeof(double) * (size_t)(nr * nr));
  c->piv = malloc(sizeof(int) * (size_t)nr);
  c->bk = malloc(sizeof(double) * (size_t)nr);
  if (!c->K || !c->piv || !c->bk) {
    newton_free(S);
    return NULL;
  }
  return S;
}
