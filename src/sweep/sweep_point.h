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
  int k;    /* the point (0-based) */
  int done; /* evaluated (an interrupted sweep has gaps) */
  int failed;
  double v[FPM_SWEEP_MAX_COLS]; /* NaN: undefined */
  double x[FPM_OPT_MAX_VARS];   /* the re-optimized variables (warm start) */
  double wall_s;
  char solver[96];
  char msg[FPM_ERRMSG_LEN];
} fpm_sweep_row;

/* ---- units of work (sweep_units.c) ------------------------------------------- */

/* A point's kind for the cost model: rigid or flexible model × plain, a
 * cold start (the first point of a re-optimized unit) or a warm start. */
#define FPM_SWEEP_KINDS 6

/* Consecutive points that one process evaluates in order, each
 * re-optimization warm-started from the previous point of its unit. */
typedef struct {
  int first, count;
  int kinds[FPM_SWEEP_KINDS]; /* its points of each kind */
  int cls;                    /* its class: the units with the same kinds */
} fpm_sweep_unit;

typedef struct {
  int first_unit;   /* a unit of the class */
  int start, count; /* its units: order[start … start + count − 1], in point order */
  int taken;        /* of these, handed out */
} fpm_sweep_class;

typedef struct {
  int chained;        /* warm starts chain along the last axis */
  int segments;       /* K: the runs each chain is cut into (0: not chained) */
  int segments_given; /* 1: sweep.segments; 0: the default for the ranks */
  int nunits;
  fpm_sweep_unit *unit;
  int *unit_of; /* the unit of each point */
  int nclasses;
  fpm_sweep_class *cls;
  int *order;
} fpm_sweep_plan;

/* The numeric cases of the chained last axis (0: the sweep is not chained). */
int fpm_sweep_chain_length(const fpm_sweep *sw);
/* The default sweep.segments for a run on `ranks` ranks (1: one rank). */
int fpm_sweep_default_segments(const fpm_sweep *sw, int ranks);
/* The units of a run on `ranks` ranks (the segments of the sweep, or
 * their default for the ranks); caller frees with fpm_sweep_plan_free. */
fpm_status fpm_sweep_plan_make(const fpm_sweep *sw, int ranks, fpm_sweep_plan *p, fpm_error *err);
void fpm_sweep_plan_free(fpm_sweep_plan *p);

/* Measured cost per kind of point: the mean wall time, with a prior that
 * counts as one observation. */
typedef struct {
  double sum[FPM_SWEEP_KINDS], n[FPM_SWEEP_KINDS];
} fpm_sweep_costs;
void fpm_sweep_costs_init(fpm_sweep_costs *c);
void fpm_sweep_costs_add(fpm_sweep_costs *c, const fpm_sweep *sw, const fpm_sweep_plan *p,
                         const fpm_sweep_row *row);
/* The estimated cost of unit u. */
double fpm_sweep_unit_cost(const fpm_sweep_plan *p, int u, const fpm_sweep_costs *c);
/* The unit not yet handed out with the largest estimated cost (the first
 * in point order among equals), or −1 when all are out. */
int fpm_sweep_plan_next(fpm_sweep_plan *p, const fpm_sweep_costs *c);

/* ---- evaluating ------------------------------------------------------------------ */

/* What a runner does around the points of a unit (any may be NULL):
 * before(k, last) before point k (last: the unit's last point), after(row)
 * once the row is filled, tick() between the evaluations of a
 * re-optimization (a parallel rank 0 answers the other ranks there). */
typedef struct {
  void (*before)(int k, int last, void *ud);
  void (*after)(fpm_sweep_row *row, void *ud);
  void (*tick)(void *ud);
  void *ud;
} fpm_sweep_hooks;

/* Evaluate unit u into rows[first … first + count − 1], in order; stops
 * before a point when *stop.  Returns the points evaluated. */
int fpm_sweep_eval_unit(const fpm_sweep *sw, const fpm_sweep_plan *p, int u, const char *outdir,
                        const fpm_sweep_columns_t *c, fpm_sweep_row *rows, const fpm_sweep_hooks *h,
                        volatile sig_atomic_t *stop);

/* ---- a run ---------------------------------------------------------------------- */

/* Checkpoints: sweep.csv and sweep.json of the rows done so far, written
 * (atomically) as points finish, so that a sweep that is killed (mpirun
 * sends SIGKILL a second after SIGTERM), or stops in any other way, keeps
 * them.  A checkpoint is taken when at least max(0.5 s, 10 × the cost of
 * the last one) have passed, which bounds their cost to a tenth of the
 * run; its sweep.json says "interrupted" until the final write. */
typedef struct {
  double last, cost;
} fpm_sweep_ckpt;

/* One run, serial or on rank 0 of a parallel one (which also evaluates),
 * and what the other ranks need of it (sw, o, plan, c, rows). */
typedef struct {
  const fpm_sweep *sw;
  const fpm_sweep_run_opts *o;
  fpm_sweep_outcome *out;
  fpm_sweep_plan plan;
  fpm_sweep_columns_t c;
  fpm_sweep_row *rows;
  fpm_recorder *rec;     /* rank 0: sweep.db */
  fpm_sweep_costs costs; /* measured per kind of point */
  fpm_sweep_ckpt ck;
  double t0;
  double own_s;  /* the points' own times: evaluated here */
  double all_s;  /*   … and on every rank */
  double idle_s; /* rank 0: asleep, waiting for the other ranks' last rows */
  int threads;   /* the threads that evaluated the units (0, 1: this one) */
  int workers;   /* rank 0: the threads of every rank (0: one a rank) */
  fpm_status st; /* the first recording failure */
  fpm_error *err;
} fpm_sweep_ctx;

/* Rank 0 or serial: the plan, the columns, the rows, OUTDIR and sweep.db
 * (refusing an existing one) with the metadata.  The other ranks of a
 * parallel run: the plan, the columns and the rows only (rank0 = 0). */
fpm_status fpm_sweep_ctx_open(fpm_sweep_ctx *x, const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                              fpm_sweep_outcome *out, int rank0, fpm_error *err);
void fpm_sweep_ctx_close(fpm_sweep_ctx *x);
/* A finished row (own: evaluated by this process): into rows[], sweep.db,
 * the costs, a checkpoint and the progress line. */
void fpm_sweep_take_row(fpm_sweep_ctx *x, const fpm_sweep_row *row, int own);
/* The end: the run's times and parallel efficiency into sweep.db, and
 * sweep.csv and sweep.json from the rows that are done, in point order. */
fpm_status fpm_sweep_finish(fpm_sweep_ctx *x);

/* ---- the units on threads (sweep_threads.c) ----------------------------------- */

/* The threads a serial run of X evaluates its units on: one a CPU the
 * process may use, at most one a unit (fpm_cpus_threads); 1 under mpirun. */
int fpm_sweep_threads_wanted(const fpm_sweep_ctx *x);
/* Evaluate X's units on the calling thread and n − 1 helpers, each taking
 * the unit not yet taken with the largest estimated cost; every row taken
 * (fpm_sweep_take_row) under one lock.  Each thread counts one CPU
 * (fpm_cpus_share): the points' own runs start no threads of theirs. */
void fpm_sweep_run_threads(fpm_sweep_ctx *x, int n);

#if FPM_HAVE_MPI
/* The parallel run (sweep_mpi.c): MPI_COMM_WORLD shares the units; rank 0
 * also evaluates, records and writes. */
fpm_status fpm_sweep_run_mpi(const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                             fpm_sweep_outcome *out, fpm_error *err);
#endif

#endif
