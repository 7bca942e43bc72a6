/* cases_threads.h — the cases of a robust study evaluated on the threads
 * of one process (cases_threads.c), where no mpirun shares them. */
#ifndef FPM_STUDY_CASES_THREADS_H
#define FPM_STUDY_CASES_THREADS_H

#include "flexpm/cpus.h"
#include "flexpm/study_eval.h"

typedef struct fpm_case_threads fpm_case_threads;

/* The threads that study ST on RANKS ranks evaluates its cases on: for a
 * robust study (more than one case) run by one process, the CPUs it may
 * use, at most one a case (fpm_cpus_threads); else 1 (no helper). */
int fpm_cases_threads_wanted(const fpm_study *st, int ranks);
/* Evaluate EV's cases on the calling thread and N − 1 helpers from now on
 * (fewer if not all could be started), the cases' samples on their own
 * thread; NULL with err set if none could be (or N < 2). */
fpm_case_threads *fpm_cases_threads_attach(fpm_study_eval *ev, int n, fpm_error *err);
/* The threads that evaluate a rank's share of the cases when R ranks
 * share them (cases_mpi.c): the CPUs this rank may use, at most one a case
 * of its share and FPM_MAX_THREADS. */
int fpm_cases_threads_share_wanted(const fpm_study *st, int ranks);
/* The same threads as a pool, without taking over EV's runner: the cases
 * are evaluated by fpm_cases_threads_share. */
fpm_case_threads *fpm_cases_threads_pool(fpm_study_eval *ev, int n, fpm_error *err);
/* Evaluate EV's cases first, first + stride, ... at x on the threads (the
 * calling one and its helpers) and wait for all of them. */
void fpm_cases_threads_share(fpm_case_threads *t, const double *x, int want_grad, int first,
                             int stride);
/* The threads that evaluate the cases, the calling one included (1: NULL). */
int fpm_cases_threads_count(const fpm_case_threads *t);
/* Back to one thread; the helpers joined.  NULL: nothing. */
void fpm_cases_threads_release(fpm_study_eval *ev, fpm_case_threads *t);

#endif
