/* test_random.c — the base layer's random numbers (src/base/random.c):
 * the normal quantile inverts Φ to 1e-14 over (1e-12, 1 − 1e-12) and
 * matches tabulated values; a permutation holds every index once; the
 * stream is the same for the same seed (the Latin hypercubes of sweeps and
 * robust studies depend on it) and its uniforms lie in [0, 1). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "flexpm/random.h"

static void test_quantile(void **state)
{
  (void)state;
  /* Φ⁻¹ of tabulated probabilities (Abramowitz & Stegun 26.2). */
  static const double p[] = {0.975, 0.95, 0.5, 0.025, 1e-10};
  static const double z[] = {1.959963984540054, 1.644853626951472, 0.0, -1.959963984540054,
                             -6.361340902404056};
  for (int i = 0; i < 5; i++)
    assert_true(fabs(fpm_normal_quantile(p[i]) - z[i]) <= 1e-13 * fmax(1.0, fabs(z[i])));
  for (double q = 1e-12; q < 1.0; q = q < 0.5 ? q * 3.7 : 1.0 - (1.0 - q) / 3.7) {
    double x = fpm_normal_quantile(q), back = fpm_normal_cdf(x);
    assert_true(fabs(back - q) <= 1e-14 * fmin(q, 1.0 - q) + 1e-16);
    if (1.0 - q < 1e-12) break;
  }
  assert_true(isinf(fpm_normal_quantile(0.0)) && isinf(fpm_normal_quantile(1.0)));
}

static void test_stream(void **state)
{
  (void)state;
  uint64_t a = 42, b = 42;
  int perm[37], seen[37] = {0};
  for (int i = 0; i < 1000; i++) {
    double u = fpm_random_uniform(&a);
    assert_true(u >= 0.0 && u < 1.0);
    assert_true(u == fpm_random_uniform(&b));
  }
  fpm_random_permutation(&a, perm, 37);
  for (int i = 0; i < 37; i++)
    seen[perm[i]]++;
  for (int i = 0; i < 37; i++)
    assert_int_equal(seen[i], 1);
  /* splitmix64 from 0: its first output, as published */
  uint64_t s = 0;
  assert_true(fpm_random_next(&s) == 0xE220A8397B1DCDAFULL);
}

int main(void)
{
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_quantile),
                                     cmocka_unit_test(test_stream)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
