/* dense.h — the few small dense kernels the right-hand sides need.
 *
 * The matrices are tiny (at most 33 × 33) and factored at every right-hand
 * side evaluation, so a plain row-major Cholesky with a relative pivot test
 * is both faster than a LAPACK call and tells a singular constraint
 * Jacobian apart from a merely ill-scaled one.
 */
#ifndef FPM_DENSE_H
#define FPM_DENSE_H

/* Cholesky factor A = L Lᵀ in place (lower triangle, row-major n × n).
 * Returns 0, or k + 1 when pivot k is not positive or falls below
 * rel_tol times the largest diagonal entry. */
int fpm_chol_factor(int n, double *A, double rel_tol);

/* Solve L Lᵀ x = b in place with a factor from fpm_chol_factor. */
void fpm_chol_solve(int n, const double *L, double *b);

#endif
