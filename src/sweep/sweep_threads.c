/* sweep_threads.c — a serial sweep's units of work on the threads of one
 * process (sweep_point.h).
 *
 * The units are those of a run on one rank (fpm_sweep_plan_make with 1
 * rank: a chained axis stays one unit unless sweep.segments cuts it), so
 * the threads never change what is computed: the rows are placed by point
 * index and sweep.csv and sweep.json are the one-thread run's, byte for
 * byte.  Each thread evaluates its units into rows of its own (the warm
 * start of a point is the previous point of its unit), and hands each
 * finished row to fpm_sweep_take_row under the lock, which also guards the
 * plan's hand-out and the cost model; sweep.db records the rows as they
 * come.  Every thread counts one CPU, so that a point's simulations make
 * their samples on their own thread and its study starts no threads:
 * as many threads as CPUs, as under mpirun with a core a rank.
 */
#include <pthread.h>
#include <stdlib.h>

#include "flexpm/cpus.h"
#include "sweep_impl.h"
#include "sweep_point.h"

typedef struct {
  fpm_sweep_ctx *x;
  pthread_mutex_t mu;
} pool;

typedef struct {
  pool *P;
  fpm_sweep_row *rows; /* its own: every point, those of its units filled */
  pthread_t tid;
  int started;
} worker;

int fpm_sweep_threads_wanted(const fpm_sweep_ctx *x)
{
  return x->o->ranks > 1 ? 1 : fpm_cpus_threads(x->plan.nunits);
}

static void take(fpm_sweep_row *row, void *ud)
{
  worker *w = ud;
  pthread_mutex_lock(&w->P->mu);
  fpm_sweep_take_row(w->P->x, row, 1);
  pthread_mutex_unlock(&w->P->mu);
}

/* The next unit, or −1 when none is left, the sweep is interrupted or
 * sweep.db failed. */
static int next_unit(pool *P)
{
  fpm_sweep_ctx *x = P->x;
  pthread_mutex_lock(&P->mu);
  int stop = (x->o->interrupt && *x->o->interrupt) || x->st != FPM_OK;
  int u = stop ? -1 : fpm_sweep_plan_next(&x->plan, &x->costs);
  pthread_mutex_unlock(&P->mu);
  return u;
}

static void work(worker *w)
{
  fpm_sweep_ctx *x = w->P->x;
  fpm_sweep_hooks h = {NULL, take, NULL, w};
  int was = fpm_cpus_share(1);
  for (int u; (u = next_unit(w->P)) >= 0;)
    fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, w->rows, &h, x->o->interrupt);
  fpm_cpus_share(was);
}

static void *helper(void *arg)
{
  work(arg);
  return NULL;
}

void fpm_sweep_run_threads(fpm_sweep_ctx *x, int n)
{
  pool P = {.x = x};
  worker w[FPM_MAX_THREADS] = {{0}};
  if (n > FPM_MAX_THREADS) n = FPM_MAX_THREADS;
  pthread_mutex_init(&P.mu, NULL);
  for (int i = 0; i < n; i++) { /* (signals stay with this thread) */
    w[i].P = &P;
    w[i].rows = calloc((size_t)x->sw->npoints, sizeof *w[i].rows);
    if (!w[i].rows) break;
    w[i].started = i == 0 || fpm_thread_start(&w[i].tid, helper, &w[i]) == 0;
    if (!w[i].started) break;
    x->threads = i + 1;
  }
  if (w[0].started) work(&w[0]);
  for (int i = 1; i < n; i++)
    if (w[i].started) pthread_join(w[i].tid, NULL);
  for (int i = 0; i < n; i++)
    free(w[i].rows);
  pthread_mutex_destroy(&P.mu);
}
