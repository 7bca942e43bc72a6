/* sweep_mpi.c — a sweep shared over the ranks of MPI_COMM_WORLD, with
 * dynamic load balancing by measured cost: each rank asks rank 0 for a
 * unit of work (sweep_point.h) whenever it has none, and rank 0 hands out
 * the unit with the largest estimated cost (sweep_units.c: re-optimized
 * points cost 10 to 100 plain ones, a cold start about twice a warm one,
 * the estimates follow the points' measured times).  Rank 0 answers from
 * a dispatcher (flexpm/mpi_work.h) at once, evaluates units itself, records
 * every row that arrives (between its own points and between the
 * evaluations of its re-optimizations) and writes the outputs.
 *
 * A rank that may use k CPUs (mpirun's --map-by slot:PE=k, or unbound)
 * evaluates units on k threads, each with rows of its own and counting one
 * CPU (fpm_cpus_share), as sweep_threads.c does on one process: on the
 * other ranks each thread asks rank 0 for its units and sends its rows
 * (MPI_THREAD_MULTIPLE; without it, one thread), on rank 0 the helpers take
 * units from the plan under the dispatcher's lock.  Rank 0 learns every
 * rank's thread count first, so that it answers each asking thread until
 * it is told there is no more work.
 *
 * Rows are plain data and travel as bytes (a homogeneous cluster); they
 * are placed by point index, and a unit is evaluated in one thread in
 * order, so the outputs are those of the serial run with the same
 * segments, byte for byte.
 */
#include "fpm_version.h"

#if FPM_HAVE_MPI
#include <mpi.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/cpus.h"
#include "flexpm/mpi_work.h"
#include "sweep_impl.h"
#include "sweep_point.h"

enum { TAG_REQUEST = 1, TAG_UNIT = 2, TAG_ROW = 3, TAG_DONE = 4 };

/* ---- rank 0 --------------------------------------------------------------- */

typedef struct {
  fpm_sweep_ctx *x;
  fpm_mpi_dispatch *d;
  int *left;      /* per unit: rows still to come from another rank */
  int open;       /* units handed to other ranks and not yet done */
  int requesters; /* the other ranks' asking threads */
  int local;      /* rank 0's helper threads still evaluating */
} master;

/* The threads this rank evaluates units on: one a CPU it may use, at most
 * one a unit (fpm_cpus_threads), where every thread may call MPI; else 1. */
static int rank_threads(const fpm_sweep_ctx *x)
{
  return fpm_mpi_threads_ok() ? fpm_cpus_threads(x->plan.nunits) : 1;
}

static int stopping(const master *M)
{
  return M->x->o->interrupt && *M->x->o->interrupt;
}

/* The dispatcher's answer (under its lock): the largest unit left. */
static int next_unit(void *ud)
{
  master *M = ud;
  int u = stopping(M) ? -1 : fpm_sweep_plan_next(&M->x->plan, &M->x->costs);
  if (u >= 0) {
    M->left[u] = M->x->plan.unit[u].count;
    M->open++;
  }
  return u;
}

/* Rows and ends of units from the other ranks (and requests, without a
 * dispatcher thread). */
static void handle(master *M, const MPI_Status *s)
{
  if (s->MPI_TAG == TAG_ROW) {
    fpm_sweep_row row;
    MPI_Recv(&row, (int)sizeof row, MPI_BYTE, s->MPI_SOURCE, TAG_ROW, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    fpm_mpi_lock(M->d);
    fpm_sweep_take_row(M->x, &row, 0);
    if (--M->left[M->x->plan.unit_of[row.k]] == 0) M->open--;
    fpm_mpi_unlock(M->d);
  } else {
    /* The end of a unit: [u, points evaluated]; an interrupted one leaves
     * the rest undone. */
    int v[2];
    MPI_Recv(v, 2, MPI_INT, s->MPI_SOURCE, TAG_DONE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    fpm_mpi_lock(M->d);
    int undone = M->x->plan.unit[v[0]].count - v[1];
    if (undone > 0 && (M->left[v[0]] -= undone) == 0) M->open--;
    fpm_mpi_unlock(M->d);
  }
}

/* Handle what has arrived; 1 if anything had. */
static int service_some(master *M)
{
  MPI_Status s;
  int n = fpm_mpi_dispatch_service(M->d);
  for (; fpm_mpi_poll(MPI_ANY_SOURCE, TAG_ROW, &s) || fpm_mpi_poll(MPI_ANY_SOURCE, TAG_DONE, &s);
       n++)
    handle(M, &s);
  return n > 0;
}

static void service(void *ud)
{
  service_some(ud);
}

/* Units out on other ranks or rank 0's helpers, or asking threads not
 * yet told to stop. */
static int pending(master *M)
{
  fpm_mpi_lock(M->d);
  int busy = M->open > 0 || M->local > 0;
  fpm_mpi_unlock(M->d);
  return busy || fpm_mpi_dispatch_ended(M->d) < M->requesters;
}

static void after_own_point(fpm_sweep_row *row, void *ud)
{
  master *M = ud;
  fpm_mpi_lock(M->d);
  fpm_sweep_take_row(M->x, row, 1);
  fpm_mpi_unlock(M->d);
  service(M);
}

/* rank 0's helper threads: units from the plan, rows taken under the lock. */
typedef struct {
  master *M;
  fpm_sweep_row *rows; /* its own: every point, those of its units filled */
  pthread_t tid;
} local_thread;

/* (Counted as another rank's row: the one-thread estimate of the parallel
 * efficiency is rank 0's wall time with every point's time in place of
 * its own thread's.) */
static void take_local(fpm_sweep_row *row, void *ud)
{
  master *M = ud;
  fpm_mpi_lock(M->d);
  fpm_sweep_take_row(M->x, row, 0);
  fpm_mpi_unlock(M->d);
}

static void *local_units(void *arg)
{
  local_thread *t = arg;
  master *M = t->M;
  fpm_sweep_ctx *x = M->x;
  fpm_sweep_hooks h = {NULL, take_local, NULL, M};
  fpm_cpus_share(1);
  for (;;) {
    fpm_mpi_lock(M->d);
    int u = stopping(M) ? -1 : fpm_sweep_plan_next(&x->plan, &x->costs);
    fpm_mpi_unlock(M->d);
    if (u < 0) break;
    fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, t->rows, &h, x->o->interrupt);
  }
  fpm_mpi_lock(M->d);
  M->local--;
  fpm_mpi_unlock(M->d);
  return NULL;
}

/* Start up to n − 1 helpers on rank 0 (t[0] is this thread); how many. */
static int start_local(master *M, local_thread *t, int n)
{
  int started = 0;
  for (int i = 1; i < n; i++) {
    t[i] = (local_thread){M, calloc((size_t)M->x->sw->npoints, sizeof(fpm_sweep_row)), 0};
    fpm_mpi_lock(M->d);
    M->local++;
    fpm_mpi_unlock(M->d);
    if (!t[i].rows || fpm_thread_start(&t[i].tid, local_units, &t[i]) != 0) {
      fpm_mpi_lock(M->d);
      M->local--;
      fpm_mpi_unlock(M->d);
      free(t[i].rows);
      t[i].rows = NULL;
      break;
    }
    started++;
  }
  return started;
}

static void run_master(master *M, int nthreads)
{
  fpm_sweep_ctx *x = M->x;
  fpm_sweep_hooks h = {NULL, after_own_point, service, M};
  local_thread t[FPM_MAX_THREADS];
  int helpers = start_local(M, t, nthreads < FPM_MAX_THREADS ? nthreads : FPM_MAX_THREADS);
  int was = helpers ? fpm_cpus_share(1) : 0;
  x->threads = helpers + 1;
  x->workers = x->threads + M->requesters;
  for (;;) {
    service(M);
    fpm_mpi_lock(M->d);
    int u = stopping(M) ? -1 : fpm_sweep_plan_next(&x->plan, &x->costs);
    fpm_mpi_unlock(M->d);
    if (u < 0) break;
    fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, x->rows, &h, x->o->interrupt);
  }
  /* Then the rows still on their way, until every asking thread was told
   * to stop and the helpers are done. */
  for (long ns = 0; pending(M);)
    if (service_some(M))
      ns = 0;
    else
      x->idle_s += fpm_mpi_nap(&ns);
  for (int i = 1; i <= helpers; i++) {
    pthread_join(t[i].tid, NULL);
    free(t[i].rows);
  }
  if (helpers) fpm_cpus_share(was);
  fpm_mpi_dispatch_finish(M->d);
  M->d = NULL;
}

/* ---- the other ranks ---------------------------------------------------------- */

static void send_row(fpm_sweep_row *row, void *ud)
{
  (void)ud;
  MPI_Send(row, (int)sizeof *row, MPI_BYTE, 0, TAG_ROW, MPI_COMM_WORLD);
}

static int ask(void)
{
  return fpm_mpi_ask(TAG_REQUEST, TAG_UNIT);
}

/* One asking thread of a rank other than 0. */
typedef struct {
  fpm_sweep_ctx *x;
  fpm_sweep_row *rows; /* its own (the first thread's: the context's) */
  pthread_t tid;
  int computed;
} asker;

static void *ask_units(void *arg)
{
  asker *a = arg;
  fpm_sweep_ctx *x = a->x;
  fpm_sweep_hooks h = {NULL, send_row, NULL, NULL};
  for (int u; (u = ask()) >= 0;) {
    int v[2] = {
      u,
      fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, a->rows, &h, x->o->interrupt)};
    MPI_Send(v, 2, MPI_INT, 0, TAG_DONE, MPI_COMM_WORLD);
    a->computed += v[1];
  }
  return NULL;
}

static void *helper_asks(void *arg)
{
  fpm_cpus_share(1);
  return ask_units(arg);
}

/* This rank's n asking threads (rank 0 counts on n): the ones that could
 * not be started ask on this thread, after its own work. */
static int run_worker(fpm_sweep_ctx *x, int n)
{
  asker a[FPM_MAX_THREADS] = {{x, x->rows, 0, 0}};
  int started = 1;
  for (; started < n; started++) {
    a[started] = (asker){x, calloc((size_t)x->sw->npoints, sizeof(fpm_sweep_row)), 0, 0};
    if (!a[started].rows || fpm_thread_start(&a[started].tid, helper_asks, &a[started]) != 0) {
      free(a[started].rows);
      break;
    }
  }
  int was = n > 1 ? fpm_cpus_share(1) : 0;
  for (int i = started; i <= n; i++) /* this thread's, and each missing one's */
    ask_units(&a[0]);
  if (n > 1) fpm_cpus_share(was);
  int computed = a[0].computed;
  for (int i = 1; i < started; i++) {
    pthread_join(a[i].tid, NULL);
    computed += a[i].computed;
    free(a[i].rows);
  }
  return computed;
}

/* ---- the run ------------------------------------------------------------------ */

fpm_status fpm_sweep_run_mpi(const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                             fpm_sweep_outcome *out, fpm_error *err)
{
  int rank;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  fpm_sweep_ctx x;
  /* Rank 0 creates the outputs; the others learn whether it could. */
  fpm_status s = fpm_sweep_ctx_open(&x, sw, o, out, rank == 0, err);
  int go = s == FPM_OK;
  MPI_Allreduce(MPI_IN_PLACE, &go, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (!go) {
    fpm_sweep_ctx_close(&x);
    if (s == FPM_OK) s = fpm_error_set(err, FPM_ERR_IO, -1, 0, "another rank could not start");
    return s;
  }
  /* Each rank's threads; rank 0 answers each asking thread of the others. */
  int nthreads = rank_threads(&x), requesters = 0;
  MPI_Reduce(rank == 0 ? (int[]){0} : &nthreads, &requesters, 1, MPI_INT, MPI_SUM, 0,
             MPI_COMM_WORLD);
  if (rank != 0) {
    out->points = run_worker(&x, nthreads);
    fpm_sweep_ctx_close(&x);
    return FPM_OK;
  }
  master M = {&x, NULL, calloc((size_t)x.plan.nunits, sizeof(int)), 0, requesters, 0};
  if (M.left) M.d = fpm_mpi_dispatch_start(TAG_REQUEST, TAG_UNIT, requesters, next_unit, &M);
  if (!M.left || !M.d) MPI_Abort(MPI_COMM_WORLD, 1);
  run_master(&M, nthreads);
  s = x.st;
  if (s == FPM_OK) s = fpm_sweep_finish(&x);
  fpm_sweep_ctx_close(&x);
  free(M.left);
  return s;
}
#else
typedef int fpm_without_mpi; /* (ISO C: a translation unit declares something) */
#endif
