/* test_kernels.c — the small kernels that must give SUNDIALS's and the
 * single solves' bits exactly (white box, src/sim):
 *
 * - the multi-column solves of dense.c (fpm_chol_solve_multi,
 *   fpm_lu_solve_multi) against one fpm_chol_solve / fpm_lu_solve a column,
 *   with memcmp, for the sizes the formulations use (n = 3 … 33) and every
 *   width from 1 to 70 (the widths with a compiled constant, the others,
 *   and more than one block of columns);
 * - the vector operations of vector.c against SUNDIALS's own serial ones
 *   (both with the fused and array operations on), with memcmp, for every
 *   special case of the linear sum, in place and not, with the AVX2 and the
 *   default versions, whichever this processor runs.
 *
 * A difference in the last bit fails: the kernels are there to be faster
 * with the same results, so that every golden file stays what it is.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <nvector/nvector_serial.h>

#include "dense.h"
#include "vector.h"

static double urand(uint64_t *s)
{
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* A symmetric positive definite n × n (row-major), well away from singular. */
static void spd(int n, double *A, uint64_t *s)
{
  double *G = malloc(sizeof(double) * (size_t)(n * n));
  for (int i = 0; i < n * n; i++)
    G[i] = urand(s);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      double a = i == j ? (double)n : 0.0;
      for (int k = 0; k < n; k++)
        a += G[i * n + k] * G[j * n + k];
      A[i * n + j] = a;
    }
  free(G);
}

static const int sizes[] = {1, 3, 6, 12, 15, 24, 33};
enum { NSIZES = sizeof sizes / sizeof sizes[0], MAXW = 70 };

/* Column q of B (n × nb, row-major) solved alone must equal the multi solve. */
static void check_multi(int lu)
{
  uint64_t s = 7;
  for (int z = 0; z < NSIZES; z++) {
    const int n = sizes[z];
    double *A = malloc(sizeof(double) * (size_t)(n * n));
    int *piv = malloc(sizeof(int) * (size_t)n);
    spd(n, A, &s);
    if (lu) { /* a general matrix: pivoting must swap rows */
      for (int i = 0; i < n * n; i++)
        A[i] += 3.0 * urand(&s);
      assert_int_equal(fpm_lu_factor(n, A, piv), 0);
    } else
      assert_int_equal(fpm_chol_factor(n, A, 1e-14), 0);
    for (int nb = 1; nb <= MAXW; nb++) {
      double *B = malloc(sizeof(double) * (size_t)(n * nb)),
             *b = malloc(sizeof(double) * (size_t)n);
      double *ref = malloc(sizeof(double) * (size_t)(n * nb));
      for (int i = 0; i < n * nb; i++)
        B[i] = urand(&s);
      for (int q = 0; q < nb; q++) {
        for (int i = 0; i < n; i++)
          b[i] = B[i * nb + q];
        if (lu)
          fpm_lu_solve(n, A, piv, b);
        else
          fpm_chol_solve(n, A, b);
        for (int i = 0; i < n; i++)
          ref[i * nb + q] = b[i];
      }
      if (lu)
        fpm_lu_solve_multi(n, A, piv, B, nb);
      else
        fpm_chol_solve_multi(n, A, B, nb);
      if (memcmp(B, ref, sizeof(double) * (size_t)(n * nb)) != 0)
        fail_msg("%s multi solve, n = %d, %d columns: not the single solves' bits",
                 lu ? "LU" : "Cholesky", n, nb);
      free(B);
      free(b);
      free(ref);
    }
    free(A);
    free(piv);
  }
}

static void test_chol_multi(void **state)
{
  (void)state;
  check_multi(0);
}

static void test_lu_multi(void **state)
{
  (void)state;
  check_multi(1);
}

/* ---- vectors ------------------------------------------------------------ */

enum { NV = 5, LEN = 37 }; /* odd, so that the vector loops have a remainder */

typedef struct {
  N_Vector x[NV], y[NV], z[NV], w; /* one set with SUNDIALS's operations */
} vset;

static SUNContext ctx;

static void vset_make(vset *v, int fast)
{
  N_Vector proto = N_VNew_Serial(LEN, ctx);
  assert_non_null(proto);
  if (fast)
    fpm_vector_fast(proto);
  else
    N_VEnableFusedOps_Serial(proto, SUNTRUE);
  for (int k = 0; k < NV; k++) {
    v->x[k] = N_VClone(proto);
    v->y[k] = N_VClone(proto);
    v->z[k] = N_VClone(proto);
  }
  v->w = N_VClone(proto);
  N_VDestroy(proto);
}

static void vset_free(vset *v)
{
  for (int k = 0; k < NV; k++) {
    N_VDestroy(v->x[k]);
    N_VDestroy(v->y[k]);
    N_VDestroy(v->z[k]);
  }
  N_VDestroy(v->w);
}

/* The same random contents in both sets (z too: in-place forms read it). */
static void vset_fill(vset *a, vset *b, uint64_t *s)
{
  N_Vector *va[] = {a->x, a->y, a->z}, *vb[] = {b->x, b->y, b->z};
  for (int g = 0; g < 3; g++)
    for (int k = 0; k < NV; k++)
      for (int i = 0; i < LEN; i++)
        NV_Ith_S(va[g][k], i) = NV_Ith_S(vb[g][k], i) = urand(s) * (1.0 + 10.0 * i);
  for (int i = 0; i < LEN; i++)
    NV_Ith_S(a->w, i) = NV_Ith_S(b->w, i) = 1.0 + fabs(urand(s));
}

static void same(const vset *a, const vset *b, const char *what)
{
  for (int k = 0; k < NV; k++)
    if (memcmp(NV_DATA_S(a->z[k]), NV_DATA_S(b->z[k]), sizeof(double) * LEN) != 0)
      fail_msg("%s: vector %d is not SUNDIALS's bits", what, k);
}

static void same_num(double a, double b, const char *what)
{
  if (memcmp(&a, &b, sizeof a) != 0) fail_msg("%s: %.17g, SUNDIALS %.17g", what, a, b);
}

/* Coefficients with every special case of the linear sum. */
static const double coef[][2] = {{1, 1},      {1, -1},    {-1, 1},     {1, 0.3},
                                 {0.7, 1},    {-1, 0.3},  {0.7, -1},   {0.7, 0.7},
                                 {0.7, -0.7}, {0.7, 0.3}, {-2.5, 1e-3}};
enum { NCOEF = sizeof coef / sizeof coef[0] };

static void test_vector_ops(void **state)
{
  (void)state;
  uint64_t s = 11;
  vset F, S; /* fast, SUNDIALS */
  vset_make(&F, 1);
  vset_make(&S, 0);
  vset *v[2] = {&F, &S};
  char what[96];
  for (int c = 0; c < NCOEF; c++) {
    const double a = coef[c][0], b = coef[c][1];
    for (int place = 0; place < 3; place++) { /* z apart, z = x, z = y */
      vset_fill(&F, &S, &s);
      for (int t = 0; t < 2; t++) {
        N_Vector x = v[t]->x[0], y = v[t]->y[0];
        N_Vector z = place == 1 ? x : place == 2 ? y : v[t]->z[0];
        N_VLinearSum(a, x, b, y, z);
        if (place) N_VScale(1.0, z, v[t]->z[0]);
      }
      snprintf(what, sizeof what, "N_VLinearSum(%g, x, %g, y), form %d", a, b, place);
      same(&F, &S, what);
    }
    vset_fill(&F, &S, &s);
    for (int t = 0; t < 2; t++)
      N_VLinearSumVectorArray(NV, a, v[t]->x, b, v[t]->y, v[t]->z);
    snprintf(what, sizeof what, "N_VLinearSumVectorArray(%g, %g)", a, b);
    same(&F, &S, what);
  }
  const double cs[NV] = {0.7, -1.3, 1.0, 2e-3, -4.5};
  vset_fill(&F, &S, &s);
  for (int t = 0; t < 2; t++) {
    N_VConst(0.25, v[t]->z[0]);
    N_VScale(-0.3, v[t]->x[1], v[t]->z[1]);
    N_VAbs(v[t]->x[2], v[t]->z[2]);
    N_VInv(v[t]->x[3], v[t]->z[3]);
    N_VAddConst(v[t]->x[4], 0.125, v[t]->z[4]);
  }
  same(&F, &S, "N_VConst, N_VScale, N_VAbs, N_VInv, N_VAddConst");
  same_num(N_VMin(F.x[0]), N_VMin(S.x[0]), "N_VMin");
  same_num(N_VWrmsNorm(F.x[1], F.w), N_VWrmsNorm(S.x[1], S.w), "N_VWrmsNorm");
  same_num(N_VWSqrSumLocal(F.x[2], F.w), N_VWSqrSumLocal(S.x[2], S.w), "N_VWSqrSumLocal");
  for (int nv = 1; nv <= NV; nv++)
    for (int inplace = 0; inplace < 2; inplace++) {
      vset_fill(&F, &S, &s);
      for (int t = 0; t < 2; t++) {
        N_Vector X[NV];
        for (int k = 0; k < nv; k++)
          X[k] = v[t]->x[k];
        if (inplace) X[0] = v[t]->z[0];
        N_VLinearCombination(nv, (double *)cs, X, v[t]->z[0]);
        N_VScaleAddMulti(nv, (double *)cs, v[t]->x[0], v[t]->y, inplace ? v[t]->y : v[t]->z);
        if (inplace)
          for (int k = 1; k < nv; k++)
            N_VScale(1.0, v[t]->y[k], v[t]->z[k]);
      }
      snprintf(what, sizeof what, "N_VLinearCombination, N_VScaleAddMulti (%d, in place %d)", nv,
               inplace);
      same(&F, &S, what);
      vset_fill(&F, &S, &s);
      double nf[NV], ns[NV];
      N_VWrmsNormVectorArray(nv, F.x, F.y, nf);
      N_VWrmsNormVectorArray(nv, S.x, S.y, ns);
      for (int k = 0; k < nv; k++)
        same_num(nf[k], ns[k], "N_VWrmsNormVectorArray");
      for (int t = 0; t < 2; t++) {
        N_VScaleVectorArray(nv, (double *)cs, v[t]->x, v[t]->z);
        N_VConstVectorArray(nv, 1.5, v[t]->y);
      }
      same(&F, &S, "N_VScaleVectorArray");
    }
  /* the arrays of arrays (the sensitivities' Nordsieck updates), apart and
   * in place */
  for (int nsum = 1; nsum <= 3; nsum++)
    for (int nvec = 1; nvec <= 2; nvec++)
      for (int inplace = 0; inplace < 2; inplace++) {
        vset_fill(&F, &S, &s);
        for (int t = 0; t < 2; t++) {
          vset *u = v[t];
          N_Vector *Y[3] = {u->y, u->y + 2, u->x + 2}, *Z[3] = {u->z, u->z + 2, u->z + 3};
          N_VScaleAddMultiVectorArray(nvec, nsum, (double *)cs, u->x, Y, inplace ? Y : Z);
          N_Vector *X[3] = {inplace ? u->z : u->x, u->y, u->y + 2};
          N_VLinearCombinationVectorArray(nvec, nsum, (double *)cs, X, u->z);
        }
        snprintf(what, sizeof what,
                 "the vector-array operations (%d vectors, %d terms, in place %d)", nvec, nsum,
                 inplace);
        same(&F, &S, what);
        for (int k = 0; k < NV; k++)
          if (memcmp(NV_DATA_S(F.x[k]), NV_DATA_S(S.x[k]), sizeof(double) * LEN) ||
              memcmp(NV_DATA_S(F.y[k]), NV_DATA_S(S.y[k]), sizeof(double) * LEN))
            fail_msg("%s: an updated vector is not SUNDIALS's bits", what);
      }
  vset_free(&F);
  vset_free(&S);
}

int main(void)
{
  if (SUNContext_Create(NULL, &ctx) != 0) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_chol_multi),
    cmocka_unit_test(test_lu_multi),
    cmocka_unit_test(test_vector_ops),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  SUNContext_Free(&ctx);
  return rc;
}
