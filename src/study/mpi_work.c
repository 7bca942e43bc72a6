/* mpi_work.c — polling waits and the dispatcher of rank 0
 * (flexpm/mpi_work.h). */
#include "flexpm/mpi_work.h"

#if FPM_HAVE_MPI
#include <pthread.h>
#include <stdlib.h>
#include <time.h>

#include "flexpm/clock.h"

int fpm_mpi_poll(int source, int tag, MPI_Status *st)
{
  int flag = 0;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, st);
  return flag;
}

double fpm_mpi_nap(long *ns)
{
  if (*ns < 50000) *ns = 50000;
  struct timespec t = {0, *ns};
  double t0 = fpm_clock_monotonic();
  nanosleep(&t, NULL);
  if (*ns < 1000000) *ns *= 2;
  return fpm_clock_monotonic() - t0;
}

/* Wait until one is, sleeping between polls (50 µs growing to 1 ms). */
static void wait_for(int source, int tag, MPI_Status *st)
{
  for (long ns = 0; !fpm_mpi_poll(source, tag, st);)
    fpm_mpi_nap(&ns);
}

int fpm_mpi_ask(int request, int reply)
{
  int dummy = 0, answer;
  MPI_Status s;
  MPI_Send(&dummy, 1, MPI_INT, 0, request, MPI_COMM_WORLD);
  wait_for(0, reply, &s);
  MPI_Recv(&answer, 1, MPI_INT, 0, reply, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return answer;
}

/* ---- the dispatcher ------------------------------------------------------------- */

struct fpm_mpi_dispatch {
  int request, reply, others;
  int (*answer)(void *ud);
  void *ud;
  int ended; /* ranks told: no more work (under the lock) */
  int stop;  /* the owner has finished (under the lock) */
  int threaded;
  pthread_t thread;
  pthread_mutex_t lock;
};

/* Answer one waiting request, if there is one. */
static int answer_one(fpm_mpi_dispatch *d)
{
  MPI_Status s;
  int dummy, a;
  if (!fpm_mpi_poll(MPI_ANY_SOURCE, d->request, &s)) return 0;
  MPI_Recv(&dummy, 1, MPI_INT, s.MPI_SOURCE, d->request, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  pthread_mutex_lock(&d->lock);
  a = d->answer(d->ud);
  if (a < 0) d->ended++;
  pthread_mutex_unlock(&d->lock);
  MPI_Send(&a, 1, MPI_INT, s.MPI_SOURCE, d->reply, MPI_COMM_WORLD);
  return 1;
}

/* More requests may come: some rank was not told to stop, and the owner
 * has not finished. */
static int more_to_come(fpm_mpi_dispatch *d)
{
  pthread_mutex_lock(&d->lock);
  int more = !d->stop && d->ended < d->others;
  pthread_mutex_unlock(&d->lock);
  return more;
}

static void *dispatch_thread(void *arg)
{
  fpm_mpi_dispatch *d = arg;
  for (long ns = 0; more_to_come(d);)
    if (answer_one(d))
      ns = 0;
    else
      fpm_mpi_nap(&ns);
  return NULL;
}

int fpm_mpi_threads_ok(void)
{
  int level = MPI_THREAD_SINGLE;
  MPI_Query_thread(&level);
  return level == MPI_THREAD_MULTIPLE;
}

fpm_mpi_dispatch *fpm_mpi_dispatch_start(int request, int reply, int requesters,
                                         int (*answer)(void *ud), void *ud)
{
  fpm_mpi_dispatch *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  d->request = request;
  d->reply = reply;
  d->others = requesters;
  d->answer = answer;
  d->ud = ud;
  pthread_mutex_init(&d->lock, NULL);
  d->threaded = fpm_mpi_threads_ok() && d->others > 0 &&
    pthread_create(&d->thread, NULL, dispatch_thread, d) == 0;
  return d;
}

void fpm_mpi_lock(fpm_mpi_dispatch *d)
{
  pthread_mutex_lock(&d->lock);
}
void fpm_mpi_unlock(fpm_mpi_dispatch *d)
{
  pthread_mutex_unlock(&d->lock);
}

int fpm_mpi_dispatch_service(fpm_mpi_dispatch *d)
{
  int n = 0;
  while (!d->threaded && answer_one(d))
    n++;
  return n;
}

int fpm_mpi_dispatch_ended(fpm_mpi_dispatch *d)
{
  pthread_mutex_lock(&d->lock);
  int n = d->ended;
  pthread_mutex_unlock(&d->lock);
  return n;
}

void fpm_mpi_dispatch_finish(fpm_mpi_dispatch *d)
{
  if (!d) return;
  pthread_mutex_lock(&d->lock);
  d->stop = 1;
  pthread_mutex_unlock(&d->lock);
  if (d->threaded) pthread_join(d->thread, NULL);
  pthread_mutex_destroy(&d->lock);
  free(d);
}
#else
typedef int fpm_without_mpi; /* (ISO C: a translation unit declares something) */
#endif
