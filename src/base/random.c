/* random.c — seeded random numbers, Latin-hypercube permutations and the
 * standard normal distribution (flexpm/random.h).
 *
 * The quantile is Acklam's rational approximation (relative error 1.15e-9)
 * refined by one Halley step on Φ(x) − p, which brings it to the accuracy
 * of erfc (about 1e-15).
 */
#include "flexpm/random.h"

#include <math.h>

uint64_t fpm_random_next(uint64_t *s)
{
  uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double fpm_random_uniform(uint64_t *s)
{
  return (double)(fpm_random_next(s) >> 11) * 0x1.0p-53;
}

void fpm_random_permutation(uint64_t *s, int *perm, int n)
{
  for (int i = 0; i < n; i++)
    perm[i] = i;
  for (int i = n - 1; i > 0; i--) {
    int j = (int)(fpm_random_next(s) % (uint64_t)(i + 1)), t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
  }
}

double fpm_normal_cdf(double x)
{
  return 0.5 * erfc(-x / sqrt(2.0));
}

/* Acklam's approximation of the quantile. */
static double acklam(double p)
{
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo || p > 1.0 - lo) {
    double q = sqrt(-2.0 * log(p < lo ? p : 1.0 - p));
    double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
      ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p < lo ? x : -x;
  }
  double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
    (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

double fpm_normal_quantile(double p)
{
  if (!(p > 0.0)) return -INFINITY;
  if (!(p < 1.0)) return INFINITY;
  double x = acklam(p);
  /* u = (Φ(x) − p) / φ(x), √(2π) = 2.5066… */
  double e = fpm_normal_cdf(x) - p, u = e * 2.5066282746310002 * exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}
