/* newton.h — internal: the linear solver of CVODES's Newton systems with
 * the kinematic rows eliminated (newton.c). */
#ifndef FPM_SIM_NEWTON_H
#define FPM_SIM_NEWTON_H

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

/* A matrix-based direct SUNLinearSolver for M = I − γJ, y = (p, v, x) of
 * sizes (nk, nk, ny − 2 nk), when the first nk rows of J are exactly
 * [0 I 0] (ṗ = v: the analytic Jacobians of both formulations).  It
 * factors the (ny − nk)-square Schur complement instead of M.  y is a
 * template vector of length ny; NULL if out of memory. */
SUNLinearSolver fpm_newton_solver(N_Vector y, int nk, SUNContext ctx);

/* Solve M x = b in place for each of b[0..nb) with the factor of the last
 * setup of S (a solver of fpm_newton_solver) and A, its matrix: per vector
 * the very operations of S's own solve, so the same bits, the columns'
 * reduced systems solved together (fpm_lu_solve_multi).  S's own solve
 * stays a loop of its own: made through this with one column, a plain run
 * took 9 % longer (bench_sim, measured). */
void fpm_newton_solve_multi(SUNLinearSolver S, SUNMatrix A, N_Vector *b, int nb);

/* γ of the matrix S last factored. */
double fpm_newton_gamma(SUNLinearSolver S);

/* CVLsLinSysFn (user data: the fpm_rhs_ctx): A = I − γJ, with J from the
 * formulation's analytic Jacobian into ctx->jac_saved when CVODES asks for
 * a new one (!jok), else the saved one; the first set-up after a restart
 * (ctx->keep_jac) keeps the saved one and says it is not current.  It
 * replaces CVODES's own copy and scale-and-add of the whole matrix by one
 * pass. */
int fpm_newton_linsys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                      sunbooleantype *jcur, sunrealtype gamma, void *ud, N_Vector tmp1,
                      N_Vector tmp2, N_Vector tmp3);

#endif
