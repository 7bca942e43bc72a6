/* test_opt.c — the optimizer layer (flexpm/opt.h) on analytic problems
 * whose optima are known in closed form, independent of the manipulator.
 *
 * For every optimizer configuration (LD_SLSQP, LD_MMA, LD_CCSAQ, LN_COBYLA,
 * LN_BOBYQA (bounds only: constrained problems must be refused), IPOPT,
 * GN_ISRES with a budget, G_MLSL_LDS with LD_SLSQP as local
 * optimizer, LD_SLSQP with 4 starts): Rosenbrock on [-2, 2]², a minimum
 * outside the box (active bound), the NLopt tutorial problem, a
 * 3-variable problem with two active constraints, and the same from an
 * infeasible start.  Then: badly scaled variables, failed evaluations,
 * FPM_EVAL_STOP, invalid arguments, and multistart (determinism and a
 * global minimum found from the wrong basin).
 *
 * Accuracy demanded of x* (relative, per component; no optimum has a
 * zero component):
 *   1e-6  gradient methods (SLSQP, MMA, CCSAQ, Ipopt, MLSL+SLSQP) run
 *         with xtol_rel ≤ 1e-10: they stop once steps are that small,
 *         which near a regular minimum puts x within a few xtol of x*;
 *         BOBYQA too: its quadratic models converge like a Newton method;
 *   1e-4  COBYLA: linear models, so the trust radius, not the gradient,
 *         sets the final accuracy, and curvature costs it digits;
 *   1e-2  ISRES: a stochastic evolution strategy that only stops on its
 *         budget; it locates the minimum, it does not polish it;
 *   1e-4  MMA and CCSAQ with active constraints: they stop when their
 *         conservative step gets small, which happens while x is still
 *         1e-5 to 6e-5 away along the constraints (3-variable problem;
 *         plain NLopt 2.7.1 returns the same points, for any xtol_rel).
 * The measured numbers are printed (evaluations, error).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "flexpm/opt.h"

/* ---- configurations ------------------------------------------------------ */

typedef struct {
  const char *label;
  const char *alg, *local;
  int multistart;
  double rtol;     /* accuracy demanded of x* (see the header) */
  double rtol_con; /* the same with constraints active (see the header) */
  int max_evals;   /* per start */
  double xtol_rel; /* tight problems */
  int constraints; /* the algorithm takes inequality constraints */
} algo_case;

/* Budgets: Rosenbrock's curved valley takes MMA/CCSAQ ~8 700 and COBYLA
 * ~15 000 evaluations to these tolerances; ISRES and MLSL run to theirs. */
static const algo_case CASES[] = {
  {"LD_SLSQP", "LD_SLSQP", "LD_SLSQP", 1, 1e-6, 1e-6, 500, 1e-10, 1},
  {"LD_MMA", "LD_MMA", "LD_SLSQP", 1, 1e-6, 1e-4, 20000, 1e-10, 1},
  {"LD_CCSAQ", "LD_CCSAQ", "LD_SLSQP", 1, 1e-6, 1e-4, 20000, 1e-10, 1},
  {"LN_COBYLA", "LN_COBYLA", "LD_SLSQP", 1, 1e-4, 1e-4, 30000, 1e-8, 1},
  {"LN_BOBYQA", "LN_BOBYQA", "LD_SLSQP", 1, 1e-6, 1e-6, 30000, 1e-10, 0},
  {"IPOPT", "IPOPT", "LD_SLSQP", 1, 1e-6, 1e-6, 500, 1e-10, 1},
  {"GN_ISRES", "GN_ISRES", "LD_SLSQP", 1, 1e-2, 1e-2, 20000, 1e-10, 1},
  {"G_MLSL_LDS+LD_SLSQP", "G_MLSL_LDS", "LD_SLSQP", 1, 1e-6, 1e-6, 1000, 1e-10, 0},
  {"LD_SLSQPx4", "LD_SLSQP", "LD_SLSQP", 4, 1e-6, 1e-6, 500, 1e-10, 1},
};
#define NCASES ((int)(sizeof CASES / sizeof CASES[0]))

static fpm_opt_settings settings_for(const algo_case *ac)
{
  fpm_opt_settings s;
  fpm_opt_settings_default(&s);
  snprintf(s.algorithm, sizeof s.algorithm, "%s", ac->alg);
  snprintf(s.local_algorithm, sizeof s.local_algorithm, "%s", ac->local);
  s.multistart = ac->multistart;
  s.max_evals = ac->max_evals;
  s.xtol_rel = ac->xtol_rel;
  s.ftol_rel = 0; /* stop on the step only: f* = 0 makes ftol_rel meaningless */
  s.seed = 42;
  return s;
}

static fpm_opt_settings settings_named(const char *alg)
{
  for (int k = 0; k < NCASES; k++)
    if (strcmp(CASES[k].label, alg) == 0) return settings_for(&CASES[k]);
  fail_msg("no case %s", alg);
  abort(); /* not reached */
}

/* ---- the probe: counts, records, fails, stops ------------------------------ */

#define MAXREC 4096

typedef struct {
  int calls, failed;
  int with_grad; /* calls that asked for gradients */
  int stop_at;   /* FPM_EVAL_STOP at this call (1-based); 0: never */
  int has_fail;  /* FPM_EVAL_FAILED where x[0] > fail_above */
  double fail_above;
  int nrec, n;
  double xs[MAXREC][4], fs[MAXREC], viol[MAXREC];
  double sx1, sx2; /* badly scaled problem: magnitudes of x1, x2 */
} probe;

static int probe_begin(probe *pr, const double *x, const double *g)
{
  pr->calls++;
  pr->with_grad += g != NULL;
  if (pr->stop_at && pr->calls == pr->stop_at) return FPM_EVAL_STOP;
  if (pr->has_fail && x[0] > pr->fail_above) {
    pr->failed++;
    return FPM_EVAL_FAILED;
  }
  return FPM_EVAL_OK;
}

static int probe_end(probe *pr, int n, int m, const double *x, double f, const double *c)
{
  double v = 0;
  for (int j = 0; j < m; j++)
    v = fmax(v, c[j]);
  if (pr->nrec < MAXREC) {
    memcpy(pr->xs[pr->nrec], x, (size_t)n * sizeof *x);
    pr->fs[pr->nrec] = f;
    pr->viol[pr->nrec] = v;
    pr->nrec++;
  }
  pr->n = n;
  return FPM_EVAL_OK;
}

/* ---- problems --------------------------------------------------------------- */

static void init_problem(fpm_opt_problem *p, int n, int m, fpm_opt_eval_fn eval, probe *pr)
{
  memset(p, 0, sizeof *p);
  p->n = n;
  p->m = m;
  p->eval = eval;
  p->ud = pr;
  p->f_scale = 1;
  for (int i = 0; i < n; i++)
    p->x_scale[i] = 1;
  for (int j = 0; j < m; j++)
    p->c_scale[j] = 1;
}

static int eval_rosenbrock(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  int rc = probe_begin(ud, x, g);
  double a = x[1] - x[0] * x[0], b = 1 - x[0];
  (void)c, (void)cj;
  if (rc) return rc;
  *f = 100 * a * a + b * b;
  if (g) {
    g[0] = -400 * a * x[0] - 2 * b;
    g[1] = 200 * a;
  }
  return probe_end(ud, 2, 0, x, *f, c);
}

static void rosenbrock(fpm_opt_problem *p, probe *pr)
{
  init_problem(p, 2, 0, eval_rosenbrock, pr);
  p->lb[0] = p->lb[1] = -2;
  p->ub[0] = p->ub[1] = 2;
  p->x0[0] = -1.2;
  p->x0[1] = 1;
}

/* min (x - 3)² on [0, 2]: the bound x = 2 is active, f* = 1. */
static int eval_outside(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  int rc = probe_begin(ud, x, g);
  (void)cj;
  if (rc) return rc;
  *f = (x[0] - 3) * (x[0] - 3);
  if (g) g[0] = 2 * (x[0] - 3);
  return probe_end(ud, 1, 0, x, *f, c);
}

/* NLopt tutorial: min √x₂ s.t. x₂ ≥ (a x₁ + b)³, (a, b) = (2, 0), (−1, 1).
 * Both constraints are active at x* = (1/3, 8/27), f* = √(8/27). */
static int eval_tutorial(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  static const double a[2] = {2, -1}, b[2] = {0, 1};
  int rc = probe_begin(ud, x, g);
  if (rc) return rc;
  *f = sqrt(x[1]);
  for (int j = 0; j < 2; j++) {
    double t = a[j] * x[0] + b[j];
    c[j] = t * t * t - x[1];
    if (cj) {
      cj[2 * j] = 3 * a[j] * t * t;
      cj[2 * j + 1] = -1;
    }
  }
  /* ∂√x₂ = 1/(2√x₂) is infinite at the bound x₂ = 0: the layer must
   * treat the Inf as a failed point. */
  if (g) {
    g[0] = 0;
    g[1] = 0.5 / *f;
  }
  return probe_end(ud, 2, 2, x, *f, c);
}

static void tutorial(fpm_opt_problem *p, probe *pr)
{
  init_problem(p, 2, 2, eval_tutorial, pr);
  /* Finite box: GN_ISRES needs one; it contains the tutorial's region. */
  p->lb[0] = -10;
  p->ub[0] = 10;
  p->lb[1] = 0;
  p->ub[1] = 10;
  p->x0[0] = 1.234;
  p->x0[1] = 5.678;
}

/* min x·x s.t. 1 − x₁ − x₂ ≤ 0, 1 − x₂ − x₃ ≤ 0.  KKT: 2x = λ₁(1,1,0) +
 * λ₂(0,1,1); by symmetry λ₁ = λ₂ = λ, x = (λ/2, λ, λ/2), and x₁ + x₂ = 1
 * gives λ = 2/3: x* = (1/3, 2/3, 1/3), f* = 2/3, both constraints active. */
static int eval_three(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  int rc = probe_begin(ud, x, g);
  if (rc) return rc;
  *f = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  c[0] = 1 - x[0] - x[1];
  c[1] = 1 - x[1] - x[2];
  if (g) {
    static const double J[6] = {-1, -1, 0, 0, -1, -1};
    for (int i = 0; i < 3; i++)
      g[i] = 2 * x[i];
    memcpy(cj, J, sizeof J);
  }
  return probe_end(ud, 3, 2, x, *f, c);
}

static void three(fpm_opt_problem *p, probe *pr, double x0)
{
  init_problem(p, 3, 2, eval_three, pr);
  for (int i = 0; i < 3; i++) {
    p->lb[i] = -5;
    p->ub[i] = 5;
    p->x0[i] = x0;
  }
}

/* ---- checks ----------------------------------------------------------------- */

static double rel_err(const double *x, const double *xs, int n)
{
  double e = 0;
  for (int i = 0; i < n; i++)
    e = fmax(e, fabs(x[i] - xs[i]) / fabs(xs[i]));
  return e;
}

static void report(const char *what, const char *label, const fpm_opt_result *r, double err)
{
  printf("  %-22s %-20s nevals %6d  f %.10g  x err %.2e  %s%s\n", what, label, r->nevals, r->f, err,
         r->solver_status, r->feasible ? "" : "  INFEASIBLE");
}

static void solve(const fpm_opt_problem *p, const fpm_opt_settings *s, fpm_opt_result *r)
{
  fpm_error e;
  fpm_status st = fpm_optimize(p, s, r, &e);
  if (st) fail_msg("fpm_optimize: %s", e.msg);
}

/* Run, check x* to rtol and f* to the matching accuracy, the count. */
static void expect_optimum(const char *what, const algo_case *ac, double rtol, fpm_opt_problem *p,
                           probe *pr, const double *xs, double fs)
{
  fpm_opt_settings s = settings_for(ac);
  fpm_opt_result r;
  double err;
  solve(p, &s, &r);
  err = rel_err(r.x, xs, p->n);
  report(what, ac->label, &r, err);
  assert_true(isfinite(r.f));
  assert_int_equal(r.nevals, pr->calls);
  assert_true(r.feasible);
  assert_true(r.max_violation <= s.ctol);
  assert_false(r.interrupted);
  assert_true(err <= rtol);
  /* Gradients exactly when the algorithm uses them (xN_: never). */
  assert_int_equal(pr->with_grad, ac->alg[1] == 'N' ? 0 : pr->calls);
  /* f is stationary at x*: an error δ in x moves it by O(δ) when the
   * minimum is on a constraint, so ask f to the same accuracy. */
  assert_true(fabs(r.f - fs) <= rtol * fmax(fabs(fs), 1) + 1e-12);
}

static void expect_no_constraints(const algo_case *ac, fpm_opt_problem *p)
{
  fpm_opt_settings s = settings_for(ac);
  fpm_opt_result r;
  fpm_error e;
  assert_int_equal(fpm_optimize(p, &s, &r, &e), FPM_ERR_ARG);
  assert_non_null(strstr(e.msg, ac->alg));
  assert_non_null(strstr(e.msg, "bound constraints only"));
  printf("  %-22s %-20s rejected: %s\n", "constrained", ac->label, e.msg);
}

/* ---- 1-3: every configuration ---------------------------------------------- */

static void test_rosenbrock(void **state)
{
  static const double xs[2] = {1, 1};
  probe pr = {0};
  fpm_opt_problem p;
  rosenbrock(&p, &pr);
  expect_optimum("rosenbrock", *state, ((const algo_case *)*state)->rtol, &p, &pr, xs, 0);
}

static void test_bound_active(void **state)
{
  static const double xs[1] = {2};
  probe pr = {0};
  fpm_opt_problem p;
  init_problem(&p, 1, 0, eval_outside, &pr);
  p.lb[0] = 0;
  p.ub[0] = 2;
  p.x0[0] = 0.5;
  expect_optimum("bound active", *state, ((const algo_case *)*state)->rtol, &p, &pr, xs, 1);
}

static void test_tutorial(void **state)
{
  const algo_case *ac = *state;
  const double xs[2] = {1.0 / 3, 8.0 / 27};
  probe pr = {0};
  fpm_opt_problem p;
  tutorial(&p, &pr);
  if (!ac->constraints) {
    expect_no_constraints(ac, &p);
    return;
  }
  expect_optimum("tutorial", ac, ac->rtol_con, &p, &pr, xs, sqrt(8.0 / 27));
}

static void test_three(void **state)
{
  const algo_case *ac = *state;
  const double xs[3] = {1.0 / 3, 2.0 / 3, 1.0 / 3};
  probe pr = {0};
  fpm_opt_problem p;
  three(&p, &pr, 1); /* feasible start */
  if (!ac->constraints) {
    expect_no_constraints(ac, &p);
    return;
  }
  expect_optimum("three, feasible x0", ac, ac->rtol_con, &p, &pr, xs, 2.0 / 3);
}

static void test_infeasible_start(void **state)
{
  const algo_case *ac = *state;
  const double xs[3] = {1.0 / 3, 2.0 / 3, 1.0 / 3};
  probe pr = {0};
  fpm_opt_problem p;
  /* c = (1.4, 1.4): both constraints violated.  (From (-1, -1, -1), NLopt's
   * own LD_MMA stops at f = 10.55 with XTOL_REACHED, the layer or not.) */
  three(&p, &pr, -0.2);
  if (!ac->constraints) return; /* covered by test_three */
  expect_optimum("three, infeasible x0", ac, ac->rtol_con, &p, &pr, xs, 2.0 / 3);
}

/* A fixed variable (lb = ub): Rosenbrock with x₂ = 1 has its minimum at
 * x₁ = 1 and a local one near −0.995, so start at x₁ = 0.5. */
static void test_fixed_variable(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "LD_MMA", "IPOPT", "LN_COBYLA"};
  (void)state;
  for (int k = 0; k < 4; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    const double xs[2] = {1, 1};
    double rtol = strcmp(algs[k], "LN_COBYLA") == 0 ? 1e-4 : 1e-6;
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    rosenbrock(&p, &pr);
    p.lb[1] = p.ub[1] = p.x0[1] = 1;
    p.x0[0] = 0.5;
    solve(&p, &s, &r);
    report("fixed x2", algs[k], &r, rel_err(r.x, xs, 2));
    assert_true(r.x[1] == 1);
    assert_true(rel_err(r.x, xs, 2) <= rtol);
  }
}

/* The tutorial as NLopt states it, x₁ unbounded and x₂ ≥ 0 only (Ipopt
 * gets ±2e19, its "no bound"). */
static void test_unbounded(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "LD_MMA", "IPOPT", "LN_COBYLA"};
  const double xs[2] = {1.0 / 3, 8.0 / 27};
  (void)state;
  for (int k = 0; k < 4; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    double rtol = k == 0 || k == 2 ? 1e-6 : 1e-4;
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    tutorial(&p, &pr);
    p.lb[0] = -HUGE_VAL;
    p.ub[0] = p.ub[1] = HUGE_VAL;
    solve(&p, &s, &r);
    report("tutorial, unbounded", algs[k], &r, rel_err(r.x, xs, 2));
    assert_true(r.feasible);
    assert_true(rel_err(r.x, xs, 2) <= rtol);
  }
}

/* max_evals: NLopt stops on it exactly; Ipopt checks it once per
 * iteration, so it may exceed it by the line search of one iteration. */
static void test_budget(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "IPOPT", "LN_COBYLA", "LD_SLSQPx4"};
  (void)state;
  for (int k = 0; k < 4; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    rosenbrock(&p, &pr);
    s.max_evals = 12;
    solve(&p, &s, &r);
    report("max_evals = 12", algs[k], &r, 0);
    assert_int_equal(r.nevals, pr.calls);
    assert_false(r.interrupted);
    assert_true(isfinite(r.f) && r.f < 24.2); /* better than x0 */
    if (k == 1) {
      assert_true(r.nevals >= 12 && r.nevals <= 20);
      assert_non_null(strstr(r.solver_status, "max_evals reached"));
    } else {
      assert_true(r.nevals <= 12 * s.multistart);
      assert_non_null(strstr(r.solver_status, "MAXEVAL_REACHED"));
    }
  }
}

/* ---- 4: scaling --------------------------------------------------------------- */

/* Rosenbrock in v = (x₁ / sx1, x₂ / sx2): x* = (sx1, sx2). */
static int eval_badly_scaled(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  probe *pr = ud;
  int rc = probe_begin(pr, x, g);
  double v0 = x[0] / pr->sx1, v1 = x[1] / pr->sx2, a = v1 - v0 * v0, b = 1 - v0;
  (void)cj;
  if (rc) return rc;
  *f = 100 * a * a + b * b;
  if (g) {
    g[0] = (-400 * a * v0 - 2 * b) / pr->sx1;
    g[1] = 200 * a / pr->sx2;
  }
  return probe_end(pr, 2, 0, x, *f, c);
}

static void badly_scaled(fpm_opt_problem *p, probe *pr, int with_scales)
{
  init_problem(p, 2, 0, eval_badly_scaled, pr);
  pr->sx1 = 1e-3;
  pr->sx2 = 1e4;
  p->lb[0] = -2 * pr->sx1;
  p->ub[0] = 2 * pr->sx1;
  p->lb[1] = -2 * pr->sx2;
  p->ub[1] = 2 * pr->sx2;
  p->x0[0] = -1.2 * pr->sx1;
  p->x0[1] = pr->sx2;
  if (with_scales) {
    p->x_scale[0] = pr->sx1;
    p->x_scale[1] = pr->sx2;
  }
}

/* With x_scale every configuration reaches x*.  Without it, Ipopt fails:
 * its barrier, bound push and L-BFGS work in absolute units.  NLopt's
 * SLSQP (quasi-Newton, whose BFGS update absorbs the scale), MMA (moving
 * asymptotes placed from the bounds) and COBYLA (steps from the bounds)
 * happen to be invariant on this problem, because the bounds carry the
 * scale; the numbers are printed. */
static void test_scaling(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "LD_MMA", "IPOPT", "LN_COBYLA"};
  (void)state;
  for (int k = 0; k < 4; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    fpm_opt_result with, without;
    const double xs[2] = {1e-3, 1e4};
    double rtol = strcmp(algs[k], "LN_COBYLA") == 0 ? 1e-4 : 1e-6;
    probe pa = {0}, pb = {0};
    fpm_opt_problem p;
    badly_scaled(&p, &pa, 1);
    solve(&p, &s, &with);
    report("scaled: with x_scale", algs[k], &with, rel_err(with.x, xs, 2));
    badly_scaled(&p, &pb, 0);
    solve(&p, &s, &without);
    report("scaled: x_scale = 1", algs[k], &without, rel_err(without.x, xs, 2));
    assert_true(rel_err(with.x, xs, 2) <= rtol);
    if (strcmp(algs[k], "IPOPT") == 0) assert_true(rel_err(without.x, xs, 2) > 1e-2);
  }
}

/* The 3-variable problem with constraints 1e-8 (1 − x₁ − x₂) ≤ 0, …:
 * with c_scale = 1 every point violates them by less than ctol = 1e-6, so
 * the unconstrained minimum x = 0 counts as feasible and wins; c_scale =
 * 1e-8 restores the meaning of ctol. */
static int eval_tiny_constraints(const double *x, double *f, double *g, double *c, double *cj,
                                 void *ud)
{
  int rc = eval_three(x, f, g, c, cj, ud);
  for (int j = 0; rc == FPM_EVAL_OK && j < 2; j++) {
    c[j] *= 1e-8;
    for (int i = 0; g && i < 3; i++)
      cj[3 * j + i] *= 1e-8;
  }
  return rc;
}

static void test_constraint_scale(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "IPOPT", "LN_COBYLA"};
  const double xs[3] = {1.0 / 3, 2.0 / 3, 1.0 / 3};
  (void)state;
  for (int k = 0; k < 3; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    fpm_opt_result with, without;
    double rtol = strcmp(algs[k], "LN_COBYLA") == 0 ? 1e-4 : 1e-6;
    probe pa = {0}, pb = {0};
    fpm_opt_problem p;
    three(&p, &pa, 0); /* the unconstrained minimum, violating both by 1e-8 */
    p.eval = eval_tiny_constraints;
    p.c_scale[0] = p.c_scale[1] = 1e-8;
    solve(&p, &s, &with);
    report("tiny c: with c_scale", algs[k], &with, rel_err(with.x, xs, 3));
    p.ud = &pb;
    p.c_scale[0] = p.c_scale[1] = 1;
    solve(&p, &s, &without);
    report("tiny c: c_scale = 1", algs[k], &without, rel_err(without.x, xs, 3));
    assert_true(rel_err(with.x, xs, 3) <= rtol);
    assert_true(with.feasible && with.max_violation <= 1e-8 * s.ctol);
    assert_true(rel_err(without.x, xs, 3) > 1e-2);
  }
}

/* f = 1e-8 × Rosenbrock: Ipopt's tol is absolute on the KKT error, so
 * without f_scale it accepts x0; f_scale = 1e-8 restores the problem. */
static int eval_tiny_rosenbrock(const double *x, double *f, double *g, double *c, double *cj,
                                void *ud)
{
  int rc = eval_rosenbrock(x, f, g, c, cj, ud);
  if (rc == FPM_EVAL_OK) {
    *f *= 1e-8;
    for (int i = 0; g && i < 2; i++)
      g[i] *= 1e-8;
  }
  return rc;
}

static void test_objective_scale(void **state)
{
  fpm_opt_settings s = settings_named("IPOPT");
  fpm_opt_result with, without;
  const double xs[2] = {1, 1};
  probe pa = {0}, pb = {0};
  fpm_opt_problem p;
  (void)state;
  rosenbrock(&p, &pa);
  p.eval = eval_tiny_rosenbrock;
  p.f_scale = 1e-8;
  solve(&p, &s, &with);
  report("tiny f: with f_scale", "IPOPT", &with, rel_err(with.x, xs, 2));
  p.ud = &pb;
  p.f_scale = 1;
  solve(&p, &s, &without);
  report("tiny f: f_scale = 1", "IPOPT", &without, rel_err(without.x, xs, 2));
  assert_true(rel_err(with.x, xs, 2) <= 1e-6);
  assert_true(rel_err(without.x, xs, 2) > 1e-2);
}

/* ---- 5: failed evaluations ---------------------------------------------------- */

/* (x₁ − 1)² + (x₂ − 2)², not computable for x₁ > 1.5: the optimum (1, 2)
 * is close to the region, and the first steps from (−2, 0) run into it. */
static int eval_holed(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  int rc = probe_begin(ud, x, g);
  (void)cj;
  if (rc) return rc;
  *f = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
  if (g) {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 2);
  }
  return probe_end(ud, 2, 0, x, *f, c);
}

static void test_failed_evaluations(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "IPOPT", "LD_MMA", "LD_CCSAQ", "LN_COBYLA"};
  (void)state;
  for (int k = 0; k < 5; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    const double xs[2] = {1, 2};
    double rtol = strcmp(algs[k], "LN_COBYLA") == 0 ? 1e-4 : 1e-6;
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    init_problem(&p, 2, 0, eval_holed, &pr);
    pr.has_fail = 1;
    pr.fail_above = 1.5;
    p.lb[0] = p.lb[1] = -3;
    p.ub[0] = p.ub[1] = 4;
    p.x0[0] = -2;
    p.x0[1] = 0;
    solve(&p, &s, &r);
    report("failed evaluations", algs[k], &r, rel_err(r.x, xs, 2));
    printf("  %-22s %-20s %d of %d evaluations failed\n", "", algs[k], pr.failed, pr.calls);
    assert_int_equal(r.nevals, pr.calls);
    /* SLSQP and Ipopt run into the region on their way; the CCSA methods
     * (conservative by design) may not. */
    if (k < 2) assert_true(pr.failed > 0);
    assert_true(isfinite(r.f) && isfinite(r.x[0]) && isfinite(r.x[1]));
    assert_true(r.x[0] <= 1.5);
    assert_true(rel_err(r.x, xs, 2) <= rtol);
  }
}

/* Every evaluation fails: FPM_ERR_NUMERIC, no crash, the count. */
static void test_all_failed(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "IPOPT", "LN_COBYLA"};
  (void)state;
  for (int k = 0; k < 3; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    fpm_error e;
    rosenbrock(&p, &pr);
    pr.has_fail = 1;
    pr.fail_above = -1e300;
    assert_int_equal(fpm_optimize(&p, &s, &r, &e), FPM_ERR_NUMERIC);
    assert_int_equal(r.nevals, pr.calls);
    printf("  %-22s %-20s %d evaluations: %s\n", "all failed", algs[k], r.nevals, e.msg);
  }
}

/* ---- 6: FPM_EVAL_STOP ------------------------------------------------------------ */

/* Best of the first k recorded points: feasible first, then lowest f. */
static int best_recorded(const probe *pr, int k, double ctol)
{
  int b = -1;
  for (int i = 0; i < k && i < pr->nrec; i++) {
    int fi = pr->viol[i] <= ctol, fb = b >= 0 && pr->viol[b] <= ctol;
    if (b < 0 || (fi && !fb) || (fi == fb && pr->fs[i] < pr->fs[b])) b = i;
  }
  return b;
}

static void test_stop(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "IPOPT", "LN_COBYLA", "LD_SLSQPx4", "GN_ISRES"};
  (void)state;
  for (int k = 0; k < 5; k++) {
    fpm_opt_settings s = settings_named(algs[k]);
    probe pr = {0};
    fpm_opt_problem p;
    fpm_opt_result r;
    int b;
    rosenbrock(&p, &pr);
    pr.stop_at = 10;
    solve(&p, &s, &r);
    b = best_recorded(&pr, 9, s.ctol);
    report("stop after 10", algs[k], &r, 0);
    assert_int_equal(r.nevals, 10);
    assert_int_equal(pr.calls, 10);
    assert_int_equal(r.interrupted, 1);
    assert_int_equal(r.best_start, 0);
    assert_true(b >= 0);
    assert_true(r.x[0] == pr.xs[b][0] && r.x[1] == pr.xs[b][1]);
    assert_true(r.f == pr.fs[b]);
  }
}

/* Stopped at the very first evaluation: nothing valid, FPM_ERR_NUMERIC. */
static void test_stop_first(void **state)
{
  fpm_opt_settings s = settings_named("IPOPT");
  probe pr = {0};
  fpm_opt_problem p;
  fpm_opt_result r;
  fpm_error e;
  (void)state;
  rosenbrock(&p, &pr);
  pr.stop_at = 1;
  assert_int_equal(fpm_optimize(&p, &s, &r, &e), FPM_ERR_NUMERIC);
  assert_int_equal(r.interrupted, 1);
  assert_int_equal(r.nevals, 1);
}

/* ---- 7: invalid arguments ------------------------------------------------------- */

static void expect_arg_error(const fpm_opt_problem *p, const fpm_opt_settings *s,
                             const char *needle)
{
  fpm_opt_result r;
  fpm_error e;
  memset(&e, 0, sizeof e);
  assert_int_equal(fpm_optimize(p, s, &r, &e), FPM_ERR_ARG);
  assert_int_equal(e.status, FPM_ERR_ARG);
  printf("  bad argument: %s\n", e.msg);
  if (!strstr(e.msg, needle)) fail_msg("message \"%s\" lacks \"%s\"", e.msg, needle);
}

static void test_bad_arguments(void **state)
{
  probe pr = {0};
  fpm_opt_problem p, q;
  fpm_opt_settings s;
  (void)state;
  fpm_opt_settings_default(&s);
  tutorial(&p, &pr);

  strcpy(s.algorithm, "LD_NOPE");
  expect_arg_error(&p, &s, "unknown algorithm \"LD_NOPE\"");
  strcpy(s.algorithm, "GD_STOGO"); /* named by NLopt, not compiled in Debian */
  expect_arg_error(&p, &s, "unknown algorithm \"GD_STOGO\"");
  strcpy(s.algorithm, "LN_BOBYQA");
  expect_arg_error(&p, &s, "LN_BOBYQA handles bound constraints only");
  strcpy(s.algorithm, "G_MLSL_LDS");
  q = p;
  q.m = 0;
  strcpy(s.local_algorithm, "GN_ISRES");
  expect_arg_error(&q, &s, "needs a local NLopt algorithm");
  fpm_opt_settings_default(&s);

  q = p;
  q.n = 0;
  expect_arg_error(&q, &s, "n = 0");
  q = p;
  q.lb[1] = 3;
  q.ub[1] = 2;
  expect_arg_error(&q, &s, "variable 1 has bounds [3, 2]");
  q = p;
  q.x0[0] = 11;
  expect_arg_error(&q, &s, "x0[0] = 11 is outside its bounds [-10, 10]");
  q = p;
  q.x_scale[1] = 0;
  expect_arg_error(&q, &s, "x_scale[1]");
  q = p;
  q.eval = NULL;
  expect_arg_error(&q, &s, "eval is NULL");
  q = p;
  q.m = FPM_OPT_MAX_CONS + 1;
  expect_arg_error(&q, &s, "constraints");

  q = p;
  q.ub[0] = HUGE_VAL;
  s.multistart = 3;
  expect_arg_error(&q, &s, "give finite bounds");
  s.multistart = 1;
  strcpy(s.algorithm, "GN_ISRES");
  expect_arg_error(&q, &s, "needs finite bounds");
  fpm_opt_settings_default(&s);
  s.max_evals = 0;
  expect_arg_error(&p, &s, "max_evals");
  assert_int_equal(pr.calls, 0); /* nothing was evaluated */

  assert_true(fpm_opt_algorithm_known("IPOPT"));
  assert_true(fpm_opt_algorithm_known("LD_SLSQP"));
  assert_false(fpm_opt_algorithm_known("ipopt"));
  assert_false(fpm_opt_algorithm_known(NULL));
}

static void test_defaults(void **state)
{
  fpm_opt_settings s;
  (void)state;
  fpm_opt_settings_default(&s);
  assert_string_equal(s.algorithm, "LD_SLSQP");
  assert_string_equal(s.local_algorithm, "LD_SLSQP");
  assert_true(s.xtol_rel == 1e-6 && s.ftol_rel == 1e-10 && s.ctol == 1e-6);
  assert_int_equal(s.max_evals, 200);
  assert_int_equal(s.multistart, 1);
  assert_int_equal(s.seed, 1);
}

/* ---- 8: multistart ------------------------------------------------------------- */

/* (x² − 1)² + 0.3 x on [−2, 2]: minima near −1 (global) and +1 (local). */
static int eval_two_wells(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  int rc = probe_begin(ud, x, g);
  double t = x[0] * x[0] - 1;
  (void)cj;
  if (rc) return rc;
  *f = t * t + 0.3 * x[0];
  if (g) g[0] = 4 * x[0] * t + 0.3;
  return probe_end(ud, 1, 0, x, *f, c);
}

/* Root of f' = 4x³ − 4x + 0.3 by Newton from x. */
static double well_bottom(double x)
{
  for (int k = 0; k < 50; k++)
    x -= (4 * x * x * x - 4 * x + 0.3) / (12 * x * x - 4);
  return x;
}

static void two_wells(fpm_opt_problem *p, probe *pr)
{
  init_problem(p, 1, 0, eval_two_wells, pr);
  p->lb[0] = -2;
  p->ub[0] = 2;
  p->x0[0] = 1.5; /* the basin of the local minimum */
}

static void test_multistart_global(void **state)
{
  double xg = well_bottom(-1), xl = well_bottom(1);
  fpm_opt_settings s = settings_named("LD_SLSQP");
  fpm_opt_problem p;
  fpm_opt_result r1, r4;
  probe pa = {0}, pb = {0};
  (void)state;
  s.seed = 1;
  two_wells(&p, &pa);
  solve(&p, &s, &r1);
  report("two wells, 1 start", "LD_SLSQP", &r1, fabs(r1.x[0] - xl) / fabs(xl));
  assert_true(fabs(r1.x[0] - xl) <= 1e-6 * fabs(xl)); /* stuck in the local one */
  s.multistart = 4;
  two_wells(&p, &pb);
  solve(&p, &s, &r4);
  report("two wells, 4 starts", "LD_SLSQP", &r4, fabs(r4.x[0] - xg) / fabs(xg));
  printf("  best start %d\n", r4.best_start);
  assert_true(fabs(r4.x[0] - xg) <= 1e-6 * fabs(xg));
  assert_true(r4.best_start > 0);
  assert_int_equal(r4.nevals, pb.calls);
}

static void test_multistart_deterministic(void **state)
{
  fpm_opt_settings s = settings_named("LD_SLSQP");
  fpm_opt_problem p;
  fpm_opt_result ra, rb, rc;
  probe *pa = calloc(3, sizeof *pa), *pb = pa + 1, *pc = pa + 2;
  double x7[3], y7[3], x8[3];
  (void)state;
  assert_non_null(pa);
  s.multistart = 4;
  s.seed = 7;
  two_wells(&p, pa);
  solve(&p, &s, &ra);
  two_wells(&p, pb);
  solve(&p, &s, &rb);
  s.seed = 8;
  two_wells(&p, pc);
  solve(&p, &s, &rc);
  /* Same seed: the same evaluations in the same order, the same result. */
  assert_int_equal(pa->nrec, pb->nrec);
  assert_memory_equal(pa->xs, pb->xs, (size_t)pa->nrec * sizeof pa->xs[0]);
  assert_memory_equal(&ra, &rb, sizeof ra);
  /* The starts themselves, reproducible from (seed, k). */
  for (int k = 1; k < 4; k++) {
    fpm_opt_start_point(&p, 7, k, &x7[k - 1]);
    fpm_opt_start_point(&p, 7, k, &y7[k - 1]);
    fpm_opt_start_point(&p, 8, k, &x8[k - 1]);
    assert_true(x7[k - 1] == y7[k - 1]);
    assert_true(x7[k - 1] != x8[k - 1]);
    assert_true(x7[k - 1] >= -2 && x7[k - 1] <= 2);
  }
  printf("  starts seed 7: %.6f %.6f %.6f; seed 8: %.6f %.6f %.6f\n", x7[0], x7[1], x7[2], x8[0],
         x8[1], x8[2]);
  /* Another seed: other starts, so another sequence of points. */
  assert_true(pc->nrec != pa->nrec ||
              memcmp(pa->xs, pc->xs, (size_t)pa->nrec * sizeof pa->xs[0]) != 0);
  fpm_opt_start_point(&p, 7, 0, x7);
  assert_true(x7[0] == p.x0[0]);
  free(pa);
}

/* ISRES is stochastic: with NLopt seeded from settings.seed it repeats. */
static void test_stochastic_repeatable(void **state)
{
  fpm_opt_settings s = settings_named("GN_ISRES");
  fpm_opt_problem p;
  fpm_opt_result a, b;
  probe pa = {0}, pb = {0};
  (void)state;
  s.max_evals = 2000;
  tutorial(&p, &pa);
  solve(&p, &s, &a);
  tutorial(&p, &pb);
  solve(&p, &s, &b);
  assert_memory_equal(&a, &b, sizeof a);
}

/* The starts shared by threads, each with its own problem (and probe):
 * the result of fpm_optimize, bit for bit, for a deterministic, a
 * derivative-free and a stochastic algorithm (NLopt's generator is per
 * thread and seeded per start), more threads than starts included; every
 * start is announced once, to the thread that runs it. */
typedef struct {
  probe pr;
  int started[8];
} lane_probe;

static void note_start(int k, void *ud)
{
  lane_probe *lp = ud;
  lp->started[k]++;
}

static void test_multistart_threads(void **state)
{
  static const char *algs[] = {"LD_SLSQP", "LN_COBYLA", "GN_ISRES"};
  static const int threads[] = {1, 2, 3, 6};
  (void)state;
  for (size_t a = 0; a < sizeof algs / sizeof algs[0]; a++) {
    fpm_opt_settings s = settings_named(algs[a]);
    fpm_opt_problem p, pl[6];
    const fpm_opt_problem *pp[6];
    fpm_opt_result serial, r;
    probe p0 = {0};
    s.multistart = 5;
    s.max_evals = 300;
    two_wells(&p, &p0);
    solve(&p, &s, &serial);
    assert_int_equal(fpm_opt_reentrant(algs[a]), 1);
    for (size_t t = 0; t < sizeof threads / sizeof threads[0]; t++) {
      lane_probe *lp = calloc(6, sizeof *lp);
      fpm_error err;
      int calls = 0;
      assert_non_null(lp);
      for (int i = 0; i < threads[t]; i++) {
        two_wells(&pl[i], &lp[i].pr);
        pl[i].start = note_start;
        pl[i].ud = &lp[i];
        pp[i] = &pl[i];
      }
      assert_int_equal(fpm_optimize_threads(pp, threads[t], &s, NULL, NULL, &r, &err), FPM_OK);
      assert_memory_equal(&r, &serial, sizeof r);
      for (int k = 0; k < s.multistart; k++) {
        int n = 0;
        for (int i = 0; i < threads[t]; i++)
          n += lp[i].started[k];
        assert_int_equal(n, 1);
      }
      for (int i = 0; i < threads[t]; i++)
        calls += lp[i].pr.calls;
      assert_int_equal(calls, serial.nevals);
      printf("  %s, 5 starts on %d thread(s): the serial result, %d evaluations\n", algs[a],
             threads[t], calls);
      free(lp);
    }
  }
  /* Ipopt's starts stay on the calling thread. */
  assert_int_equal(fpm_opt_reentrant("IPOPT"), 0);
  assert_int_equal(fpm_opt_reentrant("no such algorithm"), 0);
}

/* An outer scheduler (as the ranks' under mpirun): it hands out the
 * starts in its order, and its combine fills the slots another process
 * ran. */
typedef struct {
  const int *order;
  int n, next, combines;
  fpm_opt_start *theirs; /* the other process's slots (NULL: none), or where
                            a capture puts them */
} outer_probe;

static int outer_next(void *ud)
{
  outer_probe *o = ud;
  return o->next < o->n ? o->order[o->next++] : -1;
}

static void outer_combine(fpm_opt_start *all, int nstarts, void *ud)
{
  outer_probe *o = ud;
  o->combines++;
  for (int k = 0; o->theirs && k < nstarts; k++)
    if (o->theirs[k].ran) all[k] = o->theirs[k];
}

static void outer_capture(fpm_opt_start *all, int nstarts, void *ud)
{
  outer_probe *o = ud;
  memcpy(o->theirs, all, (size_t)nstarts * sizeof *all);
}

/* Threads under an outer scheduler: 3 threads run starts 4, 0 and 2 (in
 * that order of hand-out) while "another process" ran 1 and 3 on one
 * thread; the combined result is fpm_optimize's, bit for bit, each of
 * this process's starts ran once, and the outer combine is called once. */
static void test_multistart_threads_outer(void **state)
{
  static const int mine[] = {4, 0, 2}, other[] = {1, 3};
  fpm_opt_settings s = settings_named("LD_SLSQP");
  fpm_opt_problem p, pl[3];
  const fpm_opt_problem *pp[3] = {&pl[0], &pl[1], &pl[2]};
  fpm_opt_result serial, r, rother;
  fpm_error err;
  probe p0 = {0};
  lane_probe *lp = calloc(3, sizeof *lp);
  fpm_opt_start *theirs = calloc(5, sizeof *theirs);
  (void)state;
  assert_non_null(lp);
  assert_non_null(theirs);
  s.multistart = 5;
  s.max_evals = 300;
  two_wells(&p, &p0);
  solve(&p, &s, &serial);
  outer_probe o2 = {other, 2, 0, 0, theirs};
  fpm_opt_scheduler sch2 = {outer_next, outer_capture, &o2};
  fpm_optimize_scheduled(&p, &s, &sch2, &rother, &err); /* (its own best is not the point) */
  for (int i = 0; i < 3; i++) {
    two_wells(&pl[i], &lp[i].pr);
    pl[i].start = note_start;
    pl[i].ud = &lp[i];
  }
  outer_probe o = {mine, 3, 0, 0, theirs};
  fpm_opt_scheduler outer = {outer_next, outer_combine, &o};
  assert_int_equal(fpm_optimize_threads_scheduled(pp, 3, &s, &outer, NULL, NULL, &r, &err), FPM_OK);
  assert_memory_equal(&r, &serial, sizeof r);
  assert_int_equal(o.combines, 1);
  for (int k = 0; k < 5; k++) {
    int n = lp[0].started[k] + lp[1].started[k] + lp[2].started[k];
    assert_int_equal(n, k == 1 || k == 3 ? 0 : 1);
  }
  printf("  starts 4, 0, 2 on 3 threads and 1, 3 elsewhere: the serial result\n");
  free(theirs);
  free(lp);
}

static void count_idle(void *ud)
{
  (*(int *)ud)++;
}

/* two_wells, 0.2 ms a call: the calling thread leaves starts for a helper. */
static int eval_slow_wells(const double *x, double *f, double *g, double *c, double *cj, void *ud)
{
  struct timespec ts = {0, 200000};
  nanosleep(&ts, NULL);
  return eval_two_wells(x, f, g, c, cj, ud);
}

/* A stop on a helper's thread ends its evaluations (no call after it) and
 * the result says interrupted; the other thread's starts still count.  The
 * calling thread's idle work runs at most once. */
static void test_multistart_threads_stop(void **state)
{
  fpm_opt_settings s = settings_named("LD_SLSQP");
  fpm_opt_problem pl[2];
  const fpm_opt_problem *pp[2] = {&pl[0], &pl[1]};
  fpm_opt_result r;
  fpm_error err;
  probe *pr = calloc(2, sizeof *pr);
  int idle = 0;
  (void)state;
  assert_non_null(pr);
  s.multistart = 40;
  for (int i = 0; i < 2; i++)
    two_wells(&pl[i], &pr[i]);
  pl[0].eval = eval_slow_wells;
  pr[1].stop_at = 2;
  fpm_status st = fpm_optimize_threads(pp, 2, &s, count_idle, &idle, &r, &err);
  printf("  stop on the helper: calls %d / %d, interrupted %d, idle %d\n", pr[0].calls, pr[1].calls,
         r.interrupted, idle);
  assert_int_equal(st, FPM_OK);
  assert_int_equal(pr[1].calls, 2);
  assert_int_equal(r.interrupted, 1);
  assert_true(pr[0].calls < 100); /* 40 starts take about 660 without the stop */
  assert_true(idle <= 1);
  free(pr);
}

/* ---- main ------------------------------------------------------------------------- */

typedef struct {
  const char *name;
  CMUnitTestFunction fn;
} per_case;

/* ---- post-optimality (kkt.c) ------------------------------------------- */

/* min (x−2)² + (y−1)²  s.t.  x + y ≤ b,  y ≥ 0,  b = 1: the optimum is
 * x = 1, y = 0 with ∇f = (−2, −2), so λ = 2 for the constraint and ν⁻ = 0
 * for the bound (y = 0 only touches it).  f*(b) = (b − 2)² + 1 near b = 1
 * (y stays at its bound), so ∂f_opt/∂b = 2 (b − 2) = −2 = −λ.  With
 * scales the multipliers in the user's units must not change. */
static void test_kkt(void **state)
{
  (void)state;
  fpm_opt_problem p;
  memset(&p, 0, sizeof p);
  p.n = 2;
  p.m = 1;
  p.lb[0] = -10;
  p.ub[0] = 10;
  p.lb[1] = 0;
  p.ub[1] = 10;
  const double xs[2][2] = {{1, 1}, {0.3, 7}}, fs[2] = {1, 5}, cs[2] = {1, 0.01};
  for (int sc = 0; sc < 2; sc++) {
    p.x_scale[0] = xs[sc][0];
    p.x_scale[1] = xs[sc][1];
    p.f_scale = fs[sc];
    p.c_scale[0] = cs[sc];
    fpm_opt_result r;
    memset(&r, 0, sizeof r);
    r.x[0] = 1;
    r.x[1] = 0;
    r.c[0] = 0;
    const double grad[2] = {-2, -2}, cjac[2] = {1, 1};
    fpm_opt_kkt k;
    fpm_error e;
    assert_int_equal(fpm_opt_kkt_solve(&p, &r, grad, cjac, 1e-3, &k, &e), FPM_OK);
    assert_true(k.active_c[0] && k.active_lb[1] && !k.active_lb[0] && !k.active_ub[0]);
    assert_true(fabs(k.mult_c[0] - 2.0) < 1e-12);
    assert_true(fabs(k.mult_lb[1]) < 1e-12);
    assert_true(k.residual < 1e-12);
    /* Relaxing b by δ keeps y at its bound and moves x by δ: exact. */
    double dc[1] = {-1.0}, zero[2] = {0, 0}, dx[2];
    assert_int_equal(fpm_opt_kkt_step(&p, &k, cjac, dc, zero, zero, dx), 1);
    assert_true(fabs(dx[0] - 1.0) < 1e-12 && fabs(dx[1]) < 1e-12);
    /* Ipopt's own multipliers are taken as they come. */
    r.have_mult = 1;
    r.mult_c[0] = 2.5;
    assert_int_equal(fpm_opt_kkt_solve(&p, &r, grad, cjac, 1e-3, &k, &e), FPM_OK);
    assert_true(k.from_solver && fabs(k.mult_c[0] - 2.5) < 1e-12 && k.residual > 0.1);
  }
  /* An upper bound: min (x − 2)², x ≤ 1: ν⁺ = 2, ∂f_opt/∂ub = −2. */
  fpm_opt_problem q;
  memset(&q, 0, sizeof q);
  q.n = 1;
  q.lb[0] = -5;
  q.ub[0] = 1;
  q.x_scale[0] = 0.5;
  q.f_scale = 3;
  fpm_opt_result r1;
  memset(&r1, 0, sizeof r1);
  r1.x[0] = 1;
  const double g1[1] = {-2};
  fpm_opt_kkt k1;
  fpm_error e1;
  assert_int_equal(fpm_opt_kkt_solve(&q, &r1, g1, NULL, 1e-3, &k1, &e1), FPM_OK);
  assert_true(k1.active_ub[0] && fabs(k1.mult_ub[0] - 2.0) < 1e-12 && k1.residual < 1e-12);
}

int main(void)
{
  static const per_case per[] = {
    {"rosenbrock", test_rosenbrock},
    {"bound_active", test_bound_active},
    {"tutorial", test_tutorial},
    {"three", test_three},
    {"infeasible_start", test_infeasible_start},
  };
  static const struct CMUnitTest single[] = {
    cmocka_unit_test(test_fixed_variable),
    cmocka_unit_test(test_multistart_threads),
    cmocka_unit_test(test_multistart_threads_stop),
    cmocka_unit_test(test_multistart_threads_outer),
    cmocka_unit_test(test_kkt),
    cmocka_unit_test(test_unbounded),
    cmocka_unit_test(test_budget),
    cmocka_unit_test(test_scaling),
    cmocka_unit_test(test_constraint_scale),
    cmocka_unit_test(test_objective_scale),
    cmocka_unit_test(test_failed_evaluations),
    cmocka_unit_test(test_all_failed),
    cmocka_unit_test(test_stop),
    cmocka_unit_test(test_stop_first),
    cmocka_unit_test(test_bad_arguments),
    cmocka_unit_test(test_defaults),
    cmocka_unit_test(test_multistart_global),
    cmocka_unit_test(test_multistart_deterministic),
    cmocka_unit_test(test_stochastic_repeatable),
  };
  enum { NPER = sizeof per / sizeof per[0], NSINGLE = sizeof single / sizeof single[0] };
  static char names[NPER * NCASES][64];
  static struct CMUnitTest tests[NPER * NCASES + NSINGLE];
  int nt = 0;
  for (int i = 0; i < (int)NPER; i++)
    for (int k = 0; k < NCASES; k++, nt++) {
      snprintf(names[nt], sizeof names[nt], "%s/%s", per[i].name, CASES[k].label);
      tests[nt] = (struct CMUnitTest){names[nt], per[i].fn, NULL, NULL, (void *)&CASES[k]};
    }
  for (int i = 0; i < (int)NSINGLE; i++)
    tests[nt++] = single[i];
  return _cmocka_run_group_tests("opt", tests, (size_t)nt, NULL, NULL);
}
