/* test_stability.c — closed-loop damping ratios and real poles with their
 * eigenvalue-perturbation gradients: the values equal those of flexpm
 * modes, and every gradient matches a central difference of the
 * eigenvalues (h = 1e-4 |p|: the eigenvalues are smooth where simple and
 * the truncation is ~1e-8 relative, so 1e-5 is a tolerance any wrong term
 * in dM, dC or dK would miss by decades). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "flexpm/sim.h"

static void margins(const fpm_params *p, const int *ids, int np, fpm_stability *s)
{
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  assert_int_equal(fpm_stability_margins(m, ids, np, s, &e), FPM_OK);
  fpm_model_free(m);
}

static void check_design(int modes, int pzt, fpm_kinetic_energy ke)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = modes;
  p.pzt_enabled = pzt;
  p.kinetic_energy = ke;
  int ids[FPM_NDESIGN];
  for (int k = 0; k < FPM_NDESIGN; k++)
    ids[k] = k;
  fpm_stability *s = malloc(3 * sizeof *s), *sp = s + 1, *sm = s + 2;
  margins(&p, ids, FPM_NDESIGN, s);

  /* Same values as flexpm modes. */
  fpm_model *m;
  fpm_error e;
  fpm_modes lk, cl;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  assert_int_equal(fpm_linearize_modes(m, &lk, &cl, &e), FPM_OK);
  fpm_model_free(m);
  assert_int_equal(s->nmodes, cl.nmodes);
  assert_int_equal(s->nreal, cl.nreal);
  assert_int_equal(s->stable, cl.stable);
  for (int k = 0; k < s->nmodes; k++) {
    assert_true(fabs(s->freq_hz[k] / cl.freq_hz[k] - 1.0) < 1e-9);
    assert_true(fabs(s->zeta[k] - cl.damping_ratio[k]) < 1e-9);
  }

  double worst = 0.0;
  int checked = 0, tiny = 0;
  for (int id = 0; id < FPM_NDESIGN; id++) {
    if (!fpm_design_active(&p, (fpm_design_id)id))
      continue; /* a servo term that is off: no state, nothing to compare (h = 0) */
    double v = fpm_design_get(&p, id), h = 1e-4 * fabs(v);
    fpm_params pp = p, pm = p;
    fpm_design_set(&pp, id, v + h);
    fpm_design_set(&pm, id, v - h);
    margins(&pp, NULL, 0, sp);
    margins(&pm, NULL, 0, sm);
    assert_int_equal(s->neig, 2 * s->nmodes + s->nreal);
    int nq = s->nmodes + s->nreal + 2 * s->neig;
    for (int k = 0; k < nq; k++) {
      int osc = k < s->nmodes, real = !osc && k < s->nmodes + s->nreal;
      int kk = osc ? k : real ? k - s->nmodes : (k - s->nmodes - s->nreal) / 2;
      int im = !osc && !real && (k - s->nmodes - s->nreal) % 2;
      double an, fd;
      if (osc) {
        an = s->dzeta[kk][id];
        fd = (sp->zeta[kk] - sm->zeta[kk]) / (2 * h);
      } else if (real) {
        an = s->dreal[kk][id];
        fd = (sp->real_pole[kk] - sm->real_pole[kk]) / (2 * h);
      } else if (!im) { /* every eigenvalue, real and imaginary parts */
        an = s->deig_re[kk][id];
        fd = (sp->eig_re[kk] - sm->eig_re[kk]) / (2 * h);
      } else {
        an = s->deig_im[kk][id];
        fd = (sp->eig_im[kk] - sm->eig_im[kk]) / (2 * h);
      }
      /* The change over a 100 % change of the parameter, against a scale
       * of 1e-4 (of ζ, or of |λ| for a real pole).  Below it the
       * eigenvalues' rounding (~1e-9 1/s, divided by h by the difference)
       * swamps the difference: both must then merely agree that the
       * derivative is negligible. */
      double scale = osc ? 1e-4
        : real           ? 1e-4 * fabs(s->real_pole[kk])
                         : 1e-4 * hypot(s->eig_re[kk], s->eig_im[kk]);
      double a = fabs(an * v), f = fabs(fd * v);
      if (a < scale && f < scale) {
        tiny++;
        continue;
      }
      double err = fabs(fd - an) / fmax(fabs(an), fabs(fd));
      if (err > 1e-5)
        print_message("r %d pzt %d %s %s %d: analytic %.9e fd %.9e\n", modes, pzt,
                      fpm_design_info_of(id)->name,
                      osc      ? "mode"
                        : real ? "real pole"
                        : im   ? "Im eig"
                               : "Re eig",
                      kk, an, fd);
      worst = fmax(worst, err);
      checked++;
    }
  }
  print_message("r %d pzt %d ke %d: %d modes, %d real poles; %d derivatives checked, worst "
                "relative error %.3e; %d negligible\n",
                modes, pzt, ke, s->nmodes, s->nreal, checked, worst, tiny);
  /* Truncation of the central difference at h = 1e-4: ~1e-8 relative. */
  assert_true(worst < 1e-5);
  assert_true(checked > 0 || s->nmodes == 0);
  free(s);
}

static void stable_pzt(void **st)
{
  (void)st;
  check_design(2, 1, FPM_KE_PAPER);
}
static void unstable_pzt(void **st)
{
  (void)st;
  check_design(3, 1, FPM_KE_PAPER);
}
static void no_pzt_full(void **st)
{
  (void)st;
  check_design(3, 0, FPM_KE_FULL);
}
static void rigid(void **st)
{
  (void)st;
  check_design(0, 0, FPM_KE_PAPER);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(stable_pzt),
    cmocka_unit_test(unstable_pzt),
    cmocka_unit_test(no_pzt_full),
    cmocka_unit_test(rigid),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
