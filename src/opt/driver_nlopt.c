/* driver_nlopt.c — one start of an NLopt algorithm on the scaled problem
 * (opt_impl.h): the algorithm by name and what it can handle, bounds, the
 * objective, all inequality constraints as one vector constraint with
 * tolerance ctol, the stopping criteria, the local optimizer of
 * MLSL/AUGLAG, and what NLopt is told when an evaluation fails or asks to
 * stop.
 *
 * Failed evaluations.  NLopt has no notion of a rejected point and a NaN
 * derails every one of its algorithms, so a point the model could not
 * evaluate gets a penalty: f = c_j = max(1e6, 10 × the largest |f| or |c_j|
 * seen in this start), in scaled units, with zero gradients.  The value is
 * finite, larger than anything met so far, and reads as strongly
 * infeasible, so line searches (SLSQP) and the conservative inner
 * iterations of MMA/CCSAQ back off and COBYLA/ISRES rank the point last.
 * The zero gradient is never used to build a step: such a point is never
 * accepted as an iterate.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nlopt.h>

#include "opt_impl.h"

#define NL_PENALTY_FLOOR 1e6

typedef struct {
  fpm_opt_scaled *s;
  nlopt_opt opt; /* to force a stop from inside a callback */
} nl_data;

/* ---- algorithms ----------------------------------------------------------- */

static int nl_lookup(const char *name, nlopt_algorithm *a)
{
  int v;
  if (!name || !name[0]) return 0;
  v = (int)nlopt_algorithm_from_string(name); /* -1 if unknown (NLopt ≥ 2.7) */
  if (v < 0 || v >= NLOPT_NUM_ALGORITHMS) return 0;
  /* Debian's build lacks StoGO, AGS and Nocedal's L-BFGS; NLopt marks them
   * in the description only, and nlopt_optimize would fail late. */
  if (strstr(nlopt_algorithm_name((nlopt_algorithm)v), "NOT COMPILED")) return 0;
  *a = (nlopt_algorithm)v;
  return 1;
}

static int nl_knows(const char *name)
{
  nlopt_algorithm a;
  return nl_lookup(name, &a);
}

/* The list of NLopt's inequality_ok() (options.c, 2.7). */
static int nl_inequalities_ok(nlopt_algorithm a)
{
  switch (a) {
  case NLOPT_LD_MMA:
  case NLOPT_LD_CCSAQ:
  case NLOPT_LD_SLSQP:
  case NLOPT_LN_COBYLA:
  case NLOPT_GN_ISRES:
  case NLOPT_GN_ORIG_DIRECT:
  case NLOPT_GN_ORIG_DIRECT_L:
  case NLOPT_GN_AGS:
  case NLOPT_AUGLAG:
  case NLOPT_AUGLAG_EQ:
  case NLOPT_LN_AUGLAG:
  case NLOPT_LD_AUGLAG:
  case NLOPT_LN_AUGLAG_EQ:
  case NLOPT_LD_AUGLAG_EQ: return 1;
  default: return 0;
  }
}

/* The algorithms for which NLopt insists on a local optimizer. */
static int nl_needs_local(nlopt_algorithm a)
{
  return a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS || a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ;
}

/* NLopt's naming: G… global (finite box), .D… uses gradients. */
static int nl_global(nlopt_algorithm a)
{
  return nlopt_algorithm_to_string(a)[0] == 'G';
}
static int nl_uses_grad(nlopt_algorithm a)
{
  return nlopt_algorithm_to_string(a)[1] == 'D';
}

static fpm_status nl_check_local(const fpm_opt_settings *st, int *want_grad, fpm_error *err)
{
  nlopt_algorithm l;
  if (!nl_lookup(st->local_algorithm, &l) || st->local_algorithm[0] != 'L')
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: %s needs a local NLopt algorithm (LD_* or LN_*, e.g. "
                         "LD_SLSQP) as local_algorithm, not \"%s\"",
                         st->algorithm, st->local_algorithm);
  *want_grad = nl_uses_grad(l);
  return FPM_OK;
}

static fpm_status nl_check_box(const fpm_opt_problem *p, const char *name, fpm_error *err)
{
  for (int i = 0; i < p->n; i++)
    if (!isfinite(p->lb[i]) || !isfinite(p->ub[i]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: the global algorithm %s needs finite bounds on every "
                           "variable; variable %d has [%g, %g]",
                           name, i, p->lb[i], p->ub[i]);
  return FPM_OK;
}

static fpm_status nl_check(const fpm_opt_problem *p, const fpm_opt_settings *st, int *want_grad,
                           fpm_error *err)
{
  nlopt_algorithm a;
  fpm_status status;
  if (!nl_lookup(st->algorithm, &a))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: unknown NLopt algorithm \"%s\"",
                         st->algorithm);
  if (p->m > 0 && !nl_inequalities_ok(a))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: %s handles bound constraints only, but the problem has %d "
                         "inequality constraint%s; use LD_SLSQP, LD_MMA, LD_CCSAQ, LN_COBYLA, "
                         "GN_ISRES or IPOPT",
                         st->algorithm, p->m, p->m == 1 ? "" : "s");
  if (nl_global(a) && (status = nl_check_box(p, st->algorithm, err))) return status;
  if (nl_needs_local(a)) return nl_check_local(st, want_grad, err);
  *want_grad = nl_uses_grad(a);
  return FPM_OK;
}

/* ---- callbacks ------------------------------------------------------------ */

static double nl_penalty(const fpm_opt_scaled *s)
{
  return fmax(NL_PENALTY_FLOOR, 10 * s->big);
}

/* Evaluate at u; after a stop request, NLopt is told to stop and gets the
 * penalty until it does. */
static int nl_eval(nl_data *d, const double *u, int need_grad)
{
  int rc = fpm_opt_scaled_eval(d->s, u, need_grad);
  if (rc == FPM_EVAL_STOP) nlopt_force_stop(d->opt);
  return rc;
}

static double nl_objective(unsigned n, const double *u, double *grad, void *data)
{
  nl_data *d = data;
  fpm_opt_scaled *s = d->s;
  if (nl_eval(d, u, grad != NULL) == FPM_EVAL_OK) {
    if (grad) memcpy(grad, s->grad, n * sizeof *grad);
    return s->f;
  }
  if (grad) memset(grad, 0, n * sizeof *grad);
  return nl_penalty(s);
}

static void nl_constraints(unsigned m, double *result, unsigned n, const double *u, double *grad,
                           void *data)
{
  nl_data *d = data;
  fpm_opt_scaled *s = d->s;
  if (nl_eval(d, u, grad != NULL) == FPM_EVAL_OK) {
    memcpy(result, s->c, m * sizeof *result);
    if (grad) memcpy(grad, s->cjac, (size_t)m * n * sizeof *grad);
    return;
  }
  for (unsigned j = 0; j < m; j++)
    result[j] = nl_penalty(s);
  if (grad) memset(grad, 0, (size_t)m * n * sizeof *grad);
}

/* ---- setup ---------------------------------------------------------------- */

static fpm_status nl_fail(nlopt_opt opt, const char *what, nlopt_result r, fpm_error *err)
{
  const char *msg = nlopt_get_errmsg(opt);
  if (r == NLOPT_OUT_OF_MEMORY)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: NLopt out of memory (%s)", what);
  return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: NLopt rejected %s: %s (%s)", what,
                       nlopt_result_to_string(r), msg ? msg : "no message");
}

static fpm_status nl_set_local(nlopt_opt opt, const fpm_opt_settings *st, fpm_error *err)
{
  nlopt_algorithm a;
  nlopt_opt local;
  nlopt_result r;
  if (!nl_lookup(st->local_algorithm, &a)) /* checked by nl_check */
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: unknown local algorithm \"%s\"",
                         st->local_algorithm);
  local = nlopt_create(a, nlopt_get_dimension(opt));
  if (!local) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: nlopt_create failed");
  /* The local searches stop on the same tolerances; the global maxeval
   * bounds the whole run (MLSL passes the remaining budget down). */
  nlopt_set_xtol_rel(local, st->xtol_rel);
  nlopt_set_ftol_rel(local, st->ftol_rel);
  r = nlopt_set_local_optimizer(opt, local); /* copies local */
  nlopt_destroy(local);
  return r < 0 ? nl_fail(opt, "the local optimizer", r, err) : FPM_OK;
}

static fpm_status nl_configure(nlopt_opt opt, nl_data *d, const fpm_opt_settings *st,
                               fpm_error *err)
{
  fpm_opt_scaled *s = d->s;
  double tol[FPM_OPT_MAX_CONS];
  nlopt_algorithm a = nlopt_get_algorithm(opt);
  nlopt_result r;
  if ((r = nlopt_set_lower_bounds(opt, s->lb)) < 0 || (r = nlopt_set_upper_bounds(opt, s->ub)) < 0)
    return nl_fail(opt, "the bounds", r, err);
  if ((r = nlopt_set_min_objective(opt, nl_objective, d)) < 0)
    return nl_fail(opt, "the objective", r, err);
  for (int j = 0; j < s->m; j++)
    tol[j] = s->ctol;
  if (s->m > 0 &&
      (r = nlopt_add_inequality_mconstraint(opt, (unsigned)s->m, nl_constraints, d, tol)) < 0)
    return nl_fail(opt, "the inequality constraints", r, err);
  nlopt_set_xtol_rel(opt, st->xtol_rel);
  nlopt_set_ftol_rel(opt, st->ftol_rel);
  nlopt_set_maxeval(opt, st->max_evals);
  return nl_needs_local(a) ? nl_set_local(opt, st, err) : FPM_OK;
}

static void nl_status(nlopt_opt opt, const fpm_opt_settings *st, nlopt_result r, fpm_opt_run *out)
{
  const char *msg = r < 0 ? nlopt_get_errmsg(opt) : NULL;
  snprintf(out->status, sizeof out->status, "NLopt %s: %s%s%s", st->algorithm,
           nlopt_result_to_string(r), msg ? ": " : "", msg ? msg : "");
}

static fpm_status nl_run(fpm_opt_scaled *s, const fpm_opt_settings *st, unsigned long seed,
                         fpm_opt_run *out, fpm_error *err)
{
  nlopt_algorithm a;
  nl_data d;
  double u[FPM_OPT_MAX_VARS], fopt = HUGE_VAL;
  fpm_status status;
  nlopt_result r;
  if (!nl_lookup(st->algorithm, &a))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: unknown NLopt algorithm \"%s\"",
                         st->algorithm);
  d.s = s;
  d.opt = nlopt_create(a, (unsigned)s->n);
  if (!d.opt) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: nlopt_create failed");
  status = nl_configure(d.opt, &d, st, err);
  if (!status) {
    /* NLopt's generator (its own state, per thread) drives ISRES, MLSL,
     * CRS, ESCH, …; seeding it makes every run reproducible. */
    nlopt_srand(seed);
    memcpy(u, s->u0, (size_t)s->n * sizeof *u);
    r = nlopt_optimize(d.opt, u, &fopt);
    nl_status(d.opt, st, r, out);
    out->interrupted = s->stopped;
    if (r == NLOPT_INVALID_ARGS || r == NLOPT_OUT_OF_MEMORY)
      status = nl_fail(d.opt, "the problem", r, err);
  }
  nlopt_destroy(d.opt);
  return status;
}

/* ---- the driver ----------------------------------------------------------- */

/* A local method (LD_*, LN_*) may stop on a small step while still
 * infeasible; the global ones explore the box themselves. */
static int nl_restartable(const char *algorithm)
{
  return strncmp(algorithm, "LD_", 3) == 0 || strncmp(algorithm, "LN_", 3) == 0;
}

/* Reentrant: an nlopt_opt is its own, and the generator's state is per
 * thread (libnlopt keeps it thread-local). */
const fpm_opt_driver fpm_opt_nlopt_driver = {
  .name = "NLopt",
  .knows = nl_knows,
  .check = nl_check,
  .restartable = nl_restartable,
  .run = nl_run,
  .reentrant = 1,
};
