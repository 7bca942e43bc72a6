/* dense.c — row-major Cholesky and LU factorizations and solves (see dense.h). */
#include <math.h>

#include "dense.h"

int fpm_chol_factor(int n, double *A, double rel_tol)
{
  double dmax = 0.0;
  for (int i = 0; i < n; i++)
    if (A[i * n + i] > dmax) dmax = A[i * n + i];
  for (int j = 0; j < n; j++) {
    double d = A[j * n + j];
    for (int k = 0; k < j; k++)
      d -= A[j * n + k] * A[j * n + k];
    if (!(d > rel_tol * dmax)) return j + 1;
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

void fpm_chol_solve_multi(int n, const double *L, double *B, int nb)
{
  for (int i = 0; i < n; i++) {
    double *Bi = B + i * nb;
    for (int k = 0; k < i; k++) {
      const double l = L[i * n + k], *Bk = B + k * nb;
      for (int c = 0; c < nb; c++)
        Bi[c] -= l * Bk[c];
    }
    for (int c = 0; c < nb; c++)
      Bi[c] /= L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double *Bi = B + i * nb;
    for (int k = i + 1; k < n; k++) {
      const double l = L[k * n + i], *Bk = B + k * nb;
      for (int c = 0; c < nb; c++)
        Bi[c] -= l * Bk[c];
    }
    for (int c = 0; c < nb; c++)
      Bi[c] /= L[i * n + i];
  }
}

int fpm_lu_factor(int n, double *A, int *piv)
{
  for (int k = 0; k < n; k++) {
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
    piv[k] = p;
    if (A[p * n + k] == 0.0) return k + 1;
    if (p != k)
      for (int j = 0; j < n; j++) {
        double t = A[k * n + j];
        A[k * n + j] = A[p * n + j];
        A[p * n + j] = t;
      }
    const double inv = 1.0 / A[k * n + k];
    for (int i = k + 1; i < n; i++) {
      double l = A[i * n + k] * inv;
      A[i * n + k] = l;
      for (int j = k + 1; j < n; j++)
        A[i * n + j] -= l * A[k * n + j];
    }
  }
  return 0;
}

void fpm_lu_solve(int n, const double *LU, const int *piv, double *b)
{
  for (int k = 0; k < n; k++)
    if (piv[k] != k) {
      double t = b[k];
      b[k] = b[piv[k]];
      b[piv[k]] = t;
    }
  for (int i = 1; i < n; i++) {
    double s = b[i];
    for (int k = 0; k < i; k++)
      s -= LU[i * n + k] * b[k];
    b[i] = s;
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int k = i + 1; k < n; k++)
      s -= LU[i * n + k] * b[k];
    b[i] = s / LU[i * n + i];
  }
}

void fpm_lu_solve_multi(int n, const double *LU, const int *piv, double *B, int nb)
{
  for (int k = 0; k < n; k++)
    if (piv[k] != k) {
      double *a = B + k * nb, *b = B + piv[k] * nb;
      for (int c = 0; c < nb; c++) {
        double t = a[c];
        a[c] = b[c];
        b[c] = t;
      }
    }
  for (int i = 1; i < n; i++) {
    double *Bi = B + i * nb;
    for (int k = 0; k < i; k++) {
      const double l = LU[i * n + k], *Bk = B + k * nb;
      for (int c = 0; c < nb; c++)
        Bi[c] -= l * Bk[c];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double *Bi = B + i * nb;
    for (int k = i + 1; k < n; k++) {
      const double u = LU[i * n + k], *Bk = B + k * nb;
      for (int c = 0; c < nb; c++)
        Bi[c] -= u * Bk[c];
    }
    for (int c = 0; c < nb; c++)
      Bi[c] /= LU[i * n + i];
  }
}
