/* flexpm/sens.h — design parameters, the metrics of a design, and their
 * gradients.
 *
 * A design parameter is named once, by its config key ("pzt.a1"), in one
 * table (src/sens/design.c) that also says how it enters the model's
 * derived constants (link mass, EI, PZT moment per volt, ψ at the patch
 * ends …).  Optimizers, --set, gradcheck and reports all use these names.
 */
#ifndef FLEXPM_SENS_H
#define FLEXPM_SENS_H

#include "flexpm/params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  FPM_DP_A1,               /* pzt.a1 [m] */
  FPM_DP_A2,               /* pzt.a2 [m] */
  FPM_DP_KP,               /* control.kp [N/m] */
  FPM_DP_KD,               /* control.kd [N s/m] */
  FPM_DP_KF,               /* pzt.kf [V s/m] */
  FPM_DP_WIDTH,            /* link.width [m] */
  FPM_DP_THICKNESS,        /* link.thickness [m] */
  FPM_DP_YOUNGS_MODULUS,   /* link.youngs_modulus [Pa] */
  FPM_DP_DENSITY,          /* link.density [kg/m³] */
  FPM_DP_PLATFORM_MASS,    /* manipulator.platform_mass [kg] */
  FPM_DP_SLIDER_MASS,      /* manipulator.slider_mass [kg] */
  FPM_NDESIGN
} fpm_design_id;

typedef struct {
  const char *name;   /* the config key */
  const char *unit;
  const char *what;
} fpm_design_info;

const fpm_design_info *fpm_design_info_of(fpm_design_id id);
/* Id of a design parameter by its config key, or −1. */
int fpm_design_find(const char *name);
double fpm_design_get(const fpm_params *p, fpm_design_id id);
void fpm_design_set(fpm_params *p, fpm_design_id id, double v);

/* ---- metrics ------------------------------------------------------------ */

typedef enum {
  FPM_M_SETTLING_TIME,       /* [s] last entry into the band (root finding) */
  FPM_M_RESIDUAL_RMS,        /* [m] RMS of (e_x, e_y, R e_φ) over [t_f, horizon] */
  FPM_M_SETTLING_SURROGATE,  /* [s] ∫₀ᵀ t |e|²/band² dt / T, smooth */
  FPM_M_PEAK_VOLTAGE,        /* [V] KS aggregate of |V_i| over the samples */
  FPM_M_PEAK_FORCE,          /* [N] KS aggregate of |F_i| */
  FPM_M_PEAK_STRESS,         /* [Pa] KS aggregate of E h/2 |w_i''(x)| */
  FPM_M_PEAK_DEFLECTION,     /* [m] KS aggregate of |w_i(l)| */
  FPM_M_PEAK_COMPRESSION,    /* [N] KS aggregate of the axial link compression at C_i */
  FPM_M_MOVING_MASS,         /* [kg] sliders, links, patches, platform */
  FPM_M_EQ34_MARGIN,         /* Eq. (34) for mode 1 (+j−1 for mode j) [1/m] */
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
  int defined;          /* 0: no value (e.g. never settled) */
  double value;
  double exact_max;     /* for the KS aggregates: the plain maximum over the samples */
  int differentiable;   /* gradient valid (with sensitivities on) */
  char note[256];       /* why undefined / not differentiable, or a caveat */
  double grad[FPM_NDESIGN]; /* d value / d p for the sim's parameter list, in its order */
} fpm_metric;

#ifdef __cplusplus
}
#endif
#endif
