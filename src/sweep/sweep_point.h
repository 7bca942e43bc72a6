/* sweep_point.h — the pieces of a sweep run (sweep_run.c) that a parallel
 * runner reassembles: the column layout, one point's evaluation into a
 * fixed-size row (plain data, so that it can travel between MPI ranks as
 * bytes), recording a row, and writing the outputs. */
#ifndef FPM_STUDY_SWEEP_POINT_H
#define FPM_STUDY_SWEEP_POINT_H

#include "flexpm/clock.h"
#include "flexpm/opt.h"
#include "flexpm/recorder.h"
#include "flexpm/metrics.h"
#include "flexpm/study.h"
#include "flexpm/sweep.h"
#include "fpm_version.h"

/* Plain metrics (with min damping, stability, steps), then for a
 * re-optimized sweep the objective, feasible, evaluations, the optimal
 * variables and the optimum's metrics again. */
#define FPM_SWEEP_MAX_COLS (2 * (FPM_NMETRICS + 3) + 3 + FPM_OPT_MAX_VARS)

typedef struct {
  int n, nplain, nvars;
  const char *name[FPM_SWEEP_MAX_COLS];
  char buf[FPM_SWEEP_MAX_COLS * 48];
} fpm_sweep_columns_t;

typedef struct {
  int k;                             /* the point (0-based) */
  int done;                          /* evaluated (an interrupted sweep has gaps) */
  int failed;
  double v[FPM_SWEEP_MAX_COLS];      /* NaN: undefined */
  double x[FPM_OPT_MAX_VARS];        /* the re-optimized variables (warm start) */
  double wall_s;
  char solver[96];
  char msg[FPM_ERRMSG_LEN];
} fpm_sweep_row;

void fpm_sweep_columns(const fpm_sweep *sw, const fpm_problem_def *pb, fpm_sweep_columns_t *c);

/* Evaluate point k (re-optimizing into OUTDIR/points/NNNN, starting from
 * x0 when not NULL); a failure is recorded in the row, not returned. */
void fpm_sweep_eval_point(const fpm_sweep *sw, int k, const char *outdir, const double *x0,
                          const fpm_sweep_columns_t *c, fpm_sweep_row *row);

/* Units of work: consecutive points that one process evaluates in order,
 * because each re-optimization warm-starts from the previous point of its
 * unit (points along the last axis); without warm starts a unit is one
 * point.  Serial and parallel runs use the same units, hence the same
 * numbers. */
int fpm_sweep_nunits(const fpm_sweep *sw);
void fpm_sweep_unit(const fpm_sweep *sw, int u, int *first, int *count);

/* Evaluate unit u into rows[first … first + count − 1], calling after(row,
 * ud) after each point (NULL: none); stops before a point when *stop. */
void fpm_sweep_eval_unit(const fpm_sweep *sw, int u, const char *outdir,
                         const fpm_sweep_columns_t *c, fpm_sweep_row *rows,
                         void (*after)(fpm_sweep_row *row, void *ud), void *ud,
                         volatile sig_atomic_t *stop);

/* The columns of the sweep (loading its study, if any, for the names of the
 * variables). */
fpm_status fpm_sweep_layout(const fpm_sweep *sw, fpm_sweep_columns_t *c, fpm_error *err);

/* Create OUTDIR and OUTDIR/sweep.db (refusing an existing one), with the
 * columns and the metadata. */
fpm_status fpm_sweep_open(const fpm_sweep *sw, const char *outdir, fpm_sweep_columns_t *c,
                          fpm_recorder **rec, fpm_error *err);
fpm_status fpm_sweep_record(fpm_recorder *rec, const fpm_sweep *sw, const fpm_sweep_columns_t *c,
                            const fpm_sweep_row *row, fpm_error *err);
/* The end time into sweep.db, and sweep.csv and sweep.json from the rows
 * that are done, in point order. */
fpm_status fpm_sweep_finish(const fpm_sweep *sw, const char *outdir, const fpm_sweep_columns_t *c,
                            fpm_recorder *rec, fpm_sweep_row *rows, const fpm_sweep_outcome *out,
                            fpm_error *err);

/* Checkpoints: sweep.csv and sweep.json of the rows done so far, written
 * (atomically) as points finish, so that a sweep that is killed (mpirun
 * sends SIGKILL a second after SIGTERM), or stops in any other way, keeps
 * them.  A checkpoint is taken when at least max(0.5 s, 10 × the cost of
 * the last one) have passed, which bounds their cost to a tenth of the
 * run; its sweep.json says "interrupted" until the final write. */
typedef struct {
  double last, cost;
} fpm_sweep_ckpt;
void fpm_sweep_checkpoint(const fpm_sweep *sw, const char *outdir, const fpm_sweep_columns_t *c,
                          fpm_sweep_row *rows, const fpm_sweep_outcome *out, fpm_sweep_ckpt *ck);

/* The progress line: points done of all, failures, time, time left. */
void fpm_sweep_progress(const fpm_sweep_run_opts *o, const fpm_sweep *sw, int done, int failed,
                        double t0);

#if FPM_HAVE_MPI
/* The parallel run (sweep_mpi.c): MPI_COMM_WORLD shares the units; rank 0
 * also evaluates, records and writes. */
fpm_status fpm_sweep_run_mpi(const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                             fpm_sweep_outcome *out, fpm_error *err);
#endif

#endif
