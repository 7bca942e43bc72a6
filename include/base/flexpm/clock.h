/* flexpm/clock.h — the one clock of flexpm: elapsed time for progress and
 * benchmarks, and the UTC time stamps of results and reports. */
#ifndef FLEXPM_CLOCK_H
#define FLEXPM_CLOCK_H

#include <stddef.h>
#include <time.h>

#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ISO 8601 (study.db, sweep.db) and the reports' form. */
#define FPM_CLOCK_ISO "%Y-%m-%dT%H:%M:%SZ"
#define FPM_CLOCK_REPORT "%Y-%m-%d %H:%M:%S UTC"

/* Seconds of a monotonic clock (differences only). */
double fpm_clock_monotonic(void);

/* The time a reproducible output is stamped with: SOURCE_DATE_EPOCH when
 * it is set (seconds since 1970 as a plain decimal integer, up to the end
 * of year 9999), the current time otherwise.  A malformed or out-of-range
 * value is an error (FPM_ERR_CONFIG) that names the variable. */
fpm_status fpm_clock_epoch(time_t *t, fpm_error *err);

/* T as UTC in strftime format FMT into buf (size ≥ 32). */
void fpm_clock_utc(time_t t, const char *fmt, char *buf, size_t size);

#ifdef __cplusplus
}
#endif
#endif
