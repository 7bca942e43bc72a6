/* optimize.c — fpm_optimize: checks the problem and the settings, presents
 * the problem to the drivers in scaled units (opt_impl.h), runs the starts
 * (start 0 from x0, the others drawn uniformly in the bounds from the
 * seed) and keeps the best point: feasible first, then lowest f.
 *
 * The result of a start is the best point the user's function returned
 * during it, not the driver's last iterate.  That is what NLopt itself
 * reports (best feasible point within the constraint tolerance), and it
 * gives the same meaning to Ipopt, to interrupted runs and to runs that
 * ended on a failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "opt_impl.h"

void fpm_opt_settings_default(fpm_opt_settings *s)
{
  if (!s) return;
  memset(s, 0, sizeof *s);
  strcpy(s->algorithm, "LD_SLSQP");
  strcpy(s->local_algorithm, "LD_SLSQP");
  s->xtol_rel = 1e-6;
  s->ftol_rel = 1e-10;
  s->ctol = 1e-6;
  s->max_evals = 200;
  s->multistart = 1;
  s->seed = 1;
}

/* The drivers, each a type object (opt_impl.h); the first that knows an
 * algorithm runs it. */
static const fpm_opt_driver *const drivers[] = {&fpm_opt_ipopt_driver, &fpm_opt_nlopt_driver};

static const fpm_opt_driver *driver_of(const char *algorithm)
{
  for (size_t k = 0; algorithm && k < sizeof drivers / sizeof drivers[0]; k++)
    if (drivers[k]->knows(algorithm)) return drivers[k];
  return NULL;
}

int fpm_opt_algorithm_known(const char *name)
{
  return driver_of(name) != NULL;
}

int fpm_opt_reentrant(const char *algorithm)
{
  const fpm_opt_driver *d = driver_of(algorithm);
  return d && d->reentrant;
}

/* ---- starts --------------------------------------------------------------- */

/* SplitMix64: a counter-based generator, so start k depends on (seed, k)
 * only and no state survives the call (no rand()). */
static uint64_t splitmix64(uint64_t *state)
{
  uint64_t z = (*state += UINT64_C(0x9E3779B97F4A7C15));
  z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
  z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
  return z ^ (z >> 31);
}

void fpm_opt_start_point(const fpm_opt_problem *p, unsigned seed, int k, double *x)
{
  uint64_t state = ((uint64_t)seed << 32) ^ (uint64_t)(uint32_t)k;
  if (k <= 0) {
    memcpy(x, p->x0, (size_t)p->n * sizeof *x);
    return;
  }
  for (int i = 0; i < p->n; i++) {
    double r = (double)(splitmix64(&state) >> 11) * 0x1.0p-53; /* [0, 1) */
    x[i] = p->lb[i] + (p->ub[i] - p->lb[i]) * r;
  }
}

/* ---- validation ----------------------------------------------------------- */

static int positive(double v)
{
  return isfinite(v) && v > 0;
}

static fpm_status check_bounds(const fpm_opt_problem *p, fpm_error *err)
{
  for (int i = 0; i < p->n; i++) {
    double lb = p->lb[i], ub = p->ub[i], x = p->x0[i];
    if (isnan(lb) || isnan(ub) || lb == HUGE_VAL || ub == -HUGE_VAL || lb > ub)
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: variable %d has bounds [%g, %g] (need lb <= ub, "
                           "no NaN, lb < inf, ub > -inf)",
                           i, lb, ub);
    if (!isfinite(x) || x < lb || x > ub)
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: start x0[%d] = %g is outside its bounds [%g, %g]", i, x, lb,
                           ub);
    if (!positive(p->x_scale[i]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: x_scale[%d] = %g must be finite and > 0", i, p->x_scale[i]);
  }
  return FPM_OK;
}

static fpm_status check_problem(const fpm_opt_problem *p, fpm_error *err)
{
  if (p->n < 1 || p->n > FPM_OPT_MAX_VARS)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: n = %d variables (need 1 to %d)",
                         p->n, FPM_OPT_MAX_VARS);
  if (p->m < 0 || p->m > FPM_OPT_MAX_CONS)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: m = %d constraints (need 0 to %d)",
                         p->m, FPM_OPT_MAX_CONS);
  if (!p->eval)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: no evaluation function (eval is NULL)");
  if (!positive(p->f_scale))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: f_scale = %g must be finite and > 0",
                         p->f_scale);
  for (int j = 0; j < p->m; j++)
    if (!positive(p->c_scale[j]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: c_scale[%d] = %g must be finite and > 0", j, p->c_scale[j]);
  return check_bounds(p, err);
}

static int terminated(const char *s, size_t size)
{
  return memchr(s, '\0', size) != NULL;
}

static fpm_status check_numbers(const fpm_opt_settings *s, fpm_error *err)
{
  if (!(s->xtol_rel >= 0 && isfinite(s->xtol_rel)) || !(s->ftol_rel >= 0 && isfinite(s->ftol_rel)))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: xtol_rel = %g and ftol_rel = %g must be finite and >= 0",
                         s->xtol_rel, s->ftol_rel);
  if (!(s->ctol >= 0 && isfinite(s->ctol)))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: ctol = %g must be finite and >= 0",
                         s->ctol);
  if (s->max_evals < 1)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: max_evals = %d must be >= 1",
                         s->max_evals);
  if (s->multistart < 1)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "optimizer: multistart = %d must be >= 1",
                         s->multistart);
  return FPM_OK;
}

/* Random starts are drawn in the box, so the box must be finite. */
static fpm_status check_multistart(const fpm_opt_problem *p, const fpm_opt_settings *s,
                                   fpm_error *err)
{
  if (s->multistart == 1) return FPM_OK;
  for (int i = 0; i < p->n; i++)
    if (!isfinite(p->lb[i]) || !isfinite(p->ub[i]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "optimizer: multistart = %d draws starts in the bounds, but "
                           "variable %d has bounds [%g, %g]; give finite bounds",
                           s->multistart, i, p->lb[i], p->ub[i]);
  return FPM_OK;
}

static fpm_status check_settings(const fpm_opt_problem *p, const fpm_opt_settings *s,
                                 int *want_grad, fpm_error *err)
{
  fpm_status st;
  if (!terminated(s->algorithm, sizeof s->algorithm) ||
      !terminated(s->local_algorithm, sizeof s->local_algorithm))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: algorithm names must be NUL-terminated strings");
  if (!fpm_opt_algorithm_known(s->algorithm))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "optimizer: unknown algorithm \"%s\" (use an NLopt name such as "
                         "LD_SLSQP, LD_MMA, LD_CCSAQ, LN_COBYLA, LN_BOBYQA, GN_ISRES, "
                         "G_MLSL_LDS, or IPOPT)",
                         s->algorithm);
  if ((st = check_numbers(s, err)) || (st = check_multistart(p, s, err))) return st;
  return driver_of(s->algorithm)->check(p, s, want_grad, err);
}

/* ---- the scaled problem --------------------------------------------------- */

static void scaled_init(fpm_opt_scaled *s, const fpm_opt_problem *p, const fpm_opt_settings *st,
                        int want_grad)
{
  memset(s, 0, sizeof *s);
  s->p = p;
  s->n = p->n;
  s->m = p->m;
  s->want_grad = want_grad;
  s->max_evals = st->max_evals;
  s->ctol = st->ctol;
  for (int i = 0; i < p->n; i++) {
    s->lb[i] = p->lb[i] / p->x_scale[i];
    s->ub[i] = p->ub[i] / p->x_scale[i];
  }
}

/* Reset the per-start state and set the start (unscaled x). */
static void scaled_start(fpm_opt_scaled *s, const double *x)
{
  s->have_last = 0;
  s->nevals = s->nfailed = s->stopped = s->have_best = 0;
  s->big = 0;
  for (int i = 0; i < s->n; i++) {
    double u = x[i] / s->p->x_scale[i];
    /* Rounding of the division must not put the start outside the box. */
    s->u0[i] = fmin(fmax(u, s->lb[i]), s->ub[i]);
  }
}

int fpm_opt_better(double viol_a, double f_a, double viol_b, double f_b, double ctol)
{
  int fa = viol_a <= ctol, fb = viol_b <= ctol;
  if (fa != fb) return fa;
  if (fa) return f_a < f_b;
  return viol_a < viol_b || (viol_a == viol_b && f_a < f_b);
}

static int cache_hit(const fpm_opt_scaled *s, const double *u, int need_grad)
{
  if (!s->have_last || (need_grad && !s->last_grad)) return 0;
  for (int i = 0; i < s->n; i++)
    if (u[i] != s->last_u[i]) return 0;
  return 1;
}

static int all_finite(const double *v, int k)
{
  for (int i = 0; i < k; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

double fpm_opt_violation(const fpm_opt_problem *p, const double *c)
{
  double v = 0;
  for (int j = 0; j < p->m; j++)
    v = fmax(v, c[j] / p->c_scale[j]);
  return v;
}

static double scaled_violation(const fpm_opt_scaled *s)
{
  return fpm_opt_violation(s->p, s->c);
}

/* Called with the unscaled f, c of a valid evaluation at s->x. */
static void track_best(fpm_opt_scaled *s)
{
  double viol = scaled_violation(s);
  if (s->have_best && !fpm_opt_better(viol, s->f, s->best_viol, s->best_f, s->ctol)) return;
  s->have_best = 1;
  s->best_viol = viol;
  s->best_f = s->f;
  memcpy(s->best_x, s->x, (size_t)s->n * sizeof *s->x);
  memcpy(s->best_c, s->c, (size_t)s->m * sizeof *s->c);
}

/* Unscaled user values in place → what the driver sees. */
static void scale_in_place(fpm_opt_scaled *s, int with_grad)
{
  const fpm_opt_problem *p = s->p;
  int n = s->n;
  s->f /= p->f_scale;
  s->big = fmax(s->big, fabs(s->f));
  for (int i = 0; with_grad && i < n; i++)
    s->grad[i] *= p->x_scale[i] / p->f_scale;
  for (int j = 0; j < s->m; j++) {
    s->c[j] /= p->c_scale[j];
    s->big = fmax(s->big, fabs(s->c[j]));
    for (int i = 0; with_grad && i < n; i++)
      s->cjac[j * n + i] *= p->x_scale[i] / p->c_scale[j];
  }
}

static int valid_output(const fpm_opt_scaled *s, int with_grad)
{
  return isfinite(s->f) && all_finite(s->c, s->m) &&
    (!with_grad || (all_finite(s->grad, s->n) && all_finite(s->cjac, s->m * s->n)));
}

int fpm_opt_scaled_eval(fpm_opt_scaled *s, const double *u, int need_grad)
{
  const fpm_opt_problem *p = s->p;
  int rc, g = need_grad || s->want_grad;
  if (s->stopped) return FPM_EVAL_STOP;
  if (cache_hit(s, u, g)) return s->last_rc;
  for (int i = 0; i < s->n; i++) /* clip: the rescaled point may round out of the box */
    s->x[i] = fmin(fmax(u[i] * p->x_scale[i], p->lb[i]), p->ub[i]);
  rc = p->eval(s->x, &s->f, g ? s->grad : NULL, s->c, g ? s->cjac : NULL, p->ud);
  s->nevals++;
  memcpy(s->last_u, u, (size_t)s->n * sizeof *u);
  s->have_last = 1;
  s->last_grad = g;
  if (rc == FPM_EVAL_STOP) {
    s->stopped = 1;
    return s->last_rc = FPM_EVAL_STOP;
  }
  /* Any other code, and NaN/Inf output, is a point that could not be
   * evaluated: a NaN handed to an optimizer derails it. */
  if (rc != FPM_EVAL_OK || !valid_output(s, g)) {
    s->nfailed++;
    return s->last_rc = FPM_EVAL_FAILED;
  }
  track_best(s);
  scale_in_place(s, g);
  return s->last_rc = FPM_EVAL_OK;
}

/* ---- the result ----------------------------------------------------------- */

static void take_start(fpm_opt_result *r, const fpm_opt_scaled *s, const fpm_opt_run *run, int k)
{
  double v = 0;
  memcpy(r->x, s->best_x, (size_t)s->n * sizeof *r->x);
  memcpy(r->c, s->best_c, (size_t)s->m * sizeof *r->c);
  r->f = s->best_f;
  for (int j = 0; j < s->m; j++)
    v = fmax(v, s->best_c[j]);
  r->max_violation = v;
  r->feasible = s->best_viol <= s->ctol;
  r->best_start = k;
  memcpy(r->solver_status, run->status, sizeof r->solver_status);
  /* The optimizer's multipliers belong to its final point: kept only when
   * that is the best point (unscaled: λ = μ f_s / c_s, ν = z f_s / x_s). */
  r->have_mult = run->have_mult;
  for (int i = 0; r->have_mult && i < s->n; i++)
    r->have_mult = run->u_final[i] * s->p->x_scale[i] == s->best_x[i] ||
      fabs(run->u_final[i] * s->p->x_scale[i] - s->best_x[i]) <=
        1e-12 * fmax(fabs(s->best_x[i]), s->p->x_scale[i]);
  for (int j = 0; r->have_mult && j < s->m; j++)
    r->mult_c[j] = run->mult_c[j] * s->p->f_scale / s->p->c_scale[j];
  for (int i = 0; r->have_mult && i < s->n; i++) {
    r->mult_lb[i] = run->mult_lb[i] * s->p->f_scale / s->p->x_scale[i];
    r->mult_ub[i] = run->mult_ub[i] * s->p->f_scale / s->p->x_scale[i];
  }
}

/* A local method may stop on a small step while still infeasible (SLSQP
 * does, warm-started just outside a constraint that has moved): then it is
 * started again from its best point, within the start's budget, at most
 * this many times. */
#define FPM_OPT_FEASIBILITY_RESTARTS 2

static fpm_status run_start(fpm_opt_scaled *s, const fpm_opt_settings *st, int k, fpm_opt_run *run,
                            fpm_error *err)
{
  double x[FPM_OPT_MAX_VARS];
  memset(run, 0, sizeof *run);
  fpm_opt_start_point(s->p, st->seed, k, x);
  scaled_start(s, x);
  const fpm_opt_driver *d = driver_of(st->algorithm);
  /* A different seed per start, reproducible from (seed, k). */
  unsigned long seed = (unsigned long)st->seed + (unsigned long)k;
  fpm_status status = d->run(s, st, seed, run, err);
  fpm_opt_settings again = *st;
  int restarts = 0;
  while (status == FPM_OK && d->restartable(st->algorithm) && !run->interrupted && s->have_best &&
         s->best_viol > s->ctol && s->nevals < st->max_evals &&
         restarts < FPM_OPT_FEASIBILITY_RESTARTS) {
    again.max_evals = st->max_evals - s->nevals;
    for (int i = 0; i < s->n; i++)
      s->u0[i] = s->best_x[i] / s->p->x_scale[i];
    status = d->run(s, &again, seed, run, err);
    restarts++;
  }
  if (restarts) {
    size_t len = strlen(run->status);
    snprintf(run->status + len, sizeof run->status - len, " (%d feasibility restart%s)", restarts,
             restarts > 1 ? "s" : "");
  }
  return status;
}

/* Run start k and keep what the selection needs. */
static fpm_status one_start(fpm_opt_scaled *s, const fpm_opt_settings *st, int k,
                            fpm_opt_start *out, fpm_error *err)
{
  fpm_opt_run run;
  fpm_status status = run_start(s, st, k, &run, err);
  memset(out, 0, sizeof *out);
  out->ran = 1;
  out->nevals = s->nevals;
  out->interrupted = run.interrupted;
  memcpy(out->r.solver_status, run.status, sizeof out->r.solver_status);
  if (status == FPM_OK && s->have_best) {
    out->have = 1;
    out->viol = s->best_viol;
    take_start(&out->r, s, &run, k);
  }
  return status;
}

/* The best start in the order of k: feasible first, then the lowest f. */
static fpm_status select_best(const fpm_opt_start *all, int nstarts, double ctol, fpm_opt_result *r,
                              fpm_error *err)
{
  int have = 0;
  double best_viol = 0;
  for (int k = 0; k < nstarts; k++) {
    const fpm_opt_start *a = &all[k];
    if (!a->ran) continue;
    r->nevals += a->nevals;
    r->interrupted |= a->interrupted;
    if (a->have && (!have || fpm_opt_better(a->viol, a->r.f, best_viol, r->f, ctol))) {
      int nevals = r->nevals, interrupted = r->interrupted;
      *r = a->r;
      r->nevals = nevals;
      r->interrupted = interrupted;
      best_viol = a->viol;
      have = 1;
    }
    if (!have) memcpy(r->solver_status, a->r.solver_status, sizeof r->solver_status);
  }
  if (!have)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0,
                         "optimizer: no valid evaluation in %d evaluations (%s)%s", r->nevals,
                         r->solver_status, r->interrupted ? ", interrupted" : "");
  return FPM_OK;
}

static fpm_status run_starts(fpm_opt_scaled *s, const fpm_opt_settings *st,
                             const fpm_opt_scheduler *sch, fpm_opt_result *r, fpm_error *err)
{
  fpm_opt_start *all = calloc((size_t)st->multistart, sizeof *all);
  fpm_status status = FPM_OK;
  if (!all) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: out of memory");
  for (int next = 0;;) {
    int k = sch ? sch->next_start(sch->ud) : next++;
    if (k < 0 || k >= st->multistart) break;
    if (s->p->start) s->p->start(k, s->p->ud);
    if ((status = one_start(s, st, k, &all[k], err))) break;
    /* Alone, an interrupt ends the run; a scheduler decides for itself. */
    if (!sch && all[k].interrupted) break;
  }
  if (sch) sch->combine(all, st->multistart, sch->ud);
  if (status == FPM_OK) status = select_best(all, st->multistart, st->ctol, r, err);
  free(all);
  return status;
}

fpm_status fpm_optimize_scheduled(const fpm_opt_problem *p, const fpm_opt_settings *s,
                                  const fpm_opt_scheduler *sch, fpm_opt_result *r, fpm_error *err)
{
  fpm_opt_scaled *sc;
  fpm_status st;
  int want_grad = 0;
  if (!p || !s || !r)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_optimize: NULL problem, settings or result");
  memset(r, 0, sizeof *r);
  r->best_start = -1;
  r->f = HUGE_VAL;
  if ((st = check_problem(p, err)) || (st = check_settings(p, s, &want_grad, err))) return st;
  /* ~70 kB with the Jacobian buffer: on the heap, not the caller's stack. */
  sc = malloc(sizeof *sc);
  if (!sc) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: out of memory");
  scaled_init(sc, p, s, want_grad);
  st = run_starts(sc, s, sch, r, err);
  free(sc);
  return st;
}

fpm_status fpm_optimize(const fpm_opt_problem *p, const fpm_opt_settings *s, fpm_opt_result *r,
                        fpm_error *err)
{
  return fpm_optimize_scheduled(p, s, NULL, r, err);
}
