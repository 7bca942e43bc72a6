/* cases_mpi.h — the cases of a robust study evaluated over MPI ranks
 * (cases_mpi.c): rank 0 drives the study and hands every evaluation's
 * cases out, round robin; the others serve until it releases them.  Built
 * only with MPI (FPM_HAVE_MPI). */
#ifndef FPM_STUDY_CASES_MPI_H
#define FPM_STUDY_CASES_MPI_H

#include "cases_threads.h"
#include "flexpm/study_eval.h"
#include "fpm_version.h"

#if FPM_HAVE_MPI
/* 1 when study ST on RANKS ranks shares its cases (a robust study of one
 * start; a multistart study shares its starts instead). */
int fpm_cases_mpi_wanted(const fpm_study *st, int ranks);
/* Collective: 1 if OK is 1 on every rank. */
int fpm_cases_mpi_all_ok(int ok);
/* rank 0: evaluate EV's cases over the RANKS ranks from now on, and
 * release the other ranks at the end. */
void fpm_cases_mpi_attach(fpm_study_eval *ev, int ranks);
void fpm_cases_mpi_release(fpm_study_eval *ev);
/* Every rank: evaluate this rank's share on the threads of T (a pool from
 * fpm_cases_threads_pool) from now on; NULL: on the calling thread. */
void fpm_cases_mpi_set_threads(fpm_case_threads *t);
/* the other ranks: evaluate their cases when rank 0 asks, until released. */
fpm_status fpm_cases_mpi_serve(fpm_study_eval *ev, fpm_error *err);
#endif

#endif
