/* driver_ipopt.c — one start of Ipopt (3.11 C interface) on the scaled
 * problem (opt_impl.h): constraints g_j(u) ≤ 0 as g_L = -inf, g_U = 0, a
 * dense m × n Jacobian, a limited-memory Hessian, and the options flexpm
 * needs (silence, tolerances from the settings, the evaluation budget).
 *
 * Failed evaluations are reported to Ipopt as such (the callback returns
 * FALSE): Ipopt then cuts the step back, i.e. rejects the point, which is
 * what a failed simulation means.  FPM_EVAL_STOP ends the run at the next
 * intermediate callback.  Only MUMPS is linked; the HSL solvers are never
 * selected (ma77/ma97 would exit() the process when missing).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <IpStdCInterface.h>

#include "opt_impl.h"

/* Ipopt treats |bound| ≥ 1e19 (nlp_*_bound_inf) as no bound. */
#define IP_INF 2e19

typedef struct {
  fpm_opt_scaled *s;
  int budget_hit; /* stopped because max_evals was reached */
} ip_data;

/* ---- callbacks ------------------------------------------------------------ */

/* Every callback evaluates with gradients: Ipopt asks for f, ∇f, g and the
 * Jacobian at the same point one after the other, and the cache in
 * fpm_opt_scaled_eval turns the four calls into one evaluation. */
static Bool ip_eval(ip_data *d, const Number *u)
{
  return fpm_opt_scaled_eval(d->s, u, 1) == FPM_EVAL_OK;
}

static Bool ip_f(Index n, Number *u, Bool new_x, Number *obj, UserDataPtr ud)
{
  ip_data *d = ud;
  (void)n, (void)new_x;
  if (!ip_eval(d, u)) return FALSE;
  *obj = d->s->f;
  return TRUE;
}

static Bool ip_grad_f(Index n, Number *u, Bool new_x, Number *grad, UserDataPtr ud)
{
  ip_data *d = ud;
  (void)new_x;
  if (!ip_eval(d, u)) return FALSE;
  memcpy(grad, d->s->grad, (size_t)n * sizeof *grad);
  return TRUE;
}

static Bool ip_g(Index n, Number *u, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
  ip_data *d = ud;
  (void)n, (void)new_x;
  if (!ip_eval(d, u)) return FALSE;
  memcpy(g, d->s->c, (size_t)m * sizeof *g);
  return TRUE;
}

/* Dense, row-major: entry k = j n + i is ∂g_j/∂u_i, as in s->cjac. */
static Bool ip_jac_g(Index n, Number *u, Bool new_x, Index m, Index nele, Index *row, Index *col,
                     Number *values, UserDataPtr ud)
{
  ip_data *d = ud;
  (void)new_x;
  if (!values) {
    for (Index k = 0; k < nele; k++) {
      row[k] = k / n;
      col[k] = k % n;
    }
    return TRUE;
  }
  if (!ip_eval(d, u)) return FALSE;
  memcpy(values, d->s->cjac, (size_t)m * (size_t)n * sizeof *values);
  return TRUE;
}

/* Never called with the limited-memory Hessian, but Ipopt 3.11 refuses a
 * NULL eval_h (Invalid_Problem_Definition). */
static Bool ip_h(Index n, Number *u, Bool new_x, Number obj_factor, Index m, Number *lambda,
                 Bool new_lambda, Index nele, Index *row, Index *col, Number *values,
                 UserDataPtr ud)
{
  (void)n, (void)u, (void)new_x, (void)obj_factor, (void)m, (void)lambda;
  (void)new_lambda, (void)nele, (void)row, (void)col, (void)values, (void)ud;
  return FALSE;
}

/* Once per iteration: the place where Ipopt can be told to stop. */
static Bool ip_iter(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du, Number mu,
                    Number d_norm, Number reg, Number alpha_du, Number alpha_pr, Index ls,
                    UserDataPtr ud)
{
  ip_data *d = ud;
  (void)alg_mod, (void)iter, (void)obj, (void)inf_pr, (void)inf_du, (void)mu;
  (void)d_norm, (void)reg, (void)alpha_du, (void)alpha_pr, (void)ls;
  if (d->s->stopped) return FALSE;
  if (d->s->nevals >= d->s->max_evals) {
    d->budget_hit = 1;
    return FALSE;
  }
  return TRUE;
}

/* ---- options -------------------------------------------------------------- */

/* Ipopt's tol bounds the scaled KKT error, about the size of the reduced
 * gradient, so the error is ~tol in u and ~tol² in f: tol = xtol_rel
 * keeps x to about xtol_rel and sqrt(ftol_rel) f to about ftol_rel. */
static double ip_tol(const fpm_opt_settings *st)
{
  double t = HUGE_VAL;
  if (st->xtol_rel > 0) t = st->xtol_rel;
  if (st->ftol_rel > 0) t = fmin(t, sqrt(st->ftol_rel));
  if (!isfinite(t)) t = 1e-8; /* neither given: Ipopt's default */
  return fmax(t, 1e-14);
}

/* The 3.11 interface takes char *; copy rather than cast away const. */
static int ip_str(IpoptProblem nlp, const char *key, const char *val)
{
  char k[64], v[64];
  snprintf(k, sizeof k, "%s", key);
  snprintf(v, sizeof v, "%s", val);
  return AddIpoptStrOption(nlp, k, v);
}

static int ip_num(IpoptProblem nlp, const char *key, double val)
{
  char k[64];
  snprintf(k, sizeof k, "%s", key);
  return AddIpoptNumOption(nlp, k, val);
}

static int ip_int(IpoptProblem nlp, const char *key, int val)
{
  char k[64];
  snprintf(k, sizeof k, "%s", key);
  return AddIpoptIntOption(nlp, k, val);
}

static fpm_status ip_options(IpoptProblem nlp, const fpm_opt_settings *st, fpm_error *err)
{
  /* Ipopt needs constr_viol_tol > 0. */
  double ctol = fmax(st->ctol, 1e-14);
  int ok = ip_str(nlp, "sb", "yes") /* no banner */
    && ip_int(nlp, "print_level", 0) && ip_str(nlp, "hessian_approximation", "limited-memory") &&
    ip_num(nlp, "tol", ip_tol(st)) &&
    ip_num(nlp, "constr_viol_tol", ctol)
    /* "acceptable" must not mean more infeasible than ctol */
    && ip_num(nlp, "acceptable_constr_viol_tol", ctol)
    /* every iteration costs at least one evaluation */
    && ip_int(nlp, "max_iter", st->max_evals)
    /* evaluate inside the user's bounds only, as NLopt does: the
            * model may be undefined outside them */
    && ip_num(nlp, "bound_relax_factor", 0.0);
  if (!ok) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: Ipopt rejected an option");
  return FPM_OK;
}

/* ---- run ------------------------------------------------------------------ */

static const char *ip_status_name(enum ApplicationReturnStatus rc)
{
  switch (rc) {
  case Solve_Succeeded: return "Solve_Succeeded";
  case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
  case Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
  case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
  case Diverging_Iterates: return "Diverging_Iterates";
  case User_Requested_Stop: return "User_Requested_Stop";
  case Feasible_Point_Found: return "Feasible_Point_Found";
  case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
  case Restoration_Failed: return "Restoration_Failed";
  case Error_In_Step_Computation: return "Error_In_Step_Computation";
  case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
  case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
  case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
  case Invalid_Option: return "Invalid_Option";
  case Invalid_Number_Detected: return "Invalid_Number_Detected";
  case Unrecoverable_Exception: return "Unrecoverable_Exception";
  case NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
  case Insufficient_Memory: return "Insufficient_Memory";
  case Internal_Error: return "Internal_Error";
  }
  return "unknown status";
}

static void ip_bounds(const fpm_opt_scaled *s, Number *xl, Number *xu, Number *gl, Number *gu)
{
  for (int i = 0; i < s->n; i++) {
    xl[i] = fmax(s->lb[i], -IP_INF);
    xu[i] = fmin(s->ub[i], IP_INF);
  }
  for (int j = 0; j < s->m; j++) {
    gl[j] = -IP_INF;
    gu[j] = 0;
  }
}

static fpm_status ip_finish(enum ApplicationReturnStatus rc, const ip_data *d, fpm_opt_run *out,
                            fpm_error *err)
{
  const char *name = ip_status_name(rc);
  out->interrupted = d->s->stopped;
  /* Both stops go through the intermediate callback (User_Requested_Stop)
   * or, when the stop came inside a line search, through Ipopt's handling
   * of failed evaluations: name the cause, then Ipopt's status. */
  if (d->budget_hit)
    snprintf(out->status, sizeof out->status, "Ipopt: max_evals reached (%s)", name);
  else if (d->s->stopped)
    snprintf(out->status, sizeof out->status, "Ipopt: interrupted by FPM_EVAL_STOP (%s)", name);
  else
    snprintf(out->status, sizeof out->status, "Ipopt: %s", name);
  if (rc == Insufficient_Memory)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: Ipopt ran out of memory");
  if (rc == Invalid_Problem_Definition || rc == Invalid_Option)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: Ipopt refused the problem (%s)",
                         name);
  return FPM_OK;
}

static fpm_status ip_run(fpm_opt_scaled *s, const fpm_opt_settings *st, unsigned long seed,
                         fpm_opt_run *out, fpm_error *err)
{
  (void)seed; /* deterministic */
  Number xl[FPM_OPT_MAX_VARS], xu[FPM_OPT_MAX_VARS], gl[FPM_OPT_MAX_CONS], gu[FPM_OPT_MAX_CONS];
  Number u[FPM_OPT_MAX_VARS], g[FPM_OPT_MAX_CONS], mult_g[FPM_OPT_MAX_CONS];
  Number mult_l[FPM_OPT_MAX_VARS], mult_u[FPM_OPT_MAX_VARS];
  Number obj = HUGE_VAL; /* Ipopt leaves it unset when it fails */
  ip_data d = {s, 0};
  IpoptProblem nlp;
  enum ApplicationReturnStatus rc;
  fpm_status status;
  ip_bounds(s, xl, xu, gl, gu);
  nlp = CreateIpoptProblem(s->n, xl, xu, s->m, gl, gu, s->m * s->n, 0, 0, ip_f, ip_g, ip_grad_f,
                           ip_jac_g, ip_h);
  if (!nlp) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: CreateIpoptProblem failed");
  status = ip_options(nlp, st, err);
  if (!status && !SetIntermediateCallback(nlp, ip_iter))
    status = fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: Ipopt refused the callback");
  if (!status) {
    memcpy(u, s->u0, (size_t)s->n * sizeof *u);
    rc = IpoptSolve(nlp, u, g, &obj, mult_g, mult_l, mult_u, &d);
    status = ip_finish(rc, &d, out, err);
    /* Its multipliers, at its final point (mult_g for g ≤ 0, z_L, z_U). */
    out->have_mult =
      status == FPM_OK && (rc == Solve_Succeeded || rc == Solved_To_Acceptable_Level);
    memcpy(out->u_final, u, (size_t)s->n * sizeof *u);
    memcpy(out->mult_c, mult_g, (size_t)s->m * sizeof *mult_g);
    memcpy(out->mult_lb, mult_l, (size_t)s->n * sizeof *mult_l);
    memcpy(out->mult_ub, mult_u, (size_t)s->n * sizeof *mult_u);
  }
  FreeIpoptProblem(nlp);
  return status;
}

/* ---- the driver ----------------------------------------------------------- */

static int ip_knows(const char *algorithm)
{
  return strcmp(algorithm, "IPOPT") == 0;
}

static fpm_status ip_check(const fpm_opt_problem *p, const fpm_opt_settings *st, int *want_grad,
                           fpm_error *err)
{
  (void)p;
  (void)st;
  (void)err;
  *want_grad = 1; /* first derivatives; the Hessian is approximated (L-BFGS) */
  return FPM_OK;
}

static int ip_restartable(const char *algorithm)
{
  (void)algorithm;
  return 0; /* its restoration phase handles infeasible stops itself */
}

/* Not reentrant: its linear solver here, Debian's sequential MUMPS, is not
 * documented as safe on two threads at once. */
const fpm_opt_driver fpm_opt_ipopt_driver = {
  .name = "Ipopt",
  .knows = ip_knows,
  .check = ip_check,
  .restartable = ip_restartable,
  .run = ip_run,
  .reentrant = 0,
};
