/* flexpm/sweep.h — parameter sweeps: the same move simulated over a grid
 * (or a Latin hypercube) of config values, optionally with a design study
 * re-optimized at every point, recorded point by point.
 *
 * A sweep file names the system config, the axes and how to combine them
 * (docs/sweeps.md).  Every point is the system config with one --set per
 * axis, so a point is validated exactly like a config on the command line,
 * and all points are validated when the sweep is loaded.
 */
#ifndef FLEXPM_SWEEP_H
#define FLEXPM_SWEEP_H

#include <signal.h>
#include <stdio.h>

#include "flexpm/config.h"
#include "flexpm/study.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_sweep fpm_sweep;

/* Load a sweep file.  sets ("section.key=value") with section "sweep"
 * change the sweep's own keys; all others apply to the system config of
 * every point (before the axes). */
fpm_status fpm_sweep_load(const char *path, const char *const *sets, int nsets, fpm_sweep **out,
                          fpm_error *err);
void fpm_sweep_free(fpm_sweep *sw);

const char *fpm_sweep_name(const fpm_sweep *sw);
int fpm_sweep_npoints(const fpm_sweep *sw);
int fpm_sweep_naxes(const fpm_sweep *sw);
/* The column name of axis a (its config key, "#2" appended when two axes
 * share a key). */
const char *fpm_sweep_axis_name(const fpm_sweep *sw, int a);
/* The label of point k on axis a ("73e9", "steel", "rigid"). */
const char *fpm_sweep_point_label(const fpm_sweep *sw, int k, int a);
/* The number of point k on axis a (a material: its index in the axis;
 * the rigid case: NaN). */
double fpm_sweep_point_value(const fpm_sweep *sw, int k, int a);
/* The --set list of point k (the sweep's own config --set first). */
int fpm_sweep_point_sets(const fpm_sweep *sw, int k, const char *const **sets);
/* The system config of point k, loaded afresh (caller frees): the point's
 * --set list without the study's keys (study.*, optimizer.*, problem.*). */
fpm_status fpm_sweep_point_config(const fpm_sweep *sw, int k, fpm_config **out, fpm_error *err);

typedef struct {
  const char *outdir;
  FILE *progress;                   /* progress line, or NULL */
  int progress_tty;                 /* 1: redraw in place */
  volatile sig_atomic_t *interrupt; /* set asynchronously to stop after the point */
  int ranks;                        /* MPI ranks sharing the points (1: serial) */
  double startup_s;                 /* measured MPI start-up of this process (launch and
                                       MPI_Init; 0: serial), recorded in sweep.db */
} fpm_sweep_run_opts;

typedef struct {
  int points; /* points evaluated */
  int failed; /* of these, points whose simulation (or study) failed */
  int interrupted;
  double wall_s;
  int units;          /* units of work (docs/sweeps.md#warm-starts-and-segments) */
  int segments;       /* the runs the chained last axis was cut into (0: not chained) */
  int segments_given; /* 1: sweep.segments; 0: the default for the ranks */
  double serial_s;    /* the time on one thread, estimated from the points' own times */
  double efficiency;  /* serial_s / (threads of all ranks × wall_s) */
  int too_small;      /* the work gains less than the MPI start-up from the ranks */
  int threads;        /* the threads of this process that evaluated the units (1: one) */
} fpm_sweep_outcome;

/* Evaluate every point and write DIR/sweep.csv, DIR/sweep.db and
 * DIR/sweep.json (and DIR/points/ for re-optimized sweeps). */
fpm_status fpm_sweep_run(const fpm_sweep *sw, const fpm_sweep_run_opts *o, fpm_sweep_outcome *out,
                         fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
