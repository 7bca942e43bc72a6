/* peaks.c — KS aggregates of the peak quantities (peaks.h). */
#include <math.h>
#include <string.h>

#include "flexpm/peaks.h"

const int fpm_peak_metric[FPM_NPEAKS] = {[FPM_PEAK_V] = FPM_M_PEAK_VOLTAGE,
                                         [FPM_PEAK_F] = FPM_M_PEAK_FORCE,
                                         [FPM_PEAK_STRESS] = FPM_M_PEAK_STRESS,
                                         [FPM_PEAK_W] = FPM_M_PEAK_DEFLECTION,
                                         [FPM_PEAK_COMP] = FPM_M_PEAK_COMPRESSION};

static void ks_init(fpm_ks *k, double rho)
{
  memset(k, 0, sizeof *k);
  k->rho = rho;
  k->shift = -INFINITY;
}

/* Add value x ≥ 0 with derivatives dx[np] (NULL: none). */
static void ks_add(fpm_ks *k, double x, const double *dx, int np)
{
  if (x > k->shift) {
    /* Rescale the sums to the new maximum so that no term exceeds 1. */
    double f = isfinite(k->shift) ? exp(k->rho * (k->shift - x)) : 0.0;
    k->sum *= f;
    for (int p = 0; p < np; p++)
      k->gsum[p] *= f;
    k->shift = x;
  }
  double wgt = exp(k->rho * (x - k->shift));
  k->sum += wgt;
  if (dx)
    for (int p = 0; p < np; p++)
      k->gsum[p] += wgt * dx[p];
  k->max = k->n ? fmax(k->max, x) : x;
  k->n++;
}

double fpm_ks_value(const fpm_ks *k)
{
  return k->n ? k->shift + log(k->sum) / k->rho : 0.0;
}

void fpm_ks_gradient(const fpm_ks *k, int np, double *g)
{
  for (int p = 0; p < np; p++)
    g[p] = k->n ? k->gsum[p] / k->sum : 0.0;
}

void fpm_peaks_init(fpm_peaks *pk, const fpm_model *m, int np)
{
  const fpm_params *p = &m->p;
  memset(pk, 0, sizeof *pk);
  pk->np = np;
  ks_init(&pk->ks[FPM_PEAK_V], p->ks_rho / p->v_max);
  ks_init(&pk->ks[FPM_PEAK_F], p->ks_rho / p->force_ref);
  ks_init(&pk->ks[FPM_PEAK_STRESS], p->ks_rho / p->stress_ref);
  ks_init(&pk->ks[FPM_PEAK_W], p->ks_rho / p->deflection_ref);
  ks_init(&pk->ks[FPM_PEAK_COMP], p->ks_rho / p->force_ref);
  for (int k = 0; k < FPM_STRESS_POINTS; k++)
    for (int j = 0; j < m->r; j++) {
      double d[4];
      fpm_shape(m->mi.gamma[j], (double)k / (FPM_STRESS_POINTS - 1), d);
      pk->d2psi[k][j] = d[2] / (m->l * m->l);
    }
}

/* Add both x and −x: KS over the pair is (1/ρ) ln Σ 2 cosh(ρ x_k), an upper
 * bound of max |x_k| that stays smooth where a sample changes sign (|x|
 * alone would put a kink at every zero crossing into the aggregate). */
static void ks_add_abs(fpm_ks *k, double x, const double *dx, int np)
{
  double neg[FPM_NDESIGN];
  for (int p = 0; p < np; p++)
    neg[p] = -dx[p];
  ks_add(k, x, np ? dx : NULL, np);
  ks_add(k, -x, np ? neg : NULL, np);
}

void fpm_peaks_add(fpm_peaks *pk, const fpm_model *m, const double *q, const fpm_inputs *u,
                   const fpm_peaks_dsample *d)
{
  const int r = m->r, np = d ? pk->np : 0;
  /* Bending stress σ = E h/2 |w''|, Euler–Bernoulli outer fibre. */
  const double eh2 = m->p.youngs_modulus * m->p.thickness / 2.0;
  double dx[FPM_NDESIGN];
  for (int i = 0; i < 3; i++) {
    /* The commanded voltage: smooth also where the patch saturates, and
     * above v_max exactly when it does. */
    for (int p = 0; p < np; p++)
      dx[p] = d->dV[p][i];
    ks_add_abs(&pk->ks[FPM_PEAK_V], u->V_cmd[i], dx, np);
    for (int p = 0; p < np; p++)
      dx[p] = d->dF[p][i];
    /* The force command after the delay, before the drive's clamp (= F in
     * the ideal PD): smooth also where the drive limits the force. */
    ks_add_abs(&pk->ks[FPM_PEAK_F], u->F_cmd[i], dx, np);
    double w = 0.0;
    for (int p = 0; p < np; p++)
      dx[p] = 0.0;
    for (int j = 0; j < r; j++) {
      w += q[FPM_Q_ETA(r, i, j)];
      for (int p = 0; p < np; p++)
        dx[p] += d->dq[p][FPM_Q_ETA(r, i, j)];
    }
    ks_add_abs(&pk->ks[FPM_PEAK_W], w, dx, np);
    if (r == 0) continue;
    for (int k = 0; k < FPM_STRESS_POINTS; k++) {
      double curv = 0.0;
      for (int p = 0; p < np; p++)
        dx[p] = 0.0;
      for (int j = 0; j < r; j++) {
        curv += pk->d2psi[k][j] * q[FPM_Q_ETA(r, i, j)];
        for (int p = 0; p < np; p++)
          dx[p] += pk->d2psi[k][j] * d->dq[p][FPM_Q_ETA(r, i, j)];
      }
      for (int p = 0; p < np; p++)
        dx[p] = eh2 * dx[p] + d->md[p].Eh2 * curv;
      ks_add_abs(&pk->ks[FPM_PEAK_STRESS], eh2 * curv, dx, np);
    }
  }
}

void fpm_peaks_add_compression(fpm_peaks *pk, const double P[3], const double (*dP)[3])
{
  double dx[FPM_NDESIGN];
  const int np = dP ? pk->np : 0;
  for (int i = 0; i < 3; i++) {
    for (int p = 0; p < np; p++)
      dx[p] = dP[p][i];
    ks_add(&pk->ks[FPM_PEAK_COMP], P[i], np ? dx : NULL, np);
  }
}
