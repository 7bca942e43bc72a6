/* clock.c — monotonic seconds and UTC stamps (flexpm/clock.h). */
#include "flexpm/clock.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 9999-12-31T23:59:59Z: the last second strftime's %Y prints in 4 digits. */
#define FPM_EPOCH_MAX 253402300799LL

double fpm_clock_monotonic(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

fpm_status fpm_clock_epoch(time_t *t, fpm_error *err)
{
  const char *sde = getenv("SOURCE_DATE_EPOCH");
  if (!sde) {
    *t = time(NULL);
    return FPM_OK;
  }
  char *end = NULL;
  errno = 0;
  long long e = isdigit((unsigned char)sde[0]) ? strtoll(sde, &end, 10) : -1;
  if (!end || *end != '\0' || errno == ERANGE || e < 0 || e > FPM_EPOCH_MAX)
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "SOURCE_DATE_EPOCH = '%.40s%s': expected a whole number of seconds "
                         "since 1970-01-01 from 0 to %lld (9999-12-31T23:59:59Z)",
                         sde, strlen(sde) > 40 ? "..." : "", FPM_EPOCH_MAX);
  *t = (time_t)e;
  return FPM_OK;
}

void fpm_clock_utc(time_t t, const char *fmt, char *buf, size_t size)
{
  struct tm tm;
  if (!gmtime_r(&t, &tm) || strftime(buf, size, fmt, &tm) == 0) snprintf(buf, size, "unknown time");
}
