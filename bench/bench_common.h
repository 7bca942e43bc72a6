/* bench_common.h — what the C benchmarks share: the median wall time of
 * repeated runs of one simulation, timed by the project's own clock
 * (fpm_clock_monotonic).  A failed run ends the benchmark with its message. */
#ifndef FLEXPM_BENCH_COMMON_H
#define FLEXPM_BENCH_COMMON_H

#include <stdio.h>
#include <stdlib.h>

#include "flexpm/clock.h"
#include "flexpm/sim.h"

#define BENCH_MAX_RUNS 1000

static inline int bench_cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The median of at least MIN_RUNS runs of S, more while MIN_S seconds have
 * not passed, at most MAX_RUNS (≤ BENCH_MAX_RUNS); the count into *nruns
 * (may be NULL).  WHO prefixes the message of a failed run. */
static inline double bench_median_run(fpm_sim *s, double min_s, int min_runs, int max_runs,
                                      const char *who, int *nruns)
{
  double t[BENCH_MAX_RUNS], start = fpm_clock_monotonic();
  fpm_error e;
  int n = 0;
  if (max_runs > BENCH_MAX_RUNS) max_runs = BENCH_MAX_RUNS;
  while (n < max_runs && (n < min_runs || fpm_clock_monotonic() - start < min_s)) {
    double t0 = fpm_clock_monotonic();
    if (fpm_sim_run(s, &e) != FPM_OK) {
      fprintf(stderr, "%s: %s\n", who, e.msg);
      exit(1);
    }
    t[n++] = fpm_clock_monotonic() - t0;
  }
  qsort(t, (size_t)n, sizeof t[0], bench_cmp);
  if (nruns) *nruns = n;
  return t[n / 2];
}

#endif
