/* params.c — the defaults of docs/model.md and docs/servo.md §6, and quantities derived
 * from params. */
#include <math.h>
#include <string.h>

#include "flexpm/params.h"

static double deg(double d)
{
  return d * FPM_PI / 180.0;
}

void fpm_params_default(fpm_params *p)
{
  memset(p, 0, sizeof *p);
  /* Table I and docs/model.md §1 */
  p->rail_angle[0] = deg(120.0);
  p->rail_angle[1] = deg(270.0);
  p->rail_angle[2] = deg(30.0);
  p->rail_offset = 0.400;
  p->rail_stroke = 0.400;
  p->link_length = 0.200;
  p->platform_side = 0.100;
  p->vertex_angle[0] = deg(-30.0);
  p->vertex_angle[1] = deg(90.0);
  p->vertex_angle[2] = deg(210.0);
  p->slider_mass = 0.2;
  p->platform_mass = 0.2;
  p->platform_inertia_auto = 1;
  /* Table II */
  strcpy(p->material, "aluminium");
  p->density = 2770.0;
  p->youngs_modulus = 73e9;
  p->yield_strength = 276e6; /* 6061-T6 (configs/materials.yaml: aluminium) */
  p->width = 0.025;
  p->thickness = 0.0015;
  p->modes = 3;
  p->kinetic_energy = FPM_KE_PAPER;
  p->gamma = FPM_GAMMA_PAPER;
  p->formulation = FPM_FORM_EMBEDDED;
  p->baumgarte = 0.0;
  /* Table III */
  p->kp = 10000.0;
  p->kd = 500.0;
  /* docs/servo.md §6: the ideal PD, no friction */
  p->force_unlimited = 1;
  p->pade_order = 2;
  p->friction_velocity = 1e-3;
  p->pzt_enabled = 1;
  p->kf = 1500.0;
  p->a1 = 0.056;
  p->a2 = 0.106;
  p->v_max = 200.0;
  p->saturate = 1;
  p->pzt_youngs_modulus = 69e9;
  p->d31 = 179e-12;
  p->pzt_width = 0.025;
  p->pzt_thickness = 0.00075;
  p->pzt_density = 7800.0;
  /* Eq. (35) */
  p->home_phi = deg(10.0);
  p->stroke = 0.002;
  p->duration = 0.010;
  p->horizon = 0.100;
  p->rtol = 1e-8;
  p->atol = 1e-12;
  p->output_dt = 1e-4;
  p->max_steps = 100000;
  p->settle_band = 20e-6;
  p->ks_rho = 400.0;
  p->force_ref = 100.0;
  p->stress_ref = 100e6;
  p->deflection_ref = 1e-3;
}

double fpm_params_platform_inertia(const fpm_params *p)
{
  if (p->platform_inertia_auto)
    return p->platform_mass * p->platform_side * p->platform_side / 12.0;
  return p->platform_inertia;
}

double fpm_params_moment_per_volt(const fpm_params *p)
{
  return p->pzt_youngs_modulus * p->d31 * p->pzt_width * (p->thickness + p->pzt_thickness) / 2.0;
}
