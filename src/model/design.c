/* design.c — the design parameters: names (their config keys), access to
 * fpm_params, and how each one moves the model's derived constants.
 *
 * This is the one place that knows, say, that the link thickness h enters
 * the link mass (∝ h), the bending stiffness (EI ∝ h³) and the PZT moment
 * per volt (c ∝ h + t_p); every stage (sensitivities, optimizer, gradcheck)
 * goes through it.
 */
#include <stddef.h>
#include <string.h>

#include "flexpm/kernel.h"
#include "flexpm/params.h"

static const struct {
  fpm_design_info info;
  size_t offset;
} table[FPM_NDESIGN] = {
  [FPM_DP_A1] = {{"pzt.a1", "m", "patch start from B_i"}, offsetof(fpm_params, a1)},
  [FPM_DP_A2] = {{"pzt.a2", "m", "patch end from B_i"}, offsetof(fpm_params, a2)},
  [FPM_DP_KP] = {{"control.kp", "N/m", "servo proportional gain"}, offsetof(fpm_params, kp)},
  [FPM_DP_KD] = {{"control.kd", "N s/m", "servo derivative gain"}, offsetof(fpm_params, kd)},
  [FPM_DP_KF] = {{"pzt.kf", "V s/m", "PZT velocity feedback gain"}, offsetof(fpm_params, kf)},
  [FPM_DP_WIDTH] = {{"link.width", "m", "link cross-section width"}, offsetof(fpm_params, width)},
  [FPM_DP_THICKNESS] = {{"link.thickness", "m", "link cross-section thickness"},
                        offsetof(fpm_params, thickness)},
  [FPM_DP_YOUNGS_MODULUS] = {{"link.youngs_modulus", "Pa", "link Young's modulus"},
                             offsetof(fpm_params, youngs_modulus)},
  [FPM_DP_DENSITY] = {{"link.density", "kg/m^3", "link density"}, offsetof(fpm_params, density)},
  [FPM_DP_PLATFORM_MASS] = {{"manipulator.platform_mass", "kg", "platform mass"},
                            offsetof(fpm_params, platform_mass)},
  [FPM_DP_SLIDER_MASS] = {{"manipulator.slider_mass", "kg", "slider mass"},
                          offsetof(fpm_params, slider_mass)},
  [FPM_DP_KI] = {{"control.ki", "N/(m s)", "servo integral gain"}, offsetof(fpm_params, ki)},
  [FPM_DP_TAU_F] = {{"control.derivative_filter_tau", "s", "servo derivative filter"},
                    offsetof(fpm_params, tau_f)},
  [FPM_DP_TAU_V] = {{"pzt.amplifier_tau", "s", "PZT amplifier lag"}, offsetof(fpm_params, tau_v)},
};

const fpm_design_info *fpm_design_info_of(fpm_design_id id)
{
  return &table[id].info;
}

int fpm_design_find(const char *name)
{
  for (int k = 0; k < FPM_NDESIGN; k++)
    if (strcmp(table[k].info.name, name) == 0) return k;
  return -1;
}

double fpm_design_get(const fpm_params *p, fpm_design_id id)
{
  return *(const double *)((const char *)p + table[id].offset);
}

void fpm_design_set(fpm_params *p, fpm_design_id id, double v)
{
  *(double *)((char *)p + table[id].offset) = v;
}

int fpm_design_active(const fpm_params *p, fpm_design_id id)
{
  /* docs/servo.md: the integral, the derivative filter and the amplifier
   * lag are states only for positive values (and only in the continuous
   * controller); at 0 the derivative would be one-sided. */
  int continuous = !(p->sample_rate > 0.0);
  switch (id) {
  case FPM_DP_KI: return continuous && p->ki > 0.0;
  case FPM_DP_TAU_F: return continuous && p->tau_f > 0.0;
  case FPM_DP_TAU_V: return p->pzt_enabled && p->tau_v > 0.0;
  default: return 1;
  }
}

/* δ of ψ_j(ξ) and ψ'_j(x) at a patch end moved by one metre: ψ' and ψ''/l. */
static void patch_end_dot(const fpm_model *m, double a, double sign, fpm_model_dot *d)
{
  for (int j = 0; j < m->r; j++) {
    double s[4];
    fpm_shape(m->mi.gamma[j], a / m->l, s);
    d->dpsi[j] = sign * s[1] / m->l;
    d->ddpsi[j] = sign * s[2] / (m->l * m->l);
  }
}

void fpm_design_model_dot(const fpm_model *m, fpm_design_id id, fpm_model_dot *d)
{
  const fpm_params *p = &m->p;
  memset(d, 0, sizeof *d);
  switch (id) {
  case FPM_DP_A1:
    if (p->pzt_enabled) patch_end_dot(m, p->a1, -1.0, d);
    break;
  case FPM_DP_A2:
    if (p->pzt_enabled) patch_end_dot(m, p->a2, 1.0, d);
    break;
  case FPM_DP_KP: d->kp = 1.0; break;
  case FPM_DP_KD: d->kd = 1.0; break;
  case FPM_DP_KF: d->kf = p->pzt_enabled ? 1.0 : 0.0; break;
  case FPM_DP_WIDTH: /* ρ_A ∝ b, EI ∝ b */
    d->m = m->m / p->width;
    d->EI_rel = 1.0 / p->width;
    break;
  case FPM_DP_THICKNESS: /* ρ_A ∝ h, EI ∝ h³, c = E_p d31 b_p (h + t_p)/2 */
    d->m = m->m / p->thickness;
    d->EI_rel = 3.0 / p->thickness;
    d->Eh2 = p->youngs_modulus / 2.0;
    if (p->pzt_enabled) d->c_pzt = p->pzt_youngs_modulus * p->d31 * p->pzt_width / 2.0;
    break;
  case FPM_DP_YOUNGS_MODULUS:
    d->EI_rel = 1.0 / p->youngs_modulus;
    d->Eh2 = p->thickness / 2.0;
    break;
  case FPM_DP_DENSITY: d->m = m->m / p->density; break;
  case FPM_DP_PLATFORM_MASS:
    d->mp = 1.0;
    if (p->platform_inertia_auto) d->Ip = p->platform_side * p->platform_side / 12.0;
    break;
  case FPM_DP_SLIDER_MASS: d->ms = 1.0; break;
  case FPM_DP_KI: d->ki = fpm_design_active(p, id); break;
  case FPM_DP_TAU_F: d->tau_f = fpm_design_active(p, id); break;
  case FPM_DP_TAU_V: d->tau_v = fpm_design_active(p, id); break;
  case FPM_NDESIGN: break;
  }
}
