/* opt_impl.h — internal: the problem as the optimizer drivers see it.
 *
 * optimize.c turns an fpm_opt_problem into an fpm_opt_scaled: variables
 * u = x / x_scale, objective f / f_scale, constraints c_j / c_scale_j, and
 * gradients scaled to match.  A driver (driver_nlopt.c, driver_ipopt.c)
 * runs one start on it through fpm_opt_scaled_eval and never calls the
 * user's function itself, so counting, the evaluation cache, the
 * bookkeeping of the best point and the handling of FPM_EVAL_STOP are the
 * same for every optimizer.
 */
#ifndef FPM_OPT_IMPL_H
#define FPM_OPT_IMPL_H

#include "flexpm/opt.h"

typedef struct {
  const fpm_opt_problem *p; /* the user's (unscaled) problem */
  int n, m;
  int want_grad; /* the algorithm uses derivatives: every evaluation asks for
                     them, so that f, ∇f, c and ∂c at one point cost one call */
  int max_evals; /* budget of this start */
  double ctol;   /* accepted violation, scaled units */
  double lb[FPM_OPT_MAX_VARS], ub[FPM_OPT_MAX_VARS]; /* scaled bounds (may be ±inf) */
  double u0[FPM_OPT_MAX_VARS];                       /* scaled start */

  /* The last evaluation, scaled (valid when last_rc == FPM_EVAL_OK): drivers
   * read f, grad, c and cjac (m × n row-major, as NLopt wants it) here. */
  int have_last, last_grad, last_rc;
  double last_u[FPM_OPT_MAX_VARS];
  double f;
  double grad[FPM_OPT_MAX_VARS];
  double c[FPM_OPT_MAX_CONS];
  double cjac[FPM_OPT_MAX_CONS * FPM_OPT_MAX_VARS];

  /* This start so far. */
  int nevals;    /* calls of the user's eval */
  int nfailed;   /* of which FPM_EVAL_FAILED (or non-finite output) */
  int stopped;   /* FPM_EVAL_STOP seen: no further call of the user's eval */
  double big;    /* largest |f|, |c_j| seen (scaled): base of NLopt's penalty */
  int have_best; /* best valid point: feasible first, then lowest f */
  double best_x[FPM_OPT_MAX_VARS], best_f, best_c[FPM_OPT_MAX_CONS]; /* unscaled */
  double best_viol; /* max_j max(c_j / c_scale_j, 0) */

  double x[FPM_OPT_MAX_VARS]; /* scratch: the unscaled point */
} fpm_opt_scaled;

/* What a driver reports about its start beyond the evaluations. */
typedef struct {
  char status[96]; /* the optimizer's own status, e.g. "NLopt LD_SLSQP: XTOL_REACHED" */
  int interrupted; /* ended by FPM_EVAL_STOP */
  /* The optimizer's own multipliers at its final point (scaled problem):
   * have_mult = 0 when it has none (NLopt). */
  int have_mult;
  double u_final[FPM_OPT_MAX_VARS];
  double mult_c[FPM_OPT_MAX_CONS], mult_lb[FPM_OPT_MAX_VARS], mult_ub[FPM_OPT_MAX_VARS];
} fpm_opt_run;

/* Evaluate at the scaled point u (n), with gradients when need_grad or
 * s->want_grad.  Returns FPM_EVAL_OK (results in s->f, grad, c, cjac),
 * FPM_EVAL_FAILED (also for NaN/Inf output) or FPM_EVAL_STOP (also for
 * every call after the first stop).  The same u twice costs one call. */
int fpm_opt_scaled_eval(fpm_opt_scaled *s, const double *u, int need_grad);

/* ---- the driver table ------------------------------------------------------
 *
 * A driver is a type object: its name, the algorithms it runs, what they
 * can do, and one start.  optimize.c finds the driver of an algorithm in
 * its table and never tests names itself, so a third optimizer is one new
 * file (driver_X.c with its fpm_opt_X_driver) and one row of that table. */
typedef struct {
  const char *name; /* "NLopt", "Ipopt" */
  /* 1 if ALGORITHM is one of this driver's names. */
  int (*knows)(const char *algorithm);
  /* Can the algorithm of st (and its local optimizer) run p?  Sets
   * *want_grad (it uses derivatives); FPM_ERR_ARG with the reason if not. */
  fpm_status (*check)(const fpm_opt_problem *p, const fpm_opt_settings *st, int *want_grad,
                      fpm_error *err);
  /* 1 if a start that stops early while still infeasible may be started
   * again from its best point (the local methods). */
  int (*restartable)(const char *algorithm);
  /* One start from s->u0; seed for stochastic algorithms.  FPM_OK unless
   * the optimizer could not run at all; a run that ends without
   * convergence is FPM_OK with its status in out. */
  fpm_status (*run)(fpm_opt_scaled *s, const fpm_opt_settings *st, unsigned long seed,
                    fpm_opt_run *out, fpm_error *err);
  /* 1 if two runs may go at once, on two threads of one process, each
   * with its own problem (threads.c). */
  int reentrant;
} fpm_opt_driver;

extern const fpm_opt_driver fpm_opt_nlopt_driver; /* driver_nlopt.c */
extern const fpm_opt_driver fpm_opt_ipopt_driver; /* driver_ipopt.c */

#endif
