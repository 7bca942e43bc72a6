/* test_numbers.c — fpm_num_g15 (src/base/numbers.c) against its
 * definition, snprintf's "%.15g", byte for byte: over random bit patterns of
 * every exponent, decimals of 1-17 digits, the near-ties where the 16th
 * digit is 5 (the case it hands back to printf, and their neighbours),
 * powers of ten and the values that round up to them, integers, zeros,
 * subnormals, the extremes, inf and nan. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "flexpm/numbers.h"

static long checked, mismatches;

static void check(double x)
{
  char want[64], got[FPM_NUM_LEN];
  snprintf(want, sizeof want, "%.15g", x);
  fpm_num_g15(x, got);
  checked++;
  if (strcmp(want, got) != 0 && mismatches++ < 10)
    print_error("%a: printf '%s', fpm_num_g15 '%s'\n", x, want, got);
}

static void check_around(double x)
{
  check(x);
  check(-x);
  check(nextafter(x, INFINITY));
  check(nextafter(x, -INFINITY));
}

static uint64_t rng = 0x9e3779b97f4a7c15u;
static uint64_t next(void)
{
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return rng;
}

static void test_random_bits(void **state)
{
  (void)state;
  for (long k = 0; k < 1000000; k++) {
    uint64_t b = next();
    double x;
    memcpy(&x, &b, sizeof x);
    check(x);
  }
  assert_int_equal(mismatches, 0);
}

/* uniform in [-1, 1) times 10^e, e in [-20, 6]: the magnitudes of a
 * trajectory's columns */
static void test_trajectory_range(void **state)
{
  (void)state;
  for (long k = 0; k < 1000000; k++) {
    double u = (double)(next() >> 11) * 0x1p-53 * 2.0 - 1.0;
    check(u * pow(10.0, (int)(next() % 27) - 20));
  }
  assert_int_equal(mismatches, 0);
}

static void test_decimals_and_ties(void **state)
{
  (void)state;
  char buf[64];
  for (long k = 0; k < 200000; k++) {
    int nd = 1 + (int)(next() % 17), e = (int)(next() % 61) - 30;
    uint64_t m = next() % 100000000000000000u;
    snprintf(buf, sizeof buf, "0.%0*llue%d", nd, (unsigned long long)(m % (uint64_t)pow(10, nd)),
             e);
    check_around(strtod(buf, NULL));
    /* 15 digits and a 5: a tie at 15 digits, as near as a double gets */
    unsigned long long t = next() % 1000000000000000u;
    snprintf(buf, sizeof buf, "%015llu5e%d", t, e);
    check_around(strtod(buf, NULL));
    snprintf(buf, sizeof buf, "%015llu5%llue%d", t, (unsigned long long)(next() % 1000), e);
    check_around(strtod(buf, NULL));
    snprintf(buf, sizeof buf, "%015llu4999%de%d", t, (int)(next() % 10), e);
    check_around(strtod(buf, NULL));
  }
  assert_int_equal(mismatches, 0);
}

static void test_special(void **state)
{
  (void)state;
  for (int e = -324; e <= 308; e++) {
    check_around(pow(10.0, e));
    check_around(9.999999999999995 * pow(10.0, e));
    check_around(9.9999999999999949 * pow(10.0, e));
    check_around(9.9999999999999951 * pow(10.0, e));
  }
  for (long i = 0; i < 200000; i++)
    check_around((double)i);
  for (int i = 1; i < 64; i++)
    check_around(ldexp(1.0, i) - 1.0);
  const double s[] = {0.0,
                      -0.0,
                      1e-4,
                      1e-5,
                      0.1,
                      0.2,
                      0.3,
                      1.0 / 3.0,
                      2.0 / 3.0,
                      3.141592653589793,
                      4.9e-324,
                      2.2250738585072014e-308,
                      1e-290,
                      1e290,
                      1.7976931348623157e308,
                      1e14,
                      1e15,
                      999999999999999.5,
                      99999.99999999995};
  for (size_t i = 0; i < sizeof s / sizeof s[0]; i++)
    check_around(s[i]);
  check(INFINITY);
  check(-INFINITY);
  check(NAN);
  check(-NAN);
  print_message("%ld values, %ld differ from printf\n", checked, mismatches);
  assert_int_equal(mismatches, 0);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_random_bits),
    cmocka_unit_test(test_trajectory_range),
    cmocka_unit_test(test_decimals_and_ties),
    cmocka_unit_test(test_special),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
