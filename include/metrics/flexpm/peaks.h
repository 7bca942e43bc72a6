/* peaks.h — smooth peak metrics: Kreisselmeier–Steinhauser aggregates of
 * |V_i|, |F_i|, the bending stress E h/2 |w_i''(x)| and |w_i(l)| over the
 * output samples, with their gradients.
 *
 *   KS(|x|) = c + (1/ρ_x) ln Σ_k [exp(ρ_x (x_k − c)) + exp(ρ_x (−x_k − c))],
 *   ρ_x = ks_rho / ref_x,
 *
 * is an upper bound of max_k |x_k| within ln(2N)/ρ_x, smooth in the design
 * parameters (also where a sample changes sign), and independent of the
 * shift c, which is the running maximum so that no exponential overflows.  ref_x is a fixed scale per quantity
 * (v_max, metrics.force_ref, metrics.stress_ref, metrics.deflection_ref).
 */
#ifndef FPM_PEAKS_H
#define FPM_PEAKS_H

#include "flexpm/metrics.h"
#include "flexpm/kernel.h"

#define FPM_STRESS_POINTS 21 /* evaluation points along each link */

typedef struct {
  double rho; /* [1/unit] */
  double shift, sum;
  double gsum[FPM_NDESIGN];
  double max;
  long n;
} fpm_ks;

enum { FPM_PEAK_V, FPM_PEAK_F, FPM_PEAK_STRESS, FPM_PEAK_W, FPM_PEAK_COMP, FPM_NPEAKS };

typedef struct {
  fpm_ks ks[FPM_NPEAKS];
  int np;                                         /* gradient components */
  double d2psi[FPM_STRESS_POINTS][FPM_MAX_MODES]; /* ψ_j''(ξ_k)/l² */
} fpm_peaks;

void fpm_peaks_init(fpm_peaks *pk, const fpm_model *m, int np);

/* Sample derivatives: δq (state), δF and the commanded δV per parameter,
 * NULL in plain runs. */
typedef struct {
  const double (*dq)[9 + 3 * FPM_MAX_MODES];
  const double (*dF)[3];
  const double (*dV)[3];
  const fpm_model_dot *md;
} fpm_peaks_dsample;

/* Add one output sample. */
void fpm_peaks_add(fpm_peaks *pk, const fpm_model *m, const double *q, const fpm_inputs *u,
                   const fpm_peaks_dsample *d);

/* Add the axial compressions P_i (positive when the link is pushed toward
 * its slider) of one sample, with dP[p][i] when d != NULL.  Signed: the
 * aggregate is of max P, not of |P|. */
void fpm_peaks_add_compression(fpm_peaks *pk, const double P[3], const double (*dP)[3]);

/* Metric id of each aggregate. */
extern const int fpm_peak_metric[FPM_NPEAKS];

double fpm_ks_value(const fpm_ks *k);
/* Gradient of the KS value (np components). */
void fpm_ks_gradient(const fpm_ks *k, int np, double *g);

#endif
