/* dense.c — row-major Cholesky factorization and solve (see dense.h). */
#include <math.h>

#include "dense.h"

int fpm_chol_factor(int n, double *A, double rel_tol)
{
  double dmax = 0.0;
  for (int i = 0; i < n; i++)
    if (A[i * n + i] > dmax)
      dmax = A[i * n + i];
  for (int j = 0; j < n; j++) {
    double d = A[j * n + j];
    for (int k = 0; k < j; k++)
      d -= A[j * n + k] * A[j * n + k];
    if (!(d > rel_tol * dmax))
      return j + 1;
    d = sqrt(d);
    A[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      double s = A[i * n + j];
      for (int k = 0; k < j; k++)
        s -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = s / d;
    }
  }
  return 0;
}

void fpm_chol_solve(int n, const double *L, double *b)
{
  for (int i = 0; i < n; i++) {
    double s = b[i];
    for (int k = 0; k < i; k++)
      s -= L[i * n + k] * b[k];
    b[i] = s / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int k = i + 1; k < n; k++)
      s -= L[k * n + i] * b[k];
    b[i] = s / L[i * n + i];
  }
}
