/* report_impl.h — what the report writers for simulations, optimizations,
 * sweeps and the paper reproduction share: reading result files, the
 * metrics as a reader sees them (units, "never"), and provenance. */
#ifndef FPM_REPORT_IMPL_H
#define FPM_REPORT_IMPL_H

#include <cjson/cJSON.h>

#include "flexpm/config.h"
#include "flexpm/csv.h"
#include "flexpm/status.h"
#include "doc.h"
#include "plots.h"
#include "trace.h"

/* DIR/NAME parsed as JSON (the file is named in the error). */
fpm_status fpm_rp_read_json(const char *dir, const char *name, cJSON **out, fpm_error *err);
/* A result file that cannot be read or parsed is bad input to a report
 * (exit 2), not a failed run: FPM_ERR_IO from a reader becomes
 * FPM_ERR_CONFIG; writing the report keeps FPM_ERR_IO (exit 1). */
fpm_status fpm_rp_input(fpm_status st, fpm_error *err);
/* 1 if DIR/NAME exists. */
int fpm_rp_exists(const char *dir, const char *name);
/* A number (NaN if missing or null) or a string ("" if missing) of o. */
double fpm_rp_num(const cJSON *o, const char *key);
const char *fpm_rp_str(const cJSON *o, const char *key);

/* A metric in its reader's unit: "38.05 ms", "never", "0.74 µm".  unit
 * gets the unit alone when not NULL. */
void fpm_rp_metric_text(const char *metric, double v, char *buf, size_t size);
/* The metrics of a design that a summary table shows, in order. */
extern const char *const fpm_rp_summary_metrics[];
extern const int fpm_rp_nsummary_metrics;
/* The factor from a metric's SI value to its reader's unit (1e3 for
 * settling_time in ms), and that unit ("" for none) into *unit if not
 * NULL. */
double fpm_rp_metric_scale(const char *metric, const char **unit);
/* "Settling time [ms]" for a metric name. */
const char *fpm_rp_metric_label(const char *metric);

/* A table of metric values of several designs (columns), with the change
 * of the last against the first in percent. */
void fpm_rp_metric_table(fpm_doc *d, const char *const *metrics, int nm, const char *const *design,
                         const double *const *values, int nd);

/* Provenance: version, the report's date (SOURCE_DATE_EPOCH if set, for
 * reproducible files), a table of settings rows (pairs), then each text
 * folded away. */
void fpm_rp_provenance(fpm_doc *d, const char *const *settings, int nsettings,
                       const char *const *text_titles, const char *const *texts, int ntexts);

/* The integrator and model settings of p as provenance rows (setting,
 * value); returns the row count (FPM_RP_SOLVER_ROWS). */
enum { FPM_RP_SOLVER_ROWS = 4 };
int fpm_rp_solver_rows(const fpm_params *p, char cells[][2][128]);

/* How a run on several MPI ranks was shared, as a provenance row
 * (setting, value), from the meta table of DIR/DB (study.db or sweep.db):
 * ranks, wall time, parallel efficiency and the one-rank estimate it rests
 * on, MPI start-up.  0 for a serial run or a database without the record
 * (a run of an older flexpm), else 1. */
int fpm_rp_parallel_row(const char *dir, const char *db, char cells[2][256]);

/* Simulate a config file with its sets and keep the trace
 * (and the params, if p is not NULL). */
fpm_status fpm_rp_simulate_file(const char *path, const char *const *sets, int nsets, fpm_trace *t,
                                fpm_params *p, fpm_error *err);

/* The front of a sweep of one problem key re-optimized at every point
 * (report_front.c), as its figure draws it, row by row of sweep.csv:
 *   FPM_FRONT_CONSTRAINT (axis problem.constraints.KEY): x the limit, y the
 *     optimal objective f*, slope the price d(f*)/d(limit) of optimum.json;
 *   FPM_FRONT_WEIGHTS (axis problem.objective.METRIC.weight): x the
 *     residual [µm], y the settling surrogate [ms], slope the
 *     −(w_R/s_R)/(w_S/s_S) of the point's weights [ms/µm].
 * NaN where a point has no value. */
typedef enum { FPM_FRONT_NONE, FPM_FRONT_CONSTRAINT, FPM_FRONT_WEIGHTS } fpm_front_kind;
typedef struct {
  fpm_front_kind kind; /* NONE: the sweep is no front */
  const char *key;     /* the problem key ("constraints.voltage_max"), in SJ */
  int n;
  double *x, *y, *slope;
} fpm_front;
fpm_status fpm_front_data(const char *dir, const cJSON *sj, const fpm_csv *t, fpm_front *fr,
                          fpm_error *err);
void fpm_front_free(fpm_front *fr);

/* The Pareto front of a sweep of one problem key re-optimized at every
 * point (report_front.c); nothing for other sweeps.  T is sweep.csv. */
fpm_status fpm_report_front(fpm_doc *d, const char *dir, const cJSON *sj, const fpm_csv *t,
                            fpm_error *err);

/* The yield of a Monte Carlo sweep against the spec its sweep file states
 * (report_yield.c), with the distribution of each spec'd metric, the
 * settling time and the residual; nothing for a sweep without a spec.
 * T is sweep.csv. */
fpm_status fpm_report_yield(fpm_doc *d, const cJSON *sj, const fpm_csv *t, fpm_error *err);

/* The report of each kind of results directory. */
/* The robustness section of a robust study (optimum.json O with
 * `robust`); nothing for a nominal study. */
fpm_status fpm_report_robust(fpm_doc *d, const cJSON *o, fpm_error *err);

fpm_status fpm_report_simulation(const char *dir, const char *html, fpm_error *err);
fpm_status fpm_report_optimization(const char *dir, const char *html, fpm_error *err);
fpm_status fpm_report_sweep(const char *dir, const char *html, fpm_error *err);

#endif
