/* numbers.c — the shortest round-trip text of a double (flexpm/numbers.h). */
#include "flexpm/numbers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int fpm_num_digits(double x)
{
  char buf[FPM_NUM_LEN];
  int prec;
  if (!isfinite(x)) return 17;
  for (prec = 15; prec < 17; prec++) {
    snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (strtod(buf, NULL) == x) /* ±0 print their sign: == suffices */
      break;
  }
  return prec;
}

char *fpm_num_text(double x, char *buf, size_t size)
{
  snprintf(buf, size, "%.*g", fpm_num_digits(x), x);
  return buf;
}
