/* numbers.c — the shortest round-trip text of a double, and %.15g made
 * fast (flexpm/numbers.h). */
#include "flexpm/numbers.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* ---- %.15g ------------------------------------------------------------------
 * glibc prints a double exactly, in multiple precision: some 220 ns a
 * number, a third of a whole `flexpm simulate` for the 40 000 numbers of
 * its trajectory.  Here |x| is scaled by 10^(14 − e) in long double (64-bit
 * significand) to [1e14, 1e15) and rounded to an integer: its 15 digits are
 * those of %.15g.  The scaled value is within a few units of 2^-64 relative
 * (1e-4 absolute) of the exact one, so the rounding is certain unless the
 * fraction is within 1e-3 of one half; there, and outside [1e-290, 1e290]
 * (subnormals, the extremes, inf and nan), printf decides; zeros are
 * "0" and "-0", as printf prints them.
 * tests/base/test_numbers.c compares the two over millions of values. */

/* The n digits d with exponent exp, as %.{n}g prints them. */
static void layout(int neg, const char *d, int n, int exp, char *out)
{
  int last = n - 1; /* %g drops trailing zeros */
  while (last > 0 && d[last] == '0')
    last--;
  char *o = out;
  if (neg) *o++ = '-';
  if (exp < -4 || exp >= n) {
    *o++ = d[0];
    if (last > 0) {
      *o++ = '.';
      memcpy(o, d + 1, (size_t)last);
      o += last;
    }
    int ae = abs(exp); /* at least two digits, as printf */
    *o++ = 'e';
    *o++ = exp < 0 ? '-' : '+';
    if (ae >= 100) *o++ = (char)('0' + ae / 100);
    *o++ = (char)('0' + ae / 10 % 10);
    *o++ = (char)('0' + ae % 10);
    *o = '\0';
    return;
  }
  if (exp < 0) {
    *o++ = '0';
    *o++ = '.';
    for (int k = -1; k > exp; k--)
      *o++ = '0';
    memcpy(o, d, (size_t)(last + 1));
    o += last + 1;
  } else {
    memcpy(o, d, (size_t)(exp + 1));
    o += exp + 1;
    if (last > exp) {
      *o++ = '.';
      memcpy(o, d + exp + 1, (size_t)(last - exp));
      o += last - exp;
    }
  }
  *o = '\0';
}

/* 10^k in long double: exact to 10^27, correctly rounded to 10^63. */
static long double pow10l_of(int k)
{
  static const long double t[64] = {
    1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,  1e10L, 1e11L, 1e12L,
    1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L,
    1e26L, 1e27L, 1e28L, 1e29L, 1e30L, 1e31L, 1e32L, 1e33L, 1e34L, 1e35L, 1e36L, 1e37L, 1e38L,
    1e39L, 1e40L, 1e41L, 1e42L, 1e43L, 1e44L, 1e45L, 1e46L, 1e47L, 1e48L, 1e49L, 1e50L, 1e51L,
    1e52L, 1e53L, 1e54L, 1e55L, 1e56L, 1e57L, 1e58L, 1e59L, 1e60L, 1e61L, 1e62L, 1e63L};
  return k < 64 ? t[k] : powl(10.0L, k);
}

char *fpm_num_g15(double x, char *buf)
{
  double a = fabs(x);
  if (a == 0.0) { /* a trajectory's idle columns: a tenth of its numbers */
    strcpy(buf, signbit(x) ? "-0" : "0");
    return buf;
  }
  /* the bound above needs a 64-bit significand (x86's long double; 113 bits
   * elsewhere); where long double is double, printf always decides */
  if (LDBL_MANT_DIG < 64 || !(a >= 1e-290 && a <= 1e290)) goto exact;
  int e = (int)floor(log10(a));
  for (int tries = 0; tries < 2; tries++) {
    int k = 14 - e;
    long double s = k >= 0 ? (long double)a * pow10l_of(k) : (long double)a / pow10l_of(-k);
    if (s >= 1e15L) {
      e++;
      continue;
    }
    if (s < 1e14L) {
      e--;
      continue;
    }
    long double r = floorl(s), frac = s - r;
    if (fabsl(frac - 0.5L) < 1e-3L) goto exact;
    uint64_t m = (uint64_t)r + (frac > 0.5L);
    if (m == 1000000000000000u) {
      m = 100000000000000u;
      e++;
    }
    char d[15];
    for (int i = 14; i >= 0; i--, m /= 10)
      d[i] = (char)('0' + m % 10);
    layout(x < 0, d, 15, e, buf);
    return buf;
  }
exact:
  snprintf(buf, FPM_NUM_LEN, "%.15g", x);
  return buf;
}
