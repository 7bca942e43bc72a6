/* trace.h — a sampled trajectory as the reports plot it: named columns
 * (those of trajectory.csv) and rows, read from a results directory or
 * taken from a simulation run for the purpose. */
#ifndef FPM_REPORT_TRACE_H
#define FPM_REPORT_TRACE_H

#include "flexpm/sim.h"
#include "flexpm/status.h"

typedef struct {
  int ncols, nrows;
  char **name; /* ncols */
  double *v;   /* nrows × ncols, row-major */
  int has_summary;
  fpm_summary summary; /* of a run simulated here (not of a CSV file) */
} fpm_trace;

/* trajectory.csv (a header row, then numbers); the file and line of a bad
 * value are named in the error. */
fpm_status fpm_trace_read_csv(const char *path, fpm_trace *t, fpm_error *err);
/* The samples of a finished run. */
fpm_status fpm_trace_from_sim(const fpm_sim *s, fpm_trace *t, fpm_error *err);
/* Simulate params and keep the samples. */
fpm_status fpm_trace_simulate(const fpm_params *p, fpm_trace *t, fpm_error *err);
void fpm_trace_free(fpm_trace *t);

/* Column index by name, or −1. */
int fpm_trace_col(const fpm_trace *t, const char *name);
/* Column c into out (nrows), times scale. */
void fpm_trace_column(const fpm_trace *t, int c, double scale, double *out);

#endif
