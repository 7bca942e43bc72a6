/* flexpm/random.h — seeded random numbers that are the same on every
 * machine and libc (splitmix64), the permutations of a Latin hypercube,
 * and the standard normal distribution for truncated-normal draws. */
#ifndef FLEXPM_RANDOM_H
#define FLEXPM_RANDOM_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The next 64 random bits of the stream whose state is *s. */
uint64_t fpm_random_next(uint64_t *s);
/* Uniform in [0, 1), 53 bits. */
double fpm_random_uniform(uint64_t *s);
/* perm[0..n-1] a random permutation of 0..n-1 (Fisher–Yates, n − 1 draws). */
void fpm_random_permutation(uint64_t *s, int *perm, int n);

/* Φ(x), the standard normal distribution function, and its inverse on (0, 1). */
double fpm_normal_cdf(double x);
double fpm_normal_quantile(double p);

#ifdef __cplusplus
}
#endif
#endif
