/* starts_threads.h — the starts of a multistart study on the threads of one
 * process (starts_threads.c), where no mpirun shares them: how many
 * threads, and the serial run's numbering of the evaluations in study.db. */
#ifndef FPM_STUDY_STARTS_THREADS_H
#define FPM_STUDY_STARTS_THREADS_H

#include "flexpm/recorder.h"
#include "flexpm/study.h"

/* The threads that study ST on RANKS ranks runs its starts on: for a
 * multistart study of a reentrant algorithm (fpm_opt_reentrant) run by one
 * process whose cases do not take the threads already (cases_threads.h),
 * one thread a CPU, at most one a start (fpm_cpus_threads); else 1. */
int fpm_starts_threads_wanted(const fpm_study *st, int ranks);

/* The evaluations of a run in the order they arrived, each with its start,
 * its place in that start and its row of study.db (stored or, for one
 * answered from study.db, found: a resumed run numbers the rows of the
 * run it continues too; 0: none). */
typedef struct fpm_start_order fpm_start_order;

fpm_start_order *fpm_start_order_new(void);
void fpm_start_order_free(fpm_start_order *o);
/* Note evaluation SEQ (0, 1, …) of start K; 0, or −1 out of memory. */
int fpm_start_order_add(fpm_start_order *o, int k, long seq, long row);
/* Number the rows as a serial run numbers them: the evaluations in the
 * order of (k, seq), the first one FIRST; a row that answered several
 * (the same point twice) keeps the first number. */
fpm_status fpm_start_order_apply(const fpm_start_order *o, long first, fpm_recorder *rec,
                                 fpm_error *err);

#endif
