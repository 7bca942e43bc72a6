/* cases_mpi.c — the cases of a robust study evaluated over MPI ranks
 * (cases_mpi.h).
 *
 * Rank 0 runs the study as in a serial run (the optimizer, study.db, the
 * result files); at every evaluation it broadcasts the design x, every rank
 * evaluates the cases s with s mod R = rank, and the others send theirs
 * to rank 0, which aggregates them in the order of the cases
 * (fpm_study_evaluate).  A rank with more than one CPU evaluates its share
 * on a pool of threads (cases_threads.c); the messages stay on the calling
 * thread.  A case's answer is the same on whichever rank and thread it is
 * computed, so the result files are the serial run's, byte for byte.
 * When rank 0 is done it broadcasts a stop.
 */
#include "cases_mpi.h"

#if FPM_HAVE_MPI
#include <mpi.h>
#include <stdlib.h>
#include <string.h>

enum { TAG_SLOT = 31, TAG_MSG = 32 };
enum { CMD_STOP = 0, CMD_EVAL = 1, CMD_EVAL_GRAD = 2 };

int fpm_cases_mpi_wanted(const fpm_study *st, int ranks)
{
  return ranks > 1 && fpm_study_ncases(st) > 1 && fpm_study_optimizer(st)->multistart == 1;
}

/* Every rank: the command and the design x (n) from rank 0. */
static int broadcast(int cmd, double *x, int n)
{
  MPI_Bcast(&cmd, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (cmd != CMD_STOP) MPI_Bcast(x, n, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return cmd;
}

static fpm_case_threads *pool; /* this rank's threads for its share, or NULL */

void fpm_cases_mpi_set_threads(fpm_case_threads *t)
{
  pool = t;
}

/* This rank's cases at x; the other ranks' go to rank 0. */
static int own_cases(fpm_study_eval *ev, const double *x, int want_grad, int rank, int ranks)
{
  if (pool)
    fpm_cases_threads_share(pool, x, want_grad, rank, ranks);
  else
    for (int s = rank; s < fpm_study_eval_ncases(ev); s += ranks)
      fpm_study_eval_case(ev, s, x, want_grad);
  if (rank == 0) return 0;
  for (int s = rank; s < fpm_study_eval_ncases(ev); s += ranks) {
    size_t size = fpm_study_eval_case_size(ev, s);
    double *buf = malloc(size * sizeof *buf);
    char msg[FPM_ERRMSG_LEN];
    if (!buf) return -1;
    fpm_study_eval_case_pack(ev, s, buf, msg, sizeof msg);
    MPI_Send(buf, (int)size, MPI_DOUBLE, 0, TAG_SLOT, MPI_COMM_WORLD);
    MPI_Send(msg, FPM_ERRMSG_LEN, MPI_CHAR, 0, TAG_MSG, MPI_COMM_WORLD);
    free(buf);
  }
  return 0;
}

/* rank 0's runner (fpm_study_cases_fn). */
static void run_cases(fpm_study_eval *ev, const double *x, int want_grad, void *ud)
{
  int ranks = *(const int *)ud, n = fpm_study_eval_nvars(ev);
  double *xb = malloc((size_t)n * sizeof *xb);
  if (!xb) MPI_Abort(MPI_COMM_WORLD, 1);
  memcpy(xb, x, (size_t)n * sizeof *xb);
  broadcast(want_grad ? CMD_EVAL_GRAD : CMD_EVAL, xb, n);
  free(xb);
  own_cases(ev, x, want_grad, 0, ranks);
  for (int s = 0; s < fpm_study_eval_ncases(ev); s++) {
    if (s % ranks == 0) continue;
    size_t size = fpm_study_eval_case_size(ev, s);
    double *buf = malloc(size * sizeof *buf);
    char msg[FPM_ERRMSG_LEN];
    if (!buf) MPI_Abort(MPI_COMM_WORLD, 1);
    MPI_Recv(buf, (int)size, MPI_DOUBLE, s % ranks, TAG_SLOT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    MPI_Recv(msg, FPM_ERRMSG_LEN, MPI_CHAR, s % ranks, TAG_MSG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    msg[FPM_ERRMSG_LEN - 1] = '\0';
    fpm_study_eval_case_unpack(ev, s, buf, msg);
    free(buf);
  }
}

static int nranks;

void fpm_cases_mpi_attach(fpm_study_eval *ev, int ranks)
{
  nranks = ranks;
  fpm_study_eval_set_runner(ev, run_cases, &nranks);
}

void fpm_cases_mpi_release(fpm_study_eval *ev)
{
  broadcast(CMD_STOP, NULL, 0);
  fpm_study_eval_set_runner(ev, NULL, NULL);
}

int fpm_cases_mpi_all_ok(int ok)
{
  int all = 0;
  MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all;
}

fpm_status fpm_cases_mpi_serve(fpm_study_eval *ev, fpm_error *err)
{
  int rank, ranks, n = fpm_study_eval_nvars(ev), cmd;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  double *x = malloc((size_t)n * sizeof *x);
  if (!x) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  while ((cmd = broadcast(0, x, n)) != CMD_STOP)
    if (own_cases(ev, x, cmd == CMD_EVAL_GRAD, rank, ranks) != 0) MPI_Abort(MPI_COMM_WORLD, 1);
  free(x);
  return FPM_OK;
}
#endif
