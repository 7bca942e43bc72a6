/* vector.c — the hot operations of CVODES's serial vectors, compiled here.
 *
 * Debian's SUNDIALS 6.4.1 is built without optimization (its objects keep
 * every variable on the stack), so each element of N_VLinearSum costs about
 * 13 instructions; with the predictor's q(q+1)/2 linear sums per step, the
 * error norms and the Nordsieck updates, these operations were a third of
 * a simulation and of a sensitivity run (callgrind, docs/performance.md).
 *
 * The N_Vector interface lets an application supply its vector operations:
 * here a serial vector keeps SUNDIALS's content and every other operation,
 * and the ones below replace its own.  Each computes the same expression as
 * SUNDIALS's serial code for the same case (z = x + y, c (x + y), a x + b y,
 * ...), element by element in the same order, so results are identical to
 * the bit (tests/sens/test_vector.c).
 */
#include <math.h>

#include "clones.h"
#include "vector.h"

/* The element-wise loops also in an AVX2 version (clones.h): 4 elements an
 * instruction instead of 2, the same operations on each (no fused
 * multiply-add: ISO C mode keeps a * x + b separate), so the same bits on
 * every machine. */
#define WIDE FPM_CLONES

/* z = a x + b y for n elements, with SUNDIALS's special cases: each form
 * rounds differently (c (x + y) is not c x + c y). */
static inline __attribute__((always_inline)) void linear_sum(double a, const double *x, double b,
                                                             const double *y, double *z,
                                                             sunindextype n)
{
  sunindextype i;
  if (a == 1.0 && b == 1.0) {
    for (i = 0; i < n; i++)
      z[i] = x[i] + y[i];
  } else if (a == 1.0 && b == -1.0) {
    for (i = 0; i < n; i++)
      z[i] = x[i] - y[i];
  } else if (a == -1.0 && b == 1.0) {
    for (i = 0; i < n; i++)
      z[i] = y[i] - x[i];
  } else if (a == 1.0) {
    for (i = 0; i < n; i++)
      z[i] = b * y[i] + x[i];
  } else if (b == 1.0) {
    for (i = 0; i < n; i++)
      z[i] = a * x[i] + y[i];
  } else if (a == -1.0) {
    for (i = 0; i < n; i++)
      z[i] = b * y[i] - x[i];
  } else if (b == -1.0) {
    for (i = 0; i < n; i++)
      z[i] = a * x[i] - y[i];
  } else if (a == b) {
    for (i = 0; i < n; i++)
      z[i] = a * (x[i] + y[i]);
  } else if (a == -b) {
    for (i = 0; i < n; i++)
      z[i] = a * (x[i] - y[i]);
  } else {
    for (i = 0; i < n; i++)
      z[i] = a * x[i] + b * y[i];
  }
}

/* z = c0 x0 + Σ c_k x_k, accumulated in the order of k (x0 may be z). */
WIDE static void combination(int nv, const double *c, N_Vector *X, double *z, sunindextype n)
{
  const double *x = NV_DATA_S(X[0]);
  for (sunindextype i = 0; i < n; i++)
    z[i] = c[0] * x[i];
  for (int k = 1; k < nv; k++) {
    x = NV_DATA_S(X[k]);
    for (sunindextype i = 0; i < n; i++)
      z[i] += c[k] * x[i];
  }
}

static double wsqrsum(const double *x, const double *w, sunindextype n)
{
  double s = 0.0;
  for (sunindextype i = 0; i < n; i++) {
    double p = x[i] * w[i];
    s += p * p;
  }
  return s;
}

#define DATA(v) NV_DATA_S(v)
#define LEN(v) NV_LENGTH_S(v)

WIDE static void v_linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
  linear_sum(a, DATA(x), b, DATA(y), DATA(z), LEN(z));
}

WIDE static void v_const(sunrealtype c, N_Vector z)
{
  double *zd = DATA(z);
  for (sunindextype i = 0; i < LEN(z); i++)
    zd[i] = c;
}

WIDE static void v_scale(sunrealtype c, N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (sunindextype i = 0; i < LEN(z); i++)
    zd[i] = c * xd[i];
}

WIDE static void v_abs(N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (sunindextype i = 0; i < LEN(z); i++)
    zd[i] = fabs(xd[i]);
}

WIDE static void v_inv(N_Vector x, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (sunindextype i = 0; i < LEN(z); i++)
    zd[i] = 1.0 / xd[i];
}

WIDE static void v_add_const(N_Vector x, sunrealtype b, N_Vector z)
{
  const double *xd = DATA(x);
  double *zd = DATA(z);
  for (sunindextype i = 0; i < LEN(z); i++)
    zd[i] = xd[i] + b;
}

static sunrealtype v_min(N_Vector x)
{
  const double *xd = DATA(x);
  double m = xd[0];
  for (sunindextype i = 1; i < LEN(x); i++)
    if (xd[i] < m) m = xd[i];
  return m;
}

static sunrealtype v_wsqrsum(N_Vector x, N_Vector w)
{
  return wsqrsum(DATA(x), DATA(w), LEN(x));
}

static sunrealtype v_wrms_norm(N_Vector x, N_Vector w)
{
  return sqrt(wsqrsum(DATA(x), DATA(w), LEN(x)) / (double)LEN(x));
}

/* ---- fused operations ---------------------------------------------------- */

static int v_linear_combination(int nv, sunrealtype *c, N_Vector *X, N_Vector z)
{
  if (nv == 2)
    v_linear_sum(c[0], X[0], c[1], X[1], z);
  else
    combination(nv, c, X, DATA(z), LEN(z));
  return 0;
}

WIDE static int v_scale_add_multi(int nv, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
  const double *xd = DATA(x);
  for (int k = 0; k < nv; k++) {
    const double *yd = DATA(Y[k]);
    double *zd = DATA(Z[k]);
    for (sunindextype i = 0; i < LEN(x); i++)
      zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}

WIDE static int v_linear_sum_array(int nv, sunrealtype a, N_Vector *X, sunrealtype b, N_Vector *Y,
                                   N_Vector *Z)
{
  for (int k = 0; k < nv; k++)
    linear_sum(a, DATA(X[k]), b, DATA(Y[k]), DATA(Z[k]), LEN(Z[k]));
  return 0;
}

static int v_scale_array(int nv, sunrealtype *c, N_Vector *X, N_Vector *Z)
{
  for (int k = 0; k < nv; k++)
    v_scale(c[k], X[k], Z[k]);
  return 0;
}

static int v_const_array(int nv, sunrealtype c, N_Vector *Z)
{
  for (int k = 0; k < nv; k++)
    v_const(c, Z[k]);
  return 0;
}

static int v_wrms_norm_array(int nv, N_Vector *X, N_Vector *W, sunrealtype *nrm)
{
  for (int k = 0; k < nv; k++)
    nrm[k] = v_wrms_norm(X[k], W[k]);
  return 0;
}

/* Z[j][k] = a[j] X[k] + Y[j][k]. */
WIDE static int v_scale_add_multi_array(int nv, int ns, sunrealtype *a, N_Vector *X, N_Vector **Y,
                                        N_Vector **Z)
{
  for (int k = 0; k < nv; k++) {
    const double *xd = DATA(X[k]);
    for (int j = 0; j < ns; j++) {
      const double *yd = DATA(Y[j][k]);
      double *zd = DATA(Z[j][k]);
      for (sunindextype i = 0; i < LEN(X[k]); i++)
        zd[i] = a[j] * xd[i] + yd[i];
    }
  }
  return 0;
}

/* Z[k] = Σ_j c[j] X[j][k]; two terms are a linear sum (its special cases). */
WIDE static int v_linear_combination_array(int nv, int ns, sunrealtype *c, N_Vector **X,
                                           N_Vector *Z)
{
  for (int k = 0; k < nv; k++) {
    const double *xj;
    double *zd = DATA(Z[k]);
    if (ns == 2) {
      v_linear_sum(c[0], X[0][k], c[1], X[1][k], Z[k]);
      continue;
    }
    xj = DATA(X[0][k]);
    for (sunindextype i = 0; i < LEN(Z[k]); i++)
      zd[i] = c[0] * xj[i];
    for (int j = 1; j < ns; j++) {
      xj = DATA(X[j][k]);
      for (sunindextype i = 0; i < LEN(Z[k]); i++)
        zd[i] += c[j] * xj[i];
    }
  }
  return 0;
}

void fpm_vector_fast(N_Vector v)
{
  N_VEnableFusedOps_Serial(v, SUNTRUE);
  struct _generic_N_Vector_Ops *o = v->ops;
  o->nvlinearsum = v_linear_sum;
  o->nvconst = v_const;
  o->nvscale = v_scale;
  o->nvabs = v_abs;
  o->nvinv = v_inv;
  o->nvaddconst = v_add_const;
  o->nvmin = v_min;
  o->nvwrmsnorm = v_wrms_norm;
  o->nvwsqrsumlocal = v_wsqrsum;
  o->nvlinearcombination = v_linear_combination;
  o->nvscaleaddmulti = v_scale_add_multi;
  o->nvlinearsumvectorarray = v_linear_sum_array;
  o->nvscalevectorarray = v_scale_array;
  o->nvconstvectorarray = v_const_array;
  o->nvwrmsnormvectorarray = v_wrms_norm_array;
  o->nvscaleaddmultivectorarray = v_scale_add_multi_array;
  o->nvlinearcombinationvectorarray = v_linear_combination_array;
}
