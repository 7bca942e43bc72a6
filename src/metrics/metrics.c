/* metrics.c — metric names, and the metrics that need no simulation:
 * the moving mass and the Eq. (34) sign-condition margins. */
#include <stdio.h>
#include <string.h>

#include "flexpm/metrics.h"

#include "flexpm/kernel.h"

static const struct {
  const char *name, *unit;
} info[FPM_NMETRICS] = {
  [FPM_M_SETTLING_TIME] = {"settling_time", "s"},
  [FPM_M_RESIDUAL_RMS] = {"residual_rms", "m"},
  [FPM_M_SETTLING_SURROGATE] = {"settling_surrogate", "s"},
  [FPM_M_PEAK_VOLTAGE] = {"peak_voltage", "V"},
  [FPM_M_PEAK_FORCE] = {"peak_force", "N"},
  [FPM_M_PEAK_STRESS] = {"peak_stress", "Pa"},
  [FPM_M_PEAK_DEFLECTION] = {"peak_deflection", "m"},
  [FPM_M_PEAK_COMPRESSION] = {"peak_compression", "N"},
  [FPM_M_MOVING_MASS] = {"moving_mass", "kg"},
  [FPM_M_EQ34_MARGIN + 0] = {"eq34_margin_1", "1/m"},
  [FPM_M_EQ34_MARGIN + 1] = {"eq34_margin_2", "1/m"},
  [FPM_M_EQ34_MARGIN + 2] = {"eq34_margin_3", "1/m"},
  [FPM_M_EQ34_MARGIN + 3] = {"eq34_margin_4", "1/m"},
  [FPM_M_EQ34_MARGIN + 4] = {"eq34_margin_5", "1/m"},
  [FPM_M_EQ34_MARGIN + 5] = {"eq34_margin_6", "1/m"},
  [FPM_M_EQ34_MARGIN + 6] = {"eq34_margin_7", "1/m"},
  [FPM_M_EQ34_MARGIN + 7] = {"eq34_margin_8", "1/m"},
};

const char *fpm_metric_name(fpm_metric_id id)
{
  return info[id].name;
}
const char *fpm_metric_unit(fpm_metric_id id)
{
  return info[id].unit;
}

int fpm_metric_find(const char *name)
{
  for (int k = 0; k < FPM_NMETRICS; k++)
    if (strcmp(info[k].name, name) == 0) return k;
  return -1;
}

static double patch_mass_per_length(const fpm_params *p)
{
  return p->pzt_enabled ? p->pzt_density * p->pzt_width * p->pzt_thickness : 0.0;
}

void fpm_metric_moving_mass(const fpm_model *m, const int *ids, int np, fpm_metric *out)
{
  /* Sliders, links and patches of the three chains, and the platform. */
  const fpm_params *p = &m->p;
  double mpl = patch_mass_per_length(p);
  memset(out, 0, sizeof *out);
  out->defined = out->differentiable = 1;
  out->value = 3.0 * (m->ms + m->m + mpl * (p->a2 - p->a1)) + m->mp;
  for (int k = 0; k < np; k++) {
    switch (ids[k]) {
    case FPM_DP_WIDTH: out->grad[k] = 3.0 * m->m / p->width; break;
    case FPM_DP_THICKNESS: out->grad[k] = 3.0 * m->m / p->thickness; break;
    case FPM_DP_DENSITY: out->grad[k] = 3.0 * m->m / p->density; break;
    case FPM_DP_SLIDER_MASS: out->grad[k] = 3.0; break;
    case FPM_DP_PLATFORM_MASS: out->grad[k] = 1.0; break;
    case FPM_DP_A1: out->grad[k] = -3.0 * mpl; break;
    case FPM_DP_A2: out->grad[k] = 3.0 * mpl; break;
    default: out->grad[k] = 0.0;
    }
  }
}

void fpm_metric_eq34(const fpm_model *m, int mode, const int *ids, int np, fpm_metric *out)
{
  /* g_j = (ψ_j(a2) − ψ_j(a1)) (ψ'_j(a2) − ψ'_j(a1)), ψ' per metre; the
   * feedback damps mode j alone when g_j ≥ 0 (Eq. 34). */
  const fpm_params *p = &m->p;
  double l = m->l, d1[4], d2[4], g = fpm_gamma(p->gamma, mode);
  fpm_shape(g, p->a1 / l, d1);
  fpm_shape(g, p->a2 / l, d2);
  double dpsi = d2[0] - d1[0], ddpsi = (d2[1] - d1[1]) / l;
  memset(out, 0, sizeof *out);
  out->defined = out->differentiable = 1;
  out->value = dpsi * ddpsi;
  for (int k = 0; k < np; k++) {
    if (ids[k] == FPM_DP_A1)
      out->grad[k] = -d1[1] / l * ddpsi - dpsi * d1[2] / (l * l);
    else if (ids[k] == FPM_DP_A2)
      out->grad[k] = d2[1] / l * ddpsi + dpsi * d2[2] / (l * l);
    else
      out->grad[k] = 0.0;
  }
}
