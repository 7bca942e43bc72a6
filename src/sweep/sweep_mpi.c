/* sweep_mpi.c — a sweep shared over the ranks of MPI_COMM_WORLD, with
 * dynamic load balancing: rank 0 hands out units of work (sweep_point.h)
 * on request, evaluates units itself in between, records every row that
 * arrives and writes the outputs.  Each worker holds up to two units, so it
 * keeps computing while rank 0 is busy with a point of its own.
 *
 * Rows are plain data and travel as bytes (a homogeneous cluster); they
 * are placed by point index, and a unit is evaluated in one process in
 * order, so the outputs are those of the serial run, byte for byte.
 */
#include "fpm_version.h"

#if FPM_HAVE_MPI
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep_impl.h"
#include "sweep_point.h"

enum { TAG_UNIT = 1, TAG_ROW = 2, TAG_GO = 3 };
#define FPM_SWEEP_PREFETCH 2

/* ---- rank 0 --------------------------------------------------------------- */

typedef struct {
  const fpm_sweep *sw;
  const fpm_sweep_run_opts *o;
  const fpm_sweep_columns_t *c;
  fpm_recorder *rec;
  fpm_sweep_outcome *out;
  fpm_sweep_row *rows;
  int nunits, next_unit, nranks;
  int *left_in_unit;   /* rows still to come per unit */
  int *stopped;        /* per rank: the end marker was sent */
  double t0;
  fpm_status st;
  fpm_error *err;
  fpm_sweep_ckpt ck;
} master;

static int stopping(const master *M) { return M->o->interrupt && *M->o->interrupt; }

/* The next unit for rank r, or the end marker once there is none. */
static void hand_out(master *M, int r)
{
  int u = -1;
  if (!stopping(M) && M->next_unit < M->nunits) u = M->next_unit++;
  if (u < 0) {
    if (M->stopped[r]) return;
    M->stopped[r] = 1;
  }
  MPI_Send(&u, 1, MPI_INT, r, TAG_UNIT, MPI_COMM_WORLD);
}

static void take_row(master *M, const fpm_sweep_row *row)
{
  M->out->points++;
  M->out->failed += row->failed;
  if (M->st == FPM_OK) M->st = fpm_sweep_record(M->rec, M->sw, M->c, row, M->err);
  if (M->st == FPM_OK) fpm_sweep_checkpoint(M->sw, M->o->outdir, M->c, M->rows, M->out, &M->ck);
  fpm_sweep_progress(M->o, M->sw, M->out->points, M->out->failed, M->t0);
}

/* Receive one row (blocking when wait); the worker gets a new unit when it
 * has finished one. */
static int receive(master *M, int wait)
{
  MPI_Status s;
  int flag = 1;
  if (!wait) MPI_Iprobe(MPI_ANY_SOURCE, TAG_ROW, MPI_COMM_WORLD, &flag, &s);
  if (!flag) return 0;
  fpm_sweep_row row;
  MPI_Recv(&row, (int)sizeof row, MPI_BYTE, MPI_ANY_SOURCE, TAG_ROW, MPI_COMM_WORLD, &s);
  M->rows[row.k] = row;
  take_row(M, &row);
  int first, count, u = row.k / (M->sw->npoints / M->nunits);
  fpm_sweep_unit(M->sw, u, &first, &count);
  if (--M->left_in_unit[u] == 0) hand_out(M, s.MPI_SOURCE);
  return 1;
}

static void after_own_point(fpm_sweep_row *row, void *ud)
{
  master *M = ud;
  take_row(M, row);
  while (receive(M, 0)) {
  }
}

static int outstanding(const master *M)
{
  int n = 0;
  for (int u = 0; u < M->next_unit; u++) n += M->left_in_unit[u];
  return n;
}

static void run_master(master *M)
{
  int first, count;
  for (int u = 0; u < M->nunits; u++) {
    fpm_sweep_unit(M->sw, u, &first, &count);
    M->left_in_unit[u] = count;
  }
  for (int r = 1; r < M->nranks; r++)
    for (int i = 0; i < FPM_SWEEP_PREFETCH; i++) hand_out(M, r);
  while (!stopping(M) && M->next_unit < M->nunits) {
    int u = M->next_unit++;
    fpm_sweep_eval_unit(M->sw, u, M->o->outdir, M->c, M->rows, after_own_point, M,
                        M->o->interrupt);
    /* An interrupt inside the unit leaves its other points undone. */
    fpm_sweep_unit(M->sw, u, &first, &count);
    M->left_in_unit[u] = 0;
  }
  for (int r = 1; r < M->nranks; r++) hand_out(M, r);
  while (outstanding(M) > 0) receive(M, 1);
}

/* ---- the other ranks ---------------------------------------------------------- */

static void send_row(fpm_sweep_row *row, void *ud)
{
  (void)ud;
  MPI_Send(row, (int)sizeof *row, MPI_BYTE, 0, TAG_ROW, MPI_COMM_WORLD);
}

static int run_worker(const fpm_sweep *sw, const char *outdir, const fpm_sweep_columns_t *c)
{
  fpm_sweep_row *rows = calloc((size_t)sw->npoints, sizeof *rows);
  int computed = 0, u;
  if (!rows) MPI_Abort(MPI_COMM_WORLD, 1);
  for (;;) {
    MPI_Recv(&u, 1, MPI_INT, 0, TAG_UNIT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (u < 0) break;
    int first, count;
    fpm_sweep_unit(sw, u, &first, &count);
    fpm_sweep_eval_unit(sw, u, outdir, c, rows, send_row, NULL, NULL);
    computed += count;
  }
  free(rows);
  return computed;
}

/* ---- the run ------------------------------------------------------------------ */

fpm_status fpm_sweep_run_mpi(const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                             fpm_sweep_outcome *out, fpm_error *err)
{
  int rank, nranks;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  memset(out, 0, sizeof *out);
  fpm_sweep_columns_t c;
  fpm_recorder *rec = NULL;
  double t0 = fpm_clock_monotonic();
  /* Rank 0 creates the outputs; the others learn whether it could. */
  int go = 1;
  fpm_status s = rank == 0 ? fpm_sweep_open(sw, o->outdir, &c, &rec, err)
                           : fpm_sweep_layout(sw, &c, err);
  go = s == FPM_OK;
  MPI_Allreduce(MPI_IN_PLACE, &go, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (!go) {
    fpm_recorder_close(rec);
    if (s == FPM_OK) s = fpm_error_set(err, FPM_ERR_IO, -1, 0, "another rank could not start");
    return s;
  }
  if (rank != 0) {
    out->points = run_worker(sw, o->outdir, &c);
    return FPM_OK;
  }
  master M = {sw, o, &c, rec, out, NULL, fpm_sweep_nunits(sw), 0, nranks, NULL, NULL, t0, FPM_OK, err,
              {t0, 0.0}};
  M.rows = calloc((size_t)sw->npoints, sizeof *M.rows);
  M.left_in_unit = calloc((size_t)M.nunits, sizeof *M.left_in_unit);
  M.stopped = calloc((size_t)nranks, sizeof *M.stopped);
  if (!M.rows || !M.left_in_unit || !M.stopped) MPI_Abort(MPI_COMM_WORLD, 1);
  run_master(&M);
  if (o->progress && o->progress_tty) fputc('\n', o->progress);
  out->interrupted = out->points < sw->npoints;
  out->wall_s = fpm_clock_monotonic() - t0;
  s = M.st;
  if (s == FPM_OK) s = fpm_sweep_finish(sw, o->outdir, &c, rec, M.rows, out, err);
  fpm_recorder_close(rec);
  free(M.rows);
  free(M.left_in_unit);
  free(M.stopped);
  return s;
}
#endif
