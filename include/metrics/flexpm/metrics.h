/* flexpm/metrics.h — the metrics of a design: their names and units, the
 * value-and-gradient record every stage reads, and the metrics that need
 * no simulation (moving mass, the Eq. (34) margins), with gradients.
 * The trajectory metrics are computed during a run (flexpm/sim.h) from
 * the settling and peak accumulators (flexpm/settling.h, flexpm/peaks.h). */
#ifndef FLEXPM_METRICS_H
#define FLEXPM_METRICS_H

#include "flexpm/model.h"
#include "flexpm/params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  FPM_M_SETTLING_TIME,      /* [s] last entry into the band (root finding) */
  FPM_M_RESIDUAL_RMS,       /* [m] RMS of (e_x, e_y, R e_φ) over [t_f, horizon] */
  FPM_M_SETTLING_SURROGATE, /* [s] ∫₀ᵀ t |e|²/band² dt / T, smooth */
  FPM_M_PEAK_VOLTAGE,       /* [V] KS aggregate of |V_i| over the samples */
  FPM_M_PEAK_FORCE,         /* [N] KS aggregate of |F_i| */
  FPM_M_PEAK_STRESS,        /* [Pa] KS aggregate of E h/2 |w_i''(x)| */
  FPM_M_PEAK_DEFLECTION,    /* [m] KS aggregate of |w_i(l)| */
  FPM_M_PEAK_COMPRESSION,   /* [N] KS aggregate of the axial link compression at C_i */
  FPM_M_MOVING_MASS,        /* [kg] sliders, links, patches, platform */
  FPM_M_EQ34_MARGIN,        /* Eq. (34) for mode 1 (+j−1 for mode j) [1/m] */
  FPM_NMETRICS = FPM_M_EQ34_MARGIN + FPM_MAX_MODES
} fpm_metric_id;

/* The KS peak aggregates are the metrics FPM_M_FIRST_PEAK … FPM_M_LAST_PEAK. */
#define FPM_M_FIRST_PEAK FPM_M_PEAK_VOLTAGE
#define FPM_M_LAST_PEAK FPM_M_PEAK_COMPRESSION

/* Name of a metric ("settling_time", "eq34_margin_2", …). */
const char *fpm_metric_name(fpm_metric_id id);
const char *fpm_metric_unit(fpm_metric_id id);
/* Id by name, or −1. */
int fpm_metric_find(const char *name);

typedef struct {
  int defined; /* 0: no value (e.g. never settled) */
  double value;
  double exact_max;         /* for the KS aggregates: the plain maximum over the samples */
  int differentiable;       /* gradient valid (with sensitivities on) */
  char note[256];           /* why undefined / not differentiable, or a caveat */
  double grad[FPM_NDESIGN]; /* d value / d p for the sim's parameter list, in its order */
} fpm_metric;

/* Fill out->value and, for the np parameters ids[], out->grad. */
void fpm_metric_moving_mass(const fpm_model *m, const int *ids, int np, fpm_metric *out);
void fpm_metric_eq34(const fpm_model *m, int mode, const int *ids, int np, fpm_metric *out);

#ifdef __cplusplus
}
#endif
#endif
