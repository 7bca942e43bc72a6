/* flexpm/opt.h — the optimizer layer: a problem is n variables with
 * bounds, an objective f(x) with gradient, and m inequality constraints
 * c_j(x) ≤ 0 with their Jacobian.  One call runs NLopt or Ipopt on it
 * (each driver in its own file, src/opt/), in scaled variables so that
 * tolerances mean the same across problems.  Nothing here knows about the
 * manipulator: src/study/ builds flexpm's design problems on this.
 */
#ifndef FLEXPM_OPT_H
#define FLEXPM_OPT_H

#include "flexpm/cpus.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FPM_OPT_MAX_VARS 32
#define FPM_OPT_MAX_CONS 1024 /* a robust study: every constraint in every case */

/* Result of one evaluation. */
enum {
  FPM_EVAL_OK = 0,     /* f, c (and the gradients asked for) are valid */
  FPM_EVAL_FAILED = 1, /* the point could not be evaluated (e.g. the simulation
                           failed): the driver rejects or penalizes it */
  FPM_EVAL_STOP = -1   /* stop the optimization now (interrupt) */
};

/* Evaluate at x (unscaled, n): f, c (m) and, when grad != NULL, ∇f (n)
 * and ∂c/∂x (m × n, row-major).  Returns an FPM_EVAL_* code. */
typedef int (*fpm_opt_eval_fn)(const double *x, double *f, double *grad, double *c, double *cjac,
                               void *ud);

typedef struct {
  int n, m;
  double lb[FPM_OPT_MAX_VARS], ub[FPM_OPT_MAX_VARS];
  double x0[FPM_OPT_MAX_VARS];
  double x_scale[FPM_OPT_MAX_VARS]; /* typical magnitude of each variable (> 0) */
  double f_scale;                   /* typical magnitude of f (> 0) */
  double c_scale[FPM_OPT_MAX_CONS]; /* typical magnitude of each constraint (> 0) */
  fpm_opt_eval_fn eval;
  void *ud;
  /* Called with ud before the first evaluation of start k, on the thread
   * that runs it, or NULL (fpm_optimize_threads: which start an
   * evaluation belongs to). */
  void (*start)(int k, void *ud);
} fpm_opt_problem;

typedef struct {
  char algorithm[32];       /* NLopt name ("LD_SLSQP", "LD_MMA", "LD_CCSAQ", "LN_COBYLA",
                           "LN_BOBYQA", "GN_ISRES", "G_MLSL_LDS", …) or "IPOPT" */
  char local_algorithm[32]; /* for G_MLSL*: the local optimizer (default "LD_SLSQP") */
  double xtol_rel;          /* relative tolerance on the (scaled) variables */
  double ftol_rel;          /* relative tolerance on f */
  double ctol;              /* constraint violation accepted, in scaled units */
  int max_evals;            /* per start */
  int multistart;           /* number of starts (≥ 1); starts after the first are
                           drawn uniformly in the bounds from the seed */
  unsigned seed;
} fpm_opt_settings;

void fpm_opt_settings_default(fpm_opt_settings *s);

typedef struct {
  double x[FPM_OPT_MAX_VARS];
  double f;
  double c[FPM_OPT_MAX_CONS];
  double max_violation;   /* max_j max(c_j, 0) in unscaled units */
  int feasible;           /* max violation ≤ ctol (scaled) */
  int nevals;             /* evaluations, all starts */
  int best_start;         /* 0-based start that gave x */
  int interrupted;        /* stopped by FPM_EVAL_STOP */
  char solver_status[96]; /* the optimizer's own status of the best start */
  /* The optimizer's own Lagrange multipliers at x, when it has them
   * (Ipopt) and x is its final point; unscaled, ≥ 0, with
   * ∇f + Σ_j mult_c_j ∇c_j + mult_ub − mult_lb = 0 at the optimum. */
  int have_mult;
  double mult_c[FPM_OPT_MAX_CONS], mult_lb[FPM_OPT_MAX_VARS], mult_ub[FPM_OPT_MAX_VARS];
} fpm_opt_result;

/* Run the optimizer named in s on p.  FPM_ERR_ARG for an unknown algorithm
 * or one that cannot handle the problem (say LN_BOBYQA with constraints),
 * FPM_ERR_NUMERIC when no start produced a valid point. */
fpm_status fpm_optimize(const fpm_opt_problem *p, const fpm_opt_settings *s, fpm_opt_result *r,
                        fpm_error *err);

/* ---- multistart across processes --------------------------------------- */

/* One start of a multistart run. */
typedef struct {
  int ran;     /* run (by this process or another) */
  int have;    /* produced a valid point */
  double viol; /* scaled violation of its best point */
  int nevals;
  int interrupted;
  fpm_opt_result r; /* its best point (x, f, c, violation, feasible, status) */
} fpm_opt_start;

/* Which starts this process runs, and how the starts of all processes come
 * together (flexpm's MPI runs of `optimize`).  Starts are independent and
 * each is a pure function of (problem, settings, k), so picking the best
 * over all starts in the order of k gives the serial result. */
typedef struct {
  int (*next_start)(void *ud);                                /* −1: none left here */
  void (*combine)(fpm_opt_start *all, int nstarts, void *ud); /* fill others' slots */
  void *ud;
} fpm_opt_scheduler;

/* fpm_optimize with the starts scheduled by sch (NULL: all here, in order,
 * stopping after an interrupted one).  r is the best over the slots that
 * combine left filled. */
fpm_status fpm_optimize_scheduled(const fpm_opt_problem *p, const fpm_opt_settings *s,
                                  const fpm_opt_scheduler *sch, fpm_opt_result *r, fpm_error *err);

/* ---- multistart on the threads of one process --------------------------- */

/* 1 if two starts of the algorithm may run at once on two threads, each
 * with its own problem: NLopt's (its generator's state is per thread), not
 * Ipopt's. */
int fpm_opt_reentrant(const char *algorithm);

/* fpm_optimize with the starts shared by the calling thread, evaluating
 * p[0], and nthreads − 1 (≤ FPM_MAX_THREADS − 1) helper threads, helper
 * i evaluating p[i]: the same problem but for eval, ud and start, so that
 * each thread has its own evaluator.  Each thread takes the next start not
 * yet taken; the result is fpm_optimize's (the best start in the order of
 * k).  idle(idle_ud), if not NULL, is called once on the calling thread
 * when its starts are done and a helper's are not.  FPM_EVAL_STOP from
 * any thread stops them all (no further evaluation, no further start).
 * The helpers block every signal.  With nthreads ≤ 1, an algorithm that is not reentrant or
 * a helper that cannot be started, the starts run on the calling thread. */
fpm_status fpm_optimize_threads(const fpm_opt_problem *const *p, int nthreads,
                                const fpm_opt_settings *s, void (*idle)(void *), void *idle_ud,
                                fpm_opt_result *r, fpm_error *err);
/* The same with the starts taken from outer (one call to its next_start
 * at a time, from any of the threads), and the slots of all the threads
 * handed to its combine on the calling thread: the threads of one MPI rank
 * whose starts rank 0 hands out.  outer NULL: fpm_optimize_threads. */
fpm_status fpm_optimize_threads_scheduled(const fpm_opt_problem *const *p, int nthreads,
                                          const fpm_opt_settings *s, const fpm_opt_scheduler *outer,
                                          void (*idle)(void *), void *idle_ud, fpm_opt_result *r,
                                          fpm_error *err);

/* The one rule of feasibility, which every stage that ranks points uses:
 * the largest scaled violation max(0, max_j c_j / c_scale_j) of the
 * unscaled constraints c (m of p), and whether a point (viol_a, f_a) is
 * better than (viol_b, f_b): feasible (viol ≤ ctol) first, then the lower
 * f; of two infeasible points the smaller violation (then the lower f). */
double fpm_opt_violation(const fpm_opt_problem *p, const double *c);
int fpm_opt_better(double viol_a, double f_a, double viol_b, double f_b, double ctol);

/* ---- post-optimality: what each active limit costs (kkt.c) ------------- */

/* The multipliers of an optimum r of p: the optimizer's own when r has
 * them, else the non-negative least-squares solution of the KKT
 * conditions with the exact gradients GRAD (n) and CJAC (m × n) at r->x.
 * A constraint is active when |c_j| / c_scale_j ≤ TOL, a bound when x is
 * within 1e-6 of its range from it.  residual = ‖∇F + Σ μ ∇C + ν‖ / ‖∇F‖
 * in scaled units: small when the conditions hold (a KKT point), not small
 * when the optimizer stopped short of one. */
typedef struct {
  int nactive;
  int active_c[FPM_OPT_MAX_CONS], active_lb[FPM_OPT_MAX_VARS], active_ub[FPM_OPT_MAX_VARS];
  double mult_c[FPM_OPT_MAX_CONS], mult_lb[FPM_OPT_MAX_VARS], mult_ub[FPM_OPT_MAX_VARS];
  double residual;
  int from_solver; /* the optimizer's own multipliers (Ipopt) */
} fpm_opt_kkt;

fpm_status fpm_opt_kkt_solve(const fpm_opt_problem *p, const fpm_opt_result *r, const double *grad,
                             const double *cjac, double tol, fpm_opt_kkt *k, fpm_error *err);

/* The first-order move dx (n) of the optimum when its limits move: the
 * active constraints stay active (∇c_j · dx = −dc_j, dc_j the change of
 * c_j at fixed x) and the active bounds move by dub_i / dlb_i.  Returns 1
 * when that fixes dx (as many independent active limits as variables),
 * 0 when it leaves directions free and dx is the least-norm (in scaled
 * variables) estimate that ignores the curvature. */
int fpm_opt_kkt_step(const fpm_opt_problem *p, const fpm_opt_kkt *k, const double *cjac,
                     const double *dc, const double *dub, const double *dlb, double *dx);

/* 1 if name is an algorithm fpm_optimize accepts. */
int fpm_opt_algorithm_known(const char *name);

/* Start k of fpm_optimize for this seed, into x (n): x0 for k = 0, else
 * uniform in [lb, ub] (finite bounds needed), a pure function of (seed, k),
 * so that result.best_start can be reproduced. */
void fpm_opt_start_point(const fpm_opt_problem *p, unsigned seed, int k, double *x);

#ifdef __cplusplus
}
#endif
#endif
