/* sweep_impl.h — the sweep object shared by the loader (sweep.c) and the
 * runner (sweep_run.c). */
#ifndef FPM_STUDY_SWEEP_IMPL_H
#define FPM_STUDY_SWEEP_IMPL_H

#include "flexpm/sweep.h"
#include "sweep_spec.h"

#define FPM_SWEEP_MAX_AXES 8
#define FPM_SWEEP_MAX_CASES 1000
#define FPM_SWEEP_MAX_POINTS 100000

typedef struct {
  char key[64];  /* the config key */
  char name[72]; /* its column name */
  int line, col; /* where the axis is in the sweep file */
  int ncases;    /* full factorial: the cases of this axis */
  char *label[FPM_SWEEP_MAX_CASES], *set[FPM_SWEEP_MAX_CASES];
  double value[FPM_SWEEP_MAX_CASES];
  int is_range, log_spacing, count;
  int numeric; /* every case but the rigid one is a number: warm starts chain along it */
  int rigid;   /* 1: case 0 is the rigid model (model.modes = 0) */
  double from, to;
} fpm_sweep_axis;

typedef struct {
  char *label[FPM_SWEEP_MAX_AXES], *set[FPM_SWEEP_MAX_AXES];
  double value[FPM_SWEEP_MAX_AXES];
  const char **all; /* the sweep's --set, then set[] */
  int rigid;        /* its model is rigid (model.modes = 0): cheaper to simulate */
} fpm_sweep_point;

struct fpm_sweep {
  char *name;
  char *system_path; /* absolute */
  char *study_path;  /* sweep.reoptimize, absolute, or NULL */
  int warm_start;    /* re-optimization starts from the previous point's optimum
                          along a numeric last axis (sweep_units.c) */
  int segments;      /* sweep.segments: runs the chained axis is cut into (0: the
                          default for the number of ranks) */
  int lhs;           /* 0: full factorial, 1: Latin hypercube */
  long samples;
  unsigned long seed;
  const char **cfg_sets; /* --set of the system config */
  int ncfg_sets;
  const char **study_sets; /* --set study.*, optimizer.*, problem.*: for the re-optimized study */
  int nstudy_sets;
  int study_axes; /* axes over study, optimizer or problem keys */
  int naxes;
  fpm_sweep_axis ax[FPM_SWEEP_MAX_AXES];
  int npoints;
  fpm_sweep_point *pt;
  int max_modes;       /* the largest model.modes of any point */
  fpm_sweep_spec spec; /* `spec:` of a Monte Carlo sweep (sweep_spec.c); n = 0: none */
  char *source;
};

/* The --set list of point K's re-optimized study (study.system first,
 * then the sweep's study --set, then the point's), N of them; the caller
 * frees the list and *SYSSET.  NULL when out of memory. */
const char **fpm_sweep_study_sets(const fpm_sweep *sw, int k, int *n, char **sysset);

#endif
