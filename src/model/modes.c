/* modes.c — pinned–free assumed modes of Eq. (14) and their integrals.
 *
 * The integrals are computed by Gauss–Legendre quadrature instead of being
 * assumed diagonal: with the paper's γ_j = (j + ¼)π the shapes are only
 * nearly orthogonal (docs/model.md §2).
 */
#include <math.h>

#include "flexpm/kernel.h"

#define QUAD_PANELS 8
#define QUAD_POINTS 16

double fpm_gamma(fpm_gamma_kind kind, int j)
{
  double g = (j + 0.25) * FPM_PI;
  if (kind == FPM_GAMMA_PAPER) return g;
  /* Newton on f(γ) = sin γ − cos γ tanh γ, whose roots are tan γ = tanh γ;
   * (j + ¼)π is within 1e-3 of the root for every j ≥ 1. */
  for (int it = 0; it < 50; it++) {
    double th = tanh(g), sech2 = 1.0 - th * th;
    double f = sin(g) - cos(g) * th;
    double df = cos(g) + sin(g) * th - cos(g) * sech2;
    double step = f / df;
    g -= step;
    if (fabs(step) < 1e-15 * g) break;
  }
  return g;
}

void fpm_shape(double gamma, double xi, double d[4])
{
  /* sinh(γξ)/sinh γ and cosh(γξ)/sinh γ written with decaying exponentials,
   * so that they stay finite for the high modes (sinh 26 ≈ 1e11). */
  double e1 = exp(gamma * (xi - 1.0));
  double e2 = exp(-2.0 * gamma * xi);
  double den = 1.0 - exp(-2.0 * gamma);
  double sh = e1 * (1.0 - e2) / den;
  double ch = e1 * (1.0 + e2) / den;
  double sg = sin(gamma), k = 1.0 / (2.0 * sg);
  double s = sin(gamma * xi), c = cos(gamma * xi);
  d[0] = k * (s + sg * sh);
  d[1] = k * gamma * (c + sg * ch);
  d[2] = k * gamma * gamma * (-s + sg * sh);
  d[3] = k * gamma * gamma * gamma * (-c + sg * ch);
}

/* Gauss–Legendre nodes and weights on [−1, 1] by Newton on P_n. */
static void gauss_legendre(int n, double *x, double *w)
{
  for (int i = 0; i < (n + 1) / 2; i++) {
    double z = cos(FPM_PI * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; it++) {
      double p0 = 1.0, p1 = 0.0;
      for (int k = 1; k <= n; k++) {
        double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
      }
      dp = n * (z * p0 - p1) / (z * z - 1.0);
      double dz = p0 / dp;
      z -= dz;
      if (fabs(dz) < 1e-16) break;
    }
    x[i] = -z;
    x[n - 1 - i] = z;
    w[i] = w[n - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

void fpm_mode_integrals_compute(fpm_gamma_kind kind, int r, fpm_mode_integrals *mi)
{
  double gx[QUAD_POINTS], gw[QUAD_POINTS];
  gauss_legendre(QUAD_POINTS, gx, gw);
  *mi = (fpm_mode_integrals){.r = r};
  for (int j = 0; j < r; j++)
    mi->gamma[j] = fpm_gamma(kind, j + 1);

  double h = 1.0 / QUAD_PANELS;
  for (int pnl = 0; pnl < QUAD_PANELS; pnl++) {
    for (int q = 0; q < QUAD_POINTS; q++) {
      double xi = h * (pnl + 0.5 * (gx[q] + 1.0)), wq = 0.5 * h * gw[q];
      double d[FPM_MAX_MODES][4];
      for (int j = 0; j < r; j++)
        fpm_shape(mi->gamma[j], xi, d[j]);
      for (int j = 0; j < r; j++) {
        mi->e[j] += wq * d[j][0];
        mi->f[j] += wq * xi * d[j][0];
        for (int k = 0; k < r; k++) {
          mi->Mhat[j][k] += wq * d[j][0] * d[k][0];
          mi->Khat[j][k] += wq * d[j][2] * d[k][2];
        }
      }
    }
  }
}
