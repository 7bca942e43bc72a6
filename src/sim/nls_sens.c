/* nls_sens.c — the Newton iteration of the simultaneous sensitivity
 * corrector with its linear systems solved together.
 *
 * With sensitivities CVODES corrects the state and its Ns sensitivities
 * as one system, whose Newton step solves M x = b for Ns + 1 right-hand
 * sides with the same M = I − γJ.  CVODES's own linear-solve callback
 * (cvNlsLSolveSensSim) hands them to the linear solver one at a time,
 * each through cvLsSolve, so each waits on the chain of products of the
 * one before.  This SUNNonlinearSolver is SUNDIALS's Newton iteration
 * itself (SUNNonlinSol_NewtonSens, kept whole inside: the same iterates,
 * counters and convergence tests), except that the linear solve CVODES
 * attaches is replaced by one that solves all Ns + 1 systems at once with
 * newton.c's factor (fpm_newton_solve_multi), then does what cvLsSolve
 * does after a direct solve: scale the correction by 2/(1 + γ/γ_p) when
 * γ changed since the factorization (γ_p, CVODES's gammap, is the γ the
 * factor was made with).  The same bits as CVODES's path, which
 * FLEXPM_SENS_NEWTON=cvodes keeps (sensitivity.c) and
 * tests/physics/test_sample_thread.c compares with this one; a 7-parameter
 * run takes 10 % less time (docs/performance.md#sensitivities).
 */
#include <stdlib.h>

#include <cvodes/cvodes.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include "newton.h"
#include "nls_sens.h"
#include "sim_struct.h"

#define INNER(N) ((SUNNonlinearSolver)(N)->content)

/* The content of CVODES's vector of Ns + 1 vectors (SUNDIALS's
 * sundials_nvector_senswrapper.h, the same from 4.0 to 6.4, which Debian
 * does not install); vectors_of checks what it reads. */
typedef struct {
  N_Vector *vecs;
  int nvecs;
  sunbooleantype own_vecs;
} senswrapper_content;
/* One of its operations (exported by libsundials_cvodes), which tells such
 * a vector from any other. */
extern void N_VLinearSum_SensWrapper(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y,
                                     N_Vector z);

/* The Ns + 1 vectors of CVODES's vector delta into *v, and their number;
 * −1 unless they are the run's: Ns + 1 serial vectors of ny entries. */
static int vectors_of(N_Vector delta, const fpm_rhs_ctx *ctx, N_Vector **v)
{
  const senswrapper_content *w = delta->content;
  if (delta->ops->nvlinearsum != N_VLinearSum_SensWrapper || !w || w->nvecs != ctx->ns + 1)
    return -1;
  for (int k = 0; k < w->nvecs; k++)
    if (!w->vecs[k] || N_VGetVectorID(w->vecs[k]) != SUNDIALS_NVEC_SERIAL ||
        N_VGetLength(w->vecs[k]) != ctx->ny)
      return -1;
  *v = w->vecs;
  return w->nvecs;
}

/* The linear solve of one Newton step, for the wrapper of Ns + 1 vectors
 * (mem: the CVODES memory, whose user data is the run's fpm_rhs_ctx). */
static int lsolve_all(N_Vector delta, void *mem)
{
  void *ud;
  sunrealtype gamma;
  if (CVodeGetUserData(mem, &ud) != CV_SUCCESS || CVodeGetCurrentGamma(mem, &gamma) != CV_SUCCESS)
    return -1;
  fpm_rhs_ctx *ctx = ud;
  fpm_sim *s = ctx->sim;
  N_Vector *v;
  const int n = vectors_of(delta, ctx, &v);
  if (n < 0) {
    fpm_error e;
    fpm_error_set(&e, FPM_ERR_INTEGRATOR, -1, 0,
                  "the SUNDIALS library's sensitivity vectors are not those flexpm was built "
                  "for (SUNDIALS 6.4's): rebuild flexpm against the installed SUNDIALS");
    sunrealtype t = 0.0;
    CVodeGetCurrentTime(mem, &t);
    fpm_rhs_fail(ctx, t, &e);
    return -1; /* CVODES: unrecoverable */
  }
  fpm_newton_solve_multi(s->LS, s->A, v, n);
  /* cvLsSolve: gamrat = γ/γ_p, and ONE when the factor is of this γ (at
   * the first step, and after a setup in this step: γ_p = γ there). */
  const double gamrat = gamma / fpm_newton_gamma(s->LS);
  if (gamrat != 1.0)
    for (int k = 0; k < n; k++)
      N_VScale(2.0 / (1.0 + gamrat), v[k], v[k]);
  return 0;
}

static SUNNonlinearSolver_Type get_type(SUNNonlinearSolver N)
{
  return SUNNonlinSolGetType(INNER(N));
}
static int initialize(SUNNonlinearSolver N)
{
  return SUNNonlinSolInitialize(INNER(N));
}
static int solve(SUNNonlinearSolver N, N_Vector y0, N_Vector ycor, N_Vector w, sunrealtype tol,
                 sunbooleantype setup, void *mem)
{
  return SUNNonlinSolSolve(INNER(N), y0, ycor, w, tol, setup, mem);
}
static int set_sys(SUNNonlinearSolver N, SUNNonlinSolSysFn f)
{
  return SUNNonlinSolSetSysFn(INNER(N), f);
}
static int set_lsetup(SUNNonlinearSolver N, SUNNonlinSolLSetupFn f)
{
  return SUNNonlinSolSetLSetupFn(INNER(N), f);
}
/* CVODES sets cvNlsLSolveSensSim here at each (re)initialization: the
 * solve of all systems at once is used instead (the matrix and factor are
 * the same; only the order in which the systems are solved differs). */
static int set_lsolve(SUNNonlinearSolver N, SUNNonlinSolLSolveFn f)
{
  return SUNNonlinSolSetLSolveFn(INNER(N), f ? lsolve_all : NULL);
}
static int set_ctest(SUNNonlinearSolver N, SUNNonlinSolConvTestFn f, void *data)
{
  return SUNNonlinSolSetConvTestFn(INNER(N), f, data);
}
static int set_maxiters(SUNNonlinearSolver N, int maxiters)
{
  return SUNNonlinSolSetMaxIters(INNER(N), maxiters);
}
static int get_num_iters(SUNNonlinearSolver N, long *n)
{
  return SUNNonlinSolGetNumIters(INNER(N), n);
}
static int get_cur_iter(SUNNonlinearSolver N, int *k)
{
  return SUNNonlinSolGetCurIter(INNER(N), k);
}
static int get_num_conv_fails(SUNNonlinearSolver N, long *n)
{
  return SUNNonlinSolGetNumConvFails(INNER(N), n);
}
static int free_nls(SUNNonlinearSolver N)
{
  if (!N) return SUN_NLS_SUCCESS;
  SUNNonlinSolFree(INNER(N));
  N->content = NULL;
  SUNNonlinSolFreeEmpty(N);
  return SUN_NLS_SUCCESS;
}

SUNNonlinearSolver fpm_nls_sens_create(int ns, N_Vector y, SUNContext ctx)
{
  SUNNonlinearSolver N = SUNNonlinSolNewEmpty(ctx),
                     inner = N ? SUNNonlinSol_NewtonSens(ns + 1, y, ctx) : NULL;
  if (!inner) {
    if (N) SUNNonlinSolFreeEmpty(N);
    return NULL;
  }
  N->content = inner;
  N->ops->gettype = get_type;
  N->ops->initialize = initialize;
  N->ops->solve = solve;
  N->ops->free = free_nls;
  N->ops->setsysfn = set_sys;
  N->ops->setlsetupfn = set_lsetup;
  N->ops->setlsolvefn = set_lsolve;
  N->ops->setctestfn = set_ctest;
  N->ops->setmaxiters = set_maxiters;
  N->ops->getnumiters = get_num_iters;
  N->ops->getcuriter = get_cur_iter;
  N->ops->getnumconvfails = get_num_conv_fails;
  return N;
}
