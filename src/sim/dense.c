/* dense.c — row-major Cholesky and LU factorizations and solves (see dense.h). */
#include <math.h>

#include "clones.h"
#include "dense.h"

enum { ROW_MAX = 32 }; /* the widest block of columns solved together */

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

/* Row i of B (nb columns) minus sum over k of coef[k * cs] times row k, for
 * k from k0 up to k1 (exclusive), then divided by d unless d is 1: each
 * entry's products subtracted in the order of k, as the single solves do,
 * in a copy that the compiler can keep in registers (B's rows may alias as
 * far as it knows, so in place it reloads and stores each entry at every
 * k).  Inlined with a constant nb for the common sizes; the two multi
 * solves also have an AVX2 clone (4 columns an instruction, no FMA: the
 * same bits). */
static inline __attribute__((always_inline)) void row_update(double *B, int ld, int nb, int i,
                                                             const double *coef, int cs, int k0,
                                                             int k1, double d)
{
  double acc[ROW_MAX], *Bi = B + i * ld;
  for (int c = 0; c < nb; c++)
    acc[c] = Bi[c];
  for (int k = k0; k < k1; k++) {
    const double l = coef[k * cs], *Bk = B + k * ld;
    for (int c = 0; c < nb; c++)
      acc[c] -= l * Bk[c];
  }
  if (d != 1.0)
    for (int c = 0; c < nb; c++)
      acc[c] /= d;
  for (int c = 0; c < nb; c++)
    Bi[c] = acc[c];
}

static inline __attribute__((always_inline)) void chol_solve_multi_n(int n, const double *L,
                                                                     double *B, int ld, int nb)
{
  for (int i = 0; i < n; i++)
    row_update(B, ld, nb, i, L + i * n, 1, 0, i, L[i * n + i]);
  for (int i = n - 1; i >= 0; i--)
    row_update(B, ld, nb, i, L + i, n, i + 1, n, L[i * n + i]);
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

static inline __attribute__((always_inline)) void lu_solve_multi_n(int n, const double *LU,
                                                                   const int *piv, double *B,
                                                                   int ld, int nb)
{
  for (int k = 0; k < n; k++)
    if (piv[k] != k) {
      double *a = B + k * ld, *b = B + piv[k] * ld;
      for (int c = 0; c < nb; c++) {
        double t = a[c];
        a[c] = b[c];
        b[c] = t;
      }
    }
  for (int i = 1; i < n; i++)
    row_update(B, ld, nb, i, LU + i * n, 1, 0, i, 1.0);
  for (int i = n - 1; i >= 0; i--)
    row_update(B, ld, nb, i, LU + i * n, 1, i + 1, n, LU[i * n + i]);
}

/* Each block of at most ROW_MAX columns on its own (the columns are
 * independent), the common widths with a constant width. */
#define WIDTHS(call)                                                                               \
  switch (w) {                                                                                     \
  case 2: call(2); break;                                                                          \
  case 3: call(3); break;                                                                          \
  case 4: call(4); break;                                                                          \
  case 5: call(5); break;                                                                          \
  case 6: call(6); break;                                                                          \
  case 7: call(7); break;                                                                          \
  case 8: call(8); break;                                                                          \
  case 9: call(9); break;                                                                          \
  case 10: call(10); break;                                                                        \
  case 11: call(11); break;                                                                        \
  case 12: call(12); break;                                                                        \
  default: call(w);                                                                                \
  }

/* The clones (clones.h) are static, called from the exported functions:
 * clang 14 emits the resolver of a target_clones function only where it is
 * used. */
#define CLONES FPM_CLONES

CLONES static void lu_solve_multi(int n, const double *LU, const int *piv, double *B, int nb)
{
  for (int c0 = 0; c0 < nb; c0 += ROW_MAX) {
    const int w = nb - c0 < ROW_MAX ? nb - c0 : ROW_MAX;
#define LU_W(k) lu_solve_multi_n(n, LU, piv, B + c0, nb, k)
    WIDTHS(LU_W)
#undef LU_W
  }
}

CLONES static void chol_solve_multi(int n, const double *L, double *B, int nb)
{
  for (int c0 = 0; c0 < nb; c0 += ROW_MAX) {
    const int w = nb - c0 < ROW_MAX ? nb - c0 : ROW_MAX;
#define CHOL_W(k) chol_solve_multi_n(n, L, B + c0, nb, k)
    WIDTHS(CHOL_W)
#undef CHOL_W
  }
}

void fpm_lu_solve_multi(int n, const double *LU, const int *piv, double *B, int nb)
{
  lu_solve_multi(n, LU, piv, B, nb);
}

void fpm_chol_solve_multi(int n, const double *L, double *B, int nb)
{
  chol_solve_multi(n, L, B, nb);
}
