/* run_mpi.h — the starts of a multistart study shared over MPI ranks
 * (run_mpi.c): rank 0 hands out starts on request, records every
 * evaluation (its own and those the other ranks forward) and picks the
 * best start; the others run the starts they get and forward their
 * evaluations.  Built only with MPI (FPM_HAVE_MPI). */
#ifndef FPM_STUDY_RUN_MPI_H
#define FPM_STUDY_RUN_MPI_H

#include "flexpm/opt.h"
#include "flexpm/recorder.h"
#include "fpm_version.h"

#if FPM_HAVE_MPI
typedef struct fpm_study_mpi fpm_study_mpi;

/* rank 0 passes every forwarded evaluation to record(c, ud), and calls
 * idle(ud) (if not NULL) once when its own starts are done and it waits
 * for the others'; it answers the requests for starts of `requesters`
 * threads on the other ranks (one a rank without threads). */
fpm_study_mpi *fpm_study_mpi_create(int n, int m, int nstarts, int requesters,
                                    void (*record)(const fpm_case *c, void *ud),
                                    void (*idle)(void *ud), void *ud);
void fpm_study_mpi_free(fpm_study_mpi *M);

/* rank 0: handle what has arrived (evaluations, requests for starts);
 * call it between evaluations. */
void fpm_study_mpi_service(fpm_study_mpi *M);
/* the other ranks: send one evaluation to rank 0. */
void fpm_study_mpi_forward(fpm_study_mpi *M, const fpm_case *c);

fpm_opt_scheduler fpm_study_mpi_scheduler(fpm_study_mpi *M);
/* rank 0: the seconds it slept waiting for the other ranks' last starts,
 * after its own and the baseline: idle, not work a serial run does. */
double fpm_study_mpi_waited(const fpm_study_mpi *M);

/* Every rank's status before the starts are shared (the largest), so
 * that no rank waits for one that could not start. */
fpm_status fpm_study_mpi_agree(fpm_status s);
#endif

#endif
