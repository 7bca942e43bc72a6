/* flexpm/mpi_work.h — what the parallel runs share (multistart studies,
 * study/run_mpi.c; sweeps, sweep/sweep_mpi.c): waiting for a message
 * without spinning, and a dispatcher on rank 0 that answers the other
 * ranks' requests for work at once while rank 0 computes.
 *
 * Rank 0 computes too, and between its evaluations it can only answer as
 * often as they end (0.1 to 1 s for a sensitivity run); a rank asking for
 * its next unit of work then waits for that.  With MPI_THREAD_MULTIPLE the
 * dispatcher is a thread that polls for requests every millisecond or
 * less; without, fpm_mpi_dispatch_service answers them from the caller's
 * thread wherever it is called.  A blocking MPI receive spins in Open MPI,
 * taking a core from the ranks that compute, so every wait here polls and
 * sleeps.
 *
 * Built only with MPI (FPM_HAVE_MPI).
 */
#ifndef FLEXPM_MPI_WORK_H
#define FLEXPM_MPI_WORK_H

#include "fpm_version.h"

#if FPM_HAVE_MPI
#include <mpi.h>

/* A message (source, tag; MPI_ANY_* allowed) is waiting: 1 and its status. */
int fpm_mpi_poll(int source, int tag, MPI_Status *st);
/* Sleep between polls: *ns (0 at first: 50 µs), doubled up to 1 ms; the
 * seconds it slept, measured (rank 0's waits for the others are taken out
 * of the one-rank estimate of the parallel efficiency). */
double fpm_mpi_nap(long *ns);
/* A rank other than 0: ask rank 0 for work (an int with tag `request`)
 * and wait for its answer (an int with tag `reply`, fpm_mpi_dispatch). */
int fpm_mpi_ask(int request, int reply);

/* 1 if every thread may call MPI (MPI_THREAD_MULTIPLE was provided): the
 * dispatcher's thread, and a rank's threads that ask for their own work. */
int fpm_mpi_threads_ok(void);

typedef struct fpm_mpi_dispatch fpm_mpi_dispatch;

/* Rank 0: answer every request (an int with tag `request`) from the
 * `requesters` askers on the other ranks (a rank whose threads ask each for
 * themselves counts once a thread) with answer(ud) (an int with tag
 * `reply`; negative: no more work, after which that asker asks no more).
 * answer runs under the dispatcher's lock, which the caller takes
 * (fpm_mpi_lock) around anything answer reads that it changes.  NULL when
 * out of memory. */
fpm_mpi_dispatch *fpm_mpi_dispatch_start(int request, int reply, int requesters,
                                         int (*answer)(void *ud), void *ud);
void fpm_mpi_lock(fpm_mpi_dispatch *d);
void fpm_mpi_unlock(fpm_mpi_dispatch *d);
/* Without a thread: answer the requests that are waiting, and return how
 * many (with one, a no-op: 0).  Call it between evaluations. */
int fpm_mpi_dispatch_service(fpm_mpi_dispatch *d);
/* The requesters (ranks, or their threads) told there is no more work. */
int fpm_mpi_dispatch_ended(fpm_mpi_dispatch *d);
/* Stop answering and free the dispatcher: once the owner has all it waits
 * for (every rank told to stop, or a failure that ends the run). */
void fpm_mpi_dispatch_finish(fpm_mpi_dispatch *d);
#endif

#endif
