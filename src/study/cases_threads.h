/* cases_threads.h — the cases of a robust study evaluated on two threads
 * of one process (cases_threads.c), where no mpirun shares them. */
#ifndef FPM_STUDY_CASES_THREADS_H
#define FPM_STUDY_CASES_THREADS_H

#include "flexpm/study_eval.h"

typedef struct fpm_case_threads fpm_case_threads;

/* The threads that study ST on RANKS ranks evaluates its cases on: 2 for a
 * robust study (more than one case) run by one process that may use two
 * CPUs or more, else 1 (no helper). */
int fpm_cases_threads_wanted(const fpm_study *st, int ranks);
/* Evaluate EV's cases on the calling thread and one more from now on, the
 * cases' samples on their own thread (no third); NULL with err set if the
 * thread could not be made. */
fpm_case_threads *fpm_cases_threads_attach(fpm_study_eval *ev, fpm_error *err);
/* Back to one thread; the helper joined.  NULL: nothing. */
void fpm_cases_threads_release(fpm_study_eval *ev, fpm_case_threads *t);

#endif
