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
 * Rows are plain data and travel as bytes (a homogeneous cluster); they
 * are placed by point index, and a unit is evaluated in one process in
 * order, so the outputs are those of the serial run with the same
 * segments, byte for byte.
 */
#include "fpm_version.h"

#if FPM_HAVE_MPI
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/mpi_work.h"
#include "sweep_impl.h"
#include "sweep_point.h"

enum { TAG_REQUEST = 1, TAG_UNIT = 2, TAG_ROW = 3, TAG_DONE = 4 };

/* ---- rank 0 --------------------------------------------------------------- */

typedef struct {
  fpm_sweep_ctx *x;
  fpm_mpi_dispatch *d;
  int *left; /* per unit: rows still to come from another rank */
  int open;  /* units handed to other ranks and not yet done */
} master;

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

/* Units out on other ranks, or ranks not yet told to stop. */
static int pending(master *M)
{
  fpm_mpi_lock(M->d);
  int open = M->open;
  fpm_mpi_unlock(M->d);
  return open > 0 || fpm_mpi_dispatch_ended(M->d) < M->x->o->ranks - 1;
}

static void after_own_point(fpm_sweep_row *row, void *ud)
{
  master *M = ud;
  fpm_mpi_lock(M->d);
  fpm_sweep_take_row(M->x, row, 1);
  fpm_mpi_unlock(M->d);
  service(M);
}

static void run_master(master *M)
{
  fpm_sweep_ctx *x = M->x;
  fpm_sweep_hooks h = {NULL, after_own_point, service, M};
  for (;;) {
    service(M);
    fpm_mpi_lock(M->d);
    int u = stopping(M) ? -1 : fpm_sweep_plan_next(&x->plan, &x->costs);
    fpm_mpi_unlock(M->d);
    if (u < 0) break;
    fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, x->rows, &h, x->o->interrupt);
  }
  /* Then the rows still on their way, until every rank was told to stop. */
  for (long ns = 0; pending(M);)
    if (service_some(M))
      ns = 0;
    else
      x->idle_s += fpm_mpi_nap(&ns);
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

static int run_worker(fpm_sweep_ctx *x)
{
  fpm_sweep_hooks h = {NULL, send_row, NULL, NULL};
  int computed = 0;
  for (int u; (u = ask()) >= 0;) {
    int v[2] = {
      u,
      fpm_sweep_eval_unit(x->sw, &x->plan, u, x->o->outdir, &x->c, x->rows, &h, x->o->interrupt)};
    MPI_Send(v, 2, MPI_INT, 0, TAG_DONE, MPI_COMM_WORLD);
    computed += v[1];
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
  if (rank != 0) {
    out->points = run_worker(&x);
    fpm_sweep_ctx_close(&x);
    return FPM_OK;
  }
  master M = {&x, NULL, calloc((size_t)x.plan.nunits, sizeof(int)), 0};
  if (M.left) M.d = fpm_mpi_dispatch_start(TAG_REQUEST, TAG_UNIT, next_unit, &M);
  if (!M.left || !M.d) MPI_Abort(MPI_COMM_WORLD, 1);
  run_master(&M);
  s = x.st;
  if (s == FPM_OK) s = fpm_sweep_finish(&x);
  fpm_sweep_ctx_close(&x);
  free(M.left);
  return s;
}
#endif
