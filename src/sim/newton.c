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
 * its LU costs an eighth of M's and each solve a quarter.  K is factored
 * and solved by SUNDIALS's own dense solver (SUNLinSol_Dense); this file
 * only forms K and the two block substitutions.  γ is read from M itself
 * (M_pv = −γ I), so CVODES's Jacobian reuse and its γ updates apply
 * unchanged.
 */
#include <stdlib.h>

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "newton.h"

typedef struct {
  int nk, ny;
  double gamma;            /* γ of the matrix last set up */
  SUNMatrix K;             /* the reduced matrix, factored in place by inner */
  SUNLinearSolver inner;   /* SUNLinSol_Dense on K */
  N_Vector xk, bk;         /* reduced unknown and right-hand side */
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
  double **M = SM_COLS_D(A), **K = SM_COLS_D(c->K);
  const double g = -M[nk][0];   /* M_pv = −γ I */
  c->gamma = g;
  for (int j = 0; j < nr; j++) {
    const double *Mj = M[nk + j] + nk;
    double *Kj = K[j];
    if (j < nk) {
      const double *Mp = M[j] + nk;   /* column j of M_vp, M_xp */
      for (int i = 0; i < nr; i++)
        Kj[i] = Mj[i] + g * Mp[i];
    } else {
      for (int i = 0; i < nr; i++)
        Kj[i] = Mj[i];
    }
  }
  int flag = SUNLinSolSetup(c->inner, c->K);
  c->last_flag = SUNLinSolLastFlag(c->inner);
  return flag;
}

static int newton_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
  newton_content *c = CONTENT(S);
  const int nk = c->nk, nr = c->ny - nk;
  double **M = SM_COLS_D(A);
  const double *bv = N_VGetArrayPointer(b);
  double *xv = N_VGetArrayPointer(x), *bk = N_VGetArrayPointer(c->bk);
  double *xk = N_VGetArrayPointer(c->xk);
  for (int i = 0; i < nr; i++)
    bk[i] = bv[nk + i];
  for (int j = 0; j < nk; j++) {
    const double *Mp = M[j] + nk, bp = bv[j];
    for (int i = 0; i < nr; i++)
      bk[i] -= Mp[i] * bp;
  }
  int flag = SUNLinSolSolve(c->inner, c->K, c->xk, c->bk, tol);
  c->last_flag = SUNLinSolLastFlag(c->inner);
  if (flag != SUNLS_SUCCESS)
    return flag;
  /* x may alias b: the p rows of b are read before they are written */
  for (int j = 0; j < nk; j++)
    xv[j] = bv[j] + c->gamma * xk[j];
  for (int i = 0; i < nr; i++)
    xv[nk + i] = xk[i];
  return SUNLS_SUCCESS;
}

static sunindextype newton_last_flag(SUNLinearSolver S) { return CONTENT(S)->last_flag; }

static int newton_free(SUNLinearSolver S)
{
  if (!S)
    return SUNLS_SUCCESS;
  newton_content *c = S->content;
  if (c) {
    if (c->inner)
      SUNLinSolFree(c->inner);
    if (c->K)
      SUNMatDestroy(c->K);
    if (c->xk)
      N_VDestroy(c->xk);
    if (c->bk)
      N_VDestroy(c->bk);
    free(c);
  }
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver fpm_newton_solver(N_Vector y, int nk, SUNContext ctx)
{
  const int ny = (int)N_VGetLength(y), nr = ny - nk;
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  newton_content *c = calloc(1, sizeof *c);
  if (!S || !c) {
    free(c);
    if (S)
      SUNLinSolFreeEmpty(S);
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
  c->K = SUNDenseMatrix(nr, nr, ctx);
  c->xk = N_VNew_Serial(nr, ctx);
  c->bk = N_VNew_Serial(nr, ctx);
  c->inner = c->K && c->xk ? SUNLinSol_Dense(c->xk, c->K, ctx) : NULL;
  if (!c->inner || !c->bk) {
    newton_free(S);
    return NULL;
  }
  return S;
}
