/* run_mpi.c — a multistart study over MPI ranks (run_mpi.h).
 *
 * Every start is a pure function of the study and its index k (see
 * fpm_optimize_scheduled), so the best start picked from all of them in
 * the order of k is the serial result, and optimum.json and design.yaml are
 * the serial run's.  study.db holds the same evaluations, in the order
 * they arrived.  Rank 0 answers requests for starts from a dispatcher
 * (flexpm/mpi_work.h) at once, even in the middle of an evaluation.
 */
#include "run_mpi.h"

#if FPM_HAVE_MPI
#include <mpi.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/mpi_work.h"
#include "flexpm/status.h"

enum { TAG_REQUEST = 11, TAG_START = 12, TAG_CASE = 13, TAG_DONE = 14 };

struct fpm_study_mpi {
  int rank, nranks, n, m, nstarts;
  int next;        /* rank 0: the next start to hand out (under d's lock) */
  int done_ranks;  /* rank 0: ranks whose starts are all in */
  double waited_s; /* rank 0: asleep, waiting for the others' last starts */
  void (*record)(const fpm_case *c, void *ud);
  void (*idle)(void *ud); /* rank 0: work for the wait in combine, or NULL */
  void *ud;
  fpm_mpi_dispatch *d; /* rank 0: answers the requests for starts */
  char *buf;           /* one packed evaluation */
  size_t size;
};

/* A packed evaluation: the header, then x, c, grad, cjac, then the note. */
typedef struct {
  long iteration;
  int status, has_grad;
  double f, grad_norm, wall_s;
} case_head;

static size_t case_size(int n, int m)
{
  return sizeof(case_head) + (size_t)(n + m + n + m * n) * sizeof(double) + FPM_ERRMSG_LEN;
}

/* The dispatcher's answer (under its lock). */
static int take_start(void *ud)
{
  fpm_study_mpi *M = ud;
  return M->next < M->nstarts ? M->next++ : -1;
}

fpm_study_mpi *fpm_study_mpi_create(int n, int m, int nstarts, int requesters,
                                    void (*record)(const fpm_case *c, void *ud),
                                    void (*idle)(void *ud), void *ud)
{
  fpm_study_mpi *M = calloc(1, sizeof *M);
  if (!M) return NULL;
  MPI_Comm_rank(MPI_COMM_WORLD, &M->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &M->nranks);
  M->n = n;
  M->m = m;
  M->nstarts = nstarts;
  M->record = record;
  M->idle = idle;
  M->ud = ud;
  M->size = case_size(n, m);
  M->buf = malloc(M->size);
  if (M->buf && M->rank == 0)
    M->d = fpm_mpi_dispatch_start(TAG_REQUEST, TAG_START, requesters, take_start, M);
  if (!M->buf || (M->rank == 0 && !M->d)) {
    free(M->buf);
    free(M);
    return NULL;
  }
  return M;
}

void fpm_study_mpi_free(fpm_study_mpi *M)
{
  if (!M) return;
  fpm_mpi_dispatch_finish(M->d);
  free(M->buf);
  free(M);
}

/* ---- evaluations ----------------------------------------------------------- */

void fpm_study_mpi_forward(fpm_study_mpi *M, const fpm_case *c)
{
  case_head h = {c->iteration, c->status, c->grad != NULL, c->f, c->grad_norm, c->wall_s};
  char *p = M->buf;
  int n = M->n, m = M->m;
  memset(M->buf, 0, M->size);
  memcpy(p, &h, sizeof h);
  p += sizeof h;
  memcpy(p, c->x, (size_t)n * sizeof(double));
  p += (size_t)n * sizeof(double);
  memcpy(p, c->c, (size_t)m * sizeof(double));
  p += (size_t)m * sizeof(double);
  if (c->grad) {
    memcpy(p, c->grad, (size_t)n * sizeof(double));
    memcpy(p + (size_t)n * sizeof(double), c->cjac, (size_t)(m * n) * sizeof(double));
  }
  p += (size_t)(n + m * n) * sizeof(double);
  if (c->note) strncpy(p, c->note, FPM_ERRMSG_LEN - 1);
  MPI_Send(M->buf, (int)M->size, MPI_BYTE, 0, TAG_CASE, MPI_COMM_WORLD);
}

static void receive_case(fpm_study_mpi *M, int source)
{
  case_head h;
  const char *p = M->buf;
  int n = M->n, m = M->m;
  MPI_Recv(M->buf, (int)M->size, MPI_BYTE, source, TAG_CASE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  memcpy(&h, p, sizeof h);
  p += sizeof h;
  const double *x = (const double *)p, *c = x + n, *g = c + m, *J = g + n;
  const char *note = (const char *)(J + m * n);
  fpm_case cs = {h.iteration,
                 n,
                 m,
                 x,
                 h.f,
                 c,
                 h.has_grad ? g : NULL,
                 h.has_grad ? J : NULL,
                 h.grad_norm,
                 h.wall_s,
                 h.status,
                 note[0] ? note : NULL,
                 NULL};
  M->record(&cs, M->ud);
}

/* ---- rank 0 ---------------------------------------------------------------- */

/* The forwarded evaluations that have arrived (and, without a dispatcher
 * thread, the requests for starts); 1 if there were any. */
static int receive_cases(fpm_study_mpi *M)
{
  MPI_Status s;
  int n = fpm_mpi_dispatch_service(M->d);
  for (; fpm_mpi_poll(MPI_ANY_SOURCE, TAG_CASE, &s); n++)
    receive_case(M, s.MPI_SOURCE);
  return n > 0;
}

/* A rank's starts, all run: its evaluations before them (sent first), then
 * its slots. */
static void receive_done(fpm_study_mpi *M, int source, fpm_opt_start *all)
{
  MPI_Status s;
  while (fpm_mpi_poll(source, TAG_CASE, &s))
    receive_case(M, source);
  fpm_opt_start *theirs = malloc((size_t)M->nstarts * sizeof *theirs);
  if (!theirs) MPI_Abort(MPI_COMM_WORLD, 1);
  MPI_Recv(theirs, (int)((size_t)M->nstarts * sizeof *theirs), MPI_BYTE, source, TAG_DONE,
           MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  for (int k = 0; k < M->nstarts; k++)
    if (theirs[k].ran) all[k] = theirs[k];
  free(theirs);
  M->done_ranks++;
}

void fpm_study_mpi_service(fpm_study_mpi *M)
{
  receive_cases(M);
}

/* ---- the scheduler ------------------------------------------------------------ */

static int next_start(void *ud)
{
  fpm_study_mpi *M = ud;
  if (M->rank == 0) {
    receive_cases(M);
    fpm_mpi_lock(M->d);
    int k = take_start(M);
    fpm_mpi_unlock(M->d);
    return k;
  }
  return fpm_mpi_ask(TAG_REQUEST, TAG_START);
}

static void combine(fpm_opt_start *all, int nstarts, void *ud)
{
  fpm_study_mpi *M = ud;
  if (M->rank != 0) {
    MPI_Send(all, (int)((size_t)nstarts * sizeof *all), MPI_BYTE, 0, TAG_DONE, MPI_COMM_WORLD);
    return;
  }
  /* Rank 0 has run its last start; while the others finish theirs, it
   * does what the end of the run needs anyway. */
  receive_cases(M);
  if (M->idle && M->done_ranks < M->nranks - 1) M->idle(M->ud);
  MPI_Status s;
  for (long ns = 0; M->done_ranks < M->nranks - 1;)
    if (fpm_mpi_poll(MPI_ANY_SOURCE, TAG_DONE, &s))
      receive_done(M, s.MPI_SOURCE, all), ns = 0;
    else if (receive_cases(M))
      ns = 0;
    else
      M->waited_s += fpm_mpi_nap(&ns);
}

double fpm_study_mpi_waited(const fpm_study_mpi *M)
{
  return M->waited_s;
}

fpm_status fpm_study_mpi_agree(fpm_status s)
{
  int v = (int)s;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return (fpm_status)v;
}

fpm_opt_scheduler fpm_study_mpi_scheduler(fpm_study_mpi *M)
{
  fpm_opt_scheduler s = {next_start, combine, M};
  return s;
}
#endif
