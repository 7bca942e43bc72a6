/* flexpm/run.h — running an optimization study end to end: every
 * evaluation recorded in DIR/study.db (and answered from it when the
 * study is resumed, so the optimizer retraces its path without repeating
 * work), a progress line, a clean stop on interrupt, and the results
 * DIR/design.yaml and DIR/optimum.json written atomically.
 */
#ifndef FLEXPM_RUN_H
#define FLEXPM_RUN_H

#include <signal.h>
#include <stdio.h>

#include "flexpm/study.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const char *outdir;
  int resume;                       /* continue the study recorded in outdir */
  FILE *progress;                   /* progress line, or NULL for none */
  int progress_tty;                 /* 1: redraw in place ("\r"), 0: one line each */
  volatile sig_atomic_t *interrupt; /* set asynchronously to stop cleanly, or NULL */
  const char *study_path;           /* recorded for --resume */
  const char *const *sets;          /* the --set list, recorded for --resume */
  int nsets;
  const double *x0;       /* start instead of the problem's (a warm start,
                                       clipped to the bounds), or NULL */
  int ranks;              /* > 1: MPI_COMM_WORLD shares the starts of a
                                       multistart study (MPI initialized by the caller);
                                       only rank 0 records and writes */
  void (*tick)(void *ud); /* called between evaluations (a sweep's rank 0
                                       answers its other ranks there), or NULL */
  void *tick_ud;
  double startup_s; /* measured MPI start-up of this process (launch and
                                       MPI_Init; 0: serial), recorded in study.db */
} fpm_study_run_opts;

typedef struct {
  int evaluations;     /* evaluations the optimizer asked for */
  int new_evaluations; /* of these, computed (not answered from study.db) */
  int failed;          /* evaluations that failed (rejected points) */
  int interrupted;
  int feasible;
  double f_best, f_baseline;
  char solver_status[96];
  double wall_s;     /* the run, loading and MPI start-up excluded */
  double efficiency; /* parallel efficiency (1 serially), in study.db's meta */
  int threads;       /* the threads of this process that ran the starts or the cases (1: one) */
} fpm_study_outcome;

fpm_status fpm_study_run(const fpm_study *st, const fpm_study_run_opts *o, fpm_study_outcome *out,
                         fpm_error *err);

/* The study path and --set list recorded in DIR/study.db, for --resume
 * (caller frees the strings with fpm_study_resume_args_free), and the
 * working directory the study was started from (NULL if not recorded),
 * against which a relative study path and the paths inside the study
 * were given. */
typedef struct {
  char *study_path;
  char **sets;
  int nsets;
  char *cwd;
} fpm_study_resume_args;

fpm_status fpm_study_resume_args_read(const char *outdir, fpm_study_resume_args *a, fpm_error *err);
void fpm_study_resume_args_free(fpm_study_resume_args *a);

#ifdef __cplusplus
}
#endif
#endif
