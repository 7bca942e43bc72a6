/* threads.c — the starts of a multistart run on the threads of one process
 * (fpm_optimize_threads, flexpm/opt.h).
 *
 * Each start is a pure function of (problem, settings, k): a start's point
 * draws from (seed, k) alone and the driver is seeded per start
 * (optimize.c).  So the calling thread and its helpers may each run
 * fpm_optimize_scheduled on their own copy of the problem, taking the next
 * start not yet taken from one counter; each thread keeps the slots of
 * the starts it ran, and the calling thread's combine fills its own with
 * the helpers' before the best start is chosen in the order of k.  The
 * result is the one-thread run's, whichever thread ran which start.  A
 * stop from any thread's evaluation stops every thread and hands out no
 * more starts, as a stop ends a run on one thread.  This is the scheduler
 * that run_mpi.c implements over MPI ranks; under it (an outer scheduler,
 * fpm_optimize_threads_scheduled) the threads take their starts from it,
 * one call at a time, and the calling thread hands the slots of all of
 * them to its combine.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "opt_impl.h"

typedef struct pool pool;

/* One thread's share: its problem, its result, the slots it ran. */
typedef struct {
  pool *P;
  const fpm_opt_problem *user; /* the caller's problem for this thread */
  fpm_opt_problem p;           /* that, its evaluations through lane_eval */
  fpm_opt_start *slots;        /* nstarts, filled by its combine */
  fpm_opt_result r;
  fpm_error err;
  fpm_status status;
  pthread_t tid;
  int started, joined;
} lane;

struct pool {
  const fpm_opt_settings *s;
  atomic_int next;    /* the next start not yet taken */
  atomic_int running; /* helpers not yet done */
  atomic_int stopped; /* an evaluation said FPM_EVAL_STOP: stop every thread */
  int nlanes;
  lane lanes[FPM_MAX_THREADS];
  void (*idle)(void *);
  void *idle_ud;
  const fpm_opt_scheduler *outer; /* the starts of all processes, or NULL */
  pthread_mutex_t mu;             /* one call to outer at a time */
};

/* The caller's evaluation; a stop on one thread stops them all, as a stop
 * ends a run on one thread. */
static int lane_eval(const double *x, double *f, double *grad, double *c, double *cjac, void *ud)
{
  lane *L = ud;
  if (atomic_load(&L->P->stopped)) return FPM_EVAL_STOP;
  int rc = L->user->eval(x, f, grad, c, cjac, L->user->ud);
  if (rc == FPM_EVAL_STOP) atomic_store(&L->P->stopped, 1);
  return rc;
}

static void lane_start(int k, void *ud)
{
  lane *L = ud;
  if (L->user->start) L->user->start(k, L->user->ud);
}

static int next_start(void *ud)
{
  lane *L = ud;
  pool *P = L->P;
  if (atomic_load(&P->stopped)) return -1;
  if (P->outer) {
    pthread_mutex_lock(&P->mu);
    int k = P->outer->next_start(P->outer->ud);
    pthread_mutex_unlock(&P->mu);
    return k;
  }
  int k = atomic_fetch_add(&P->next, 1);
  return k < P->s->multistart ? k : -1;
}

/* A helper's combine: keep what it ran for the calling thread. */
static void keep_slots(fpm_opt_start *all, int nstarts, void *ud)
{
  lane *L = ud;
  memcpy(L->slots, all, (size_t)nstarts * sizeof *all);
}

static void *helper(void *arg)
{
  lane *L = arg;
  fpm_opt_scheduler sch = {next_start, keep_slots, L};
  L->status = fpm_optimize_scheduled(&L->p, L->P->s, &sch, &L->r, &L->err);
  atomic_fetch_sub(&L->P->running, 1);
  return NULL;
}

static void join_helpers(pool *P)
{
  for (int i = 1; i < P->nlanes; i++)
    if (P->lanes[i].started && !P->lanes[i].joined) {
      pthread_join(P->lanes[i].tid, NULL);
      P->lanes[i].joined = 1;
    }
}

/* The calling thread's combine: the idle work, then the helpers' slots. */
static void gather(fpm_opt_start *all, int nstarts, void *ud)
{
  lane *L = ud;
  pool *P = L->P;
  if (P->idle && atomic_load(&P->running) > 0) P->idle(P->idle_ud);
  join_helpers(P);
  for (int i = 1; i < P->nlanes; i++)
    for (int k = 0; k < nstarts; k++)
      if (P->lanes[i].started && P->lanes[i].slots[k].ran) all[k] = P->lanes[i].slots[k];
  if (P->outer && P->outer->combine) P->outer->combine(all, nstarts, P->outer->ud);
}

/* Start the helpers (signals stay with the calling thread); the pool
 * shrinks to those that started. */
static void start_helpers(pool *P)
{
  for (int i = 1; i < P->nlanes; i++) {
    lane *L = &P->lanes[i];
    L->slots = calloc((size_t)P->s->multistart, sizeof *L->slots);
    atomic_fetch_add(&P->running, 1);
    L->started = L->slots && fpm_thread_start(&L->tid, helper, L) == 0;
    if (!L->started) {
      atomic_fetch_sub(&P->running, 1);
      free(L->slots);
      L->slots = NULL;
      break;
    }
  }
}

/* A helper's failure other than "no valid point among its starts" (which
 * the combined result judges). */
static fpm_status helper_status(const pool *P, fpm_error *err)
{
  for (int i = 1; i < P->nlanes; i++) {
    const lane *L = &P->lanes[i];
    if (L->started && L->status != FPM_OK && L->status != FPM_ERR_NUMERIC) {
      *err = L->err;
      return L->status;
    }
  }
  return FPM_OK;
}

fpm_status fpm_optimize_threads(const fpm_opt_problem *const *p, int nthreads,
                                const fpm_opt_settings *s, void (*idle)(void *), void *idle_ud,
                                fpm_opt_result *r, fpm_error *err)
{
  return fpm_optimize_threads_scheduled(p, nthreads, s, NULL, idle, idle_ud, r, err);
}

fpm_status fpm_optimize_threads_scheduled(const fpm_opt_problem *const *p, int nthreads,
                                          const fpm_opt_settings *s, const fpm_opt_scheduler *outer,
                                          void (*idle)(void *), void *idle_ud, fpm_opt_result *r,
                                          fpm_error *err)
{
  if (!p || !p[0] || !s || nthreads <= 1 || s->multistart <= 1 || !fpm_opt_reentrant(s->algorithm))
    return fpm_optimize_scheduled(p ? p[0] : NULL, s, outer, r, err); /* (outer NULL: all here) */
  pool *P = calloc(1, sizeof *P);
  if (!P) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "optimizer: out of memory");
  P->s = s;
  P->outer = outer;
  pthread_mutex_init(&P->mu, NULL);
  P->nlanes = nthreads < FPM_MAX_THREADS ? nthreads : FPM_MAX_THREADS;
  P->idle = idle;
  P->idle_ud = idle_ud;
  atomic_init(&P->next, 0);
  atomic_init(&P->running, 0);
  atomic_init(&P->stopped, 0);
  for (int i = 0; i < P->nlanes; i++) {
    lane *L = &P->lanes[i];
    L->P = P;
    L->user = p[i];
    L->p = *p[i];
    L->p.eval = lane_eval;
    L->p.start = lane_start;
    L->p.ud = L;
  }
  start_helpers(P);
  fpm_opt_scheduler sch = {next_start, gather, &P->lanes[0]};
  fpm_status st = fpm_optimize_scheduled(&P->lanes[0].p, s, &sch, r, err);
  join_helpers(P); /* (if the calling thread stopped before its combine) */
  fpm_error herr;
  fpm_status hs = helper_status(P, &herr);
  if (hs != FPM_OK && (st == FPM_OK || st == FPM_ERR_NUMERIC)) {
    st = hs;
    if (err) *err = herr;
  }
  for (int i = 1; i < P->nlanes; i++)
    free(P->lanes[i].slots);
  pthread_mutex_destroy(&P->mu);
  free(P);
  return st;
}
