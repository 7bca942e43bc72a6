/* dense.h — the few small dense kernels the right-hand sides and the
 * Newton systems need.
 *
 * The matrices are tiny (at most 33 × 33) and factored at every right-hand
 * side evaluation, so a plain row-major Cholesky with a relative pivot test
 * is both faster than a LAPACK call and tells a singular constraint
 * Jacobian apart from a merely ill-scaled one.  The LU is for the Newton
 * matrix of newton.c: the same algorithm as SUNDIALS's dense solver (its
 * Debian build is not optimized) and LAPACK's dgetf2 (slower than this
 * below ~30 unknowns, measured).
 */
#ifndef FPM_DENSE_H
#define FPM_DENSE_H

/* Cholesky factor A = L Lᵀ in place (lower triangle, row-major n × n).
 * Returns 0, or k + 1 when pivot k is not positive or falls below
 * rel_tol times the largest diagonal entry. */
int fpm_chol_factor(int n, double *A, double rel_tol);

/* Solve L Lᵀ x = b in place with a factor from fpm_chol_factor. */
void fpm_chol_solve(int n, const double *L, double *b);

/* The same for nb right-hand sides at once, B row-major n × nb (column k
 * is one b): each column gets the very operations, in the same order, of
 * fpm_chol_solve, so the same bits; the columns are independent, which
 * the processor overlaps (the single solve waits on each product). */
void fpm_chol_solve_multi(int n, const double *L, double *B, int nb);

/* LU factorization with partial pivoting, P A = L U in place (row-major
 * n × n, L unit lower); piv[k] is the row swapped with row k.  Returns 0,
 * or k + 1 when column k has no nonzero pivot. */
int fpm_lu_factor(int n, double *A, int *piv);

/* Solve A x = b in place with a factor from fpm_lu_factor. */
void fpm_lu_solve(int n, const double *LU, const int *piv, double *b);

/* The same for nb right-hand sides at once, B row-major n × nb: each
 * column gets the very operations of fpm_lu_solve, in its order, so the
 * same bits, and the processor overlaps the columns (for 8 columns at
 * n = 12 five times faster than 8 solves, measured). */
void fpm_lu_solve_multi(int n, const double *LU, const int *piv, double *B, int nb);

#endif
