/* sweep_spec.h — the spec of a Monte Carlo sweep (the `spec:` section of a
 * Latin-hypercube sweep file: `spec: {settling_time_max: 0.012}`) and the
 * yield of its points against it (sweep_spec.c).
 *
 * A spec key is a metric of the metric table (flexpm/metrics.h) with a
 * bound suffix, _max or _min; a point meets the spec when every spec'd
 * metric is defined and within its bound.  The yield is the fraction of
 * the evaluated points that meet it, with its Wilson score interval.
 */
#ifndef FPM_SWEEP_SPEC_H
#define FPM_SWEEP_SPEC_H

#include <cjson/cJSON.h>

#include "flexpm/metrics.h"
#include "flexpm/yaml_read.h"
#include "sweep_point.h"

/* At most one bound of each kind per metric. */
#define FPM_SPEC_MAX (2 * FPM_NMETRICS)

typedef struct {
  int metric;   /* fpm_metric_id */
  int upper;    /* 1: METRIC_max (value ≤ limit); 0: METRIC_min (value ≥ limit) */
  double limit; /* in the metric's SI unit */
} fpm_spec_item;

typedef struct {
  int n; /* 0: the sweep states no spec */
  fpm_spec_item item[FPM_SPEC_MAX];
} fpm_sweep_spec;

/* Read MAP, the `spec:` mapping of a sweep file, into S: keys METRIC_max
 * or METRIC_min of the first NMETRICS metrics (the Eq. (34) margins up to
 * the sweep's largest r), values finite numbers in the metric's unit.  A
 * spec needs a Latin hypercube (LHS): a yield is a fraction of a random
 * sample.  Errors name the file, line, column and key. */
fpm_status fpm_sweep_spec_parse(const fpm_sctx *c, const fpm_ynode *map, int lhs, int nmetrics,
                                fpm_sweep_spec *s);

/* Per-point and summary results into sweep.json J: "spec" (a list of
 * {key, metric, bound max or min, limit, unit, column}),
 * "yield" (points, meeting_spec, yield, the 95 % Wilson interval, how many
 * points fail each spec key, the key failing most) and, in each evaluated
 * point of J's "points", "meets_spec" and "out_of_spec".  ROWS are the
 * sweep's N points (those not done are left out); the spec reads column
 * opt.METRIC of C if there is one (a re-optimized sweep), else METRIC.
 * A failed point has no metrics, so it meets no spec. */
void fpm_sweep_spec_json(const fpm_sweep_spec *s, const fpm_sweep_columns_t *c,
                         const fpm_sweep_row *rows, int n, cJSON *j);

#endif
