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
 * its trajectory.  Here |x| is scaled by 10^(14 − e) to [1e14, 1e15) and
 * rounded to an integer: its 15 digits are those of %.15g.  For
 * 1e-30 ≤ |x| < 1e15 (every number of a trajectory) the scaling is done in
 * double-double with an exact table of powers, elsewhere in long double
 * (64-bit significand): the scaled value is within 1e-4 absolute of the
 * exact one, so the rounding is certain unless the fraction is within 1e-3
 * of one half; there, and outside [1e-290, 1e290] (subnormals, the
 * extremes, inf and nan), printf decides; zeros are "0" and "-0", as printf
 * prints them.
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

/* 10^k = P10_HI[k] + P10_LO[k] exactly for 0 ≤ k ≤ 44 (5^44 < 2^106): the
 * double nearest and the rest, an integer of at most 49 bits (generated with
 * exact integer arithmetic; zero to 10^22). */
static const double P10_HI[45] = {
  1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14,
  1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27, 1e28, 1e29,
  1e30, 1e31, 1e32, 1e33, 1e34, 1e35, 1e36, 1e37, 1e38, 1e39, 1e40, 1e41, 1e42, 1e43, 1e44};
static const double P10_LO[45] = {[23] = 0x1p+23,
                                  [24] = 0x1p+24,
                                  [25] = -0x1.b000000000000p+29,
                                  [26] = -0x1.1c00000000000p+32,
                                  [27] = -0x1.8c00000000000p+33,
                                  [28] = 0x1.8440000000000p+38,
                                  [29] = 0x1.f2a8000000000p+42,
                                  [30] = -0x1.215c000000000p+44,
                                  [31] = 0x1.4b26800000000p+48,
                                  [32] = -0x1.3107f00000000p+52,
                                  [33] = 0x1.82b6140000000p+55,
                                  [34] = 0x1.e363990000000p+58,
                                  [35] = 0x1.5c3c7f4000000p+61,
                                  [36] = -0x1.265a307800000p+65,
                                  [37] = 0x1.900f436a00000p+68,
                                  [38] = 0x1.e826288900000p+70,
                                  [39] = 0x1.988becaad0000p+75,
                                  [40] = -0x1.0151182a7c000p+78,
                                  [41] = -0x1.069578d46c000p+79,
                                  [42] = -0x1.29075ae130e00p+85,
                                  [43] = -0x1.cd24c665f4600p+86,
                                  [44] = -0x1.c80dbeffee2f0p+92};

/* s = a·10^k in double-double, h + l with h = a·P10_HI[k] and l its exact
 * rounding error (fma) plus a·P10_LO[k]: within 2^-100 of s relatively, far
 * inside the 1e-3 that the rounding test below leaves.  The integer part
 * of s in *r and its fraction in *f, when s lies in [1e14, 1e15); else 0. */
static int scale_dd(double a, int k, double *r, double *f)
{
  double h = a * P10_HI[k], l = fma(a, P10_HI[k], -h) + a * P10_LO[k];
  if (!(h >= 1e14 && h < 1e15)) return 0;
  double fl = floor(h), fr = (h - fl) + l; /* h − fl is exact */
  if (fr < 0.0) {
    fl -= 1.0;
    fr += 1.0;
  } else if (fr >= 1.0) {
    fl += 1.0;
    fr -= 1.0;
  }
  *r = fl;
  *f = fr;
  return fl >= 1e14 && fl < 1e15;
}

/* The 15 digits of m (with m = 10^15 carried into the exponent) laid out
 * as %.15g lays them out. */
static char *put_digits(int neg, uint64_t m, int e, char *buf)
{
  if (m == 1000000000000000u) {
    m = 100000000000000u;
    e++;
  }
  char d[15];
  for (int i = 14; i >= 0; i--, m /= 10)
    d[i] = (char)('0' + m % 10);
  layout(neg, d, 15, e, buf);
  return buf;
}

/* The fast path for 1e-30 ≤ |x| < 1e15, the numbers of a trajectory: the
 * decimal exponent from the binary one (floor(b·log10 2) is e or e − 1),
 * the scaling in double-double.  0 where it cannot decide. */
static int g15_dd(double x, double a, char *buf)
{
  int b = ilogb(a), e = (int)floor(b * 0.30102999566398120);
  for (int tries = 0; tries < 2; tries++, e++) {
    int k = 14 - e;
    if (k < 0 || k > 44) return 0;
    if (a * P10_HI[k] >= 1e15) continue;
    double r, f;
    if (!scale_dd(a, k, &r, &f) || fabs(f - 0.5) < 1e-3) return 0;
    put_digits(x < 0, (uint64_t)r + (f > 0.5), e, buf);
    return 1;
  }
  return 0;
}

char *fpm_num_g15(double x, char *buf)
{
  double a = fabs(x);
  if (a == 0.0) { /* a trajectory's idle columns: a tenth of its numbers */
    strcpy(buf, signbit(x) ? "-0" : "0");
    return buf;
  }
  if (g15_dd(x, a, buf)) return buf;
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
    return put_digits(x < 0, (uint64_t)r + (frac > 0.5L), e, buf);
  }
exact:
  snprintf(buf, FPM_NUM_LEN, "%.15g", x);
  return buf;
}
