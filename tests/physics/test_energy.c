/* test_energy.c — docs/model.md §6, energy:
 *  - inputs off, initial deflection: T + V is conserved (relative drift
 *    below 1e-8 over the 100 ms horizon at tight tolerances), in both
 *    formulations and both kinetic-energy variants, and the drift falls
 *    with the tolerance (an integration error, not a model error);
 *  - inputs on: d(T + V)/dt equals the power of actuators and patches,
 *    checked as T + V − E0 = ∫ P dt along the run (P from the model's
 *    generalized forces, integrated as a CVODES quadrature).
 */
#include "simtest.h"

/* Max relative drift of T + V over the run. */
static double energy_drift(const fpm_params *p)
{
  simrun r = sim_run(p);
  const fpm_summary *S = fpm_sim_get_summary(r.s);
  int ce = sim_col(&r, "energy");
  double drift = 0.0;
  for (int k = 0; k < fpm_sim_nrows(r.s); k++)
    drift = fmax(drift, fabs(fpm_sim_row(r.s, k)[ce] - S->energy_initial));
  double e0 = S->energy_initial;
  assert_true(e0 > 1e-3); /* a real deflection: ~4 mJ */
  sim_done(&r);
  return drift / e0;
}

static void conservation(fpm_formulation form, fpm_kinetic_energy ke)
{
  fpm_params p;
  params_free_vibration(&p);
  p.formulation = form;
  p.kinetic_energy = ke;
  /* BDF damps oscillations by an amount set by the local error: rtol 1e-12
   * gives ~5e-10 over the 100 ms of link vibration at up to ~900 Hz. */
  p.rtol = 1e-12;
  p.atol = 1e-16;
  double tight = energy_drift(&p);
  p.rtol = 1e-10;
  p.atol = 1e-14;
  double loose = energy_drift(&p);
  print_message("form %d ke %d: drift %.3e (rtol 1e-12), %.3e (rtol 1e-10)\n", form, ke, tight,
                loose);
  assert_true(tight < 1e-8);
  /* The drift must shrink with the tolerance (about 10x per decade seen). */
  assert_true(tight < loose / 10.0);
}

static void conservation_embedded_paper(void **st)
{
  (void)st;
  conservation(FPM_FORM_EMBEDDED, FPM_KE_PAPER);
}
static void conservation_embedded_full(void **st)
{
  (void)st;
  conservation(FPM_FORM_EMBEDDED, FPM_KE_FULL);
}
static void conservation_multipliers_paper(void **st)
{
  (void)st;
  conservation(FPM_FORM_MULTIPLIERS, FPM_KE_PAPER);
}
static void conservation_multipliers_full(void **st)
{
  (void)st;
  conservation(FPM_FORM_MULTIPLIERS, FPM_KE_FULL);
}

/* max |T + V − E0 − W| relative to max(T + V). */
static double power_balance(const fpm_params *p)
{
  simrun r = sim_run(p);
  int ce = sim_col(&r, "energy"), cw = sim_col(&r, "work");
  double emax = 0.0, bal = 0.0, e0 = fpm_sim_row(r.s, 0)[ce];
  for (int k = 0; k < fpm_sim_nrows(r.s); k++) {
    const double *row = fpm_sim_row(r.s, k);
    emax = fmax(emax, fabs(row[ce]));
    bal = fmax(bal, fabs(row[ce] - e0 - row[cw]));
  }
  assert_true(emax > 1e-3); /* the move puts ~30 mJ into the system */
  sim_done(&r);
  return bal / emax;
}

static void balance(fpm_formulation form, fpm_kinetic_energy ke, double v_max)
{
  fpm_params p;
  fpm_params_default(&p);
  p.formulation = form;
  p.kinetic_energy = ke;
  p.modes = 2;     /* r = 2: the PZT loop is stable (see test_modes) */
  p.v_max = v_max; /* 200 V: never reached; 2 V: saturates */
  p.rtol = 1e-10;
  p.atol = 1e-14;
  double b = power_balance(&p);
  print_message("form %d ke %d v_max %g: |E - E0 - W|/Emax = %.3e\n", form, ke, v_max, b);
  /* Both sides are integrated to rtol 1e-10; 1e-7 leaves a margin of ~100x
   * over what the run shows while any missing term in the power (a force
   * whose work is not counted) would show at the 1e-2 level. */
  assert_true(b < 1e-7);
}

static void balance_embedded(void **st)
{
  (void)st;
  balance(FPM_FORM_EMBEDDED, FPM_KE_PAPER, 200.0);
}
static void balance_embedded_full(void **st)
{
  (void)st;
  balance(FPM_FORM_EMBEDDED, FPM_KE_FULL, 200.0);
}
static void balance_multipliers(void **st)
{
  (void)st;
  balance(FPM_FORM_MULTIPLIERS, FPM_KE_PAPER, 200.0);
}
static void balance_saturated(void **st)
{
  (void)st;
  balance(FPM_FORM_EMBEDDED, FPM_KE_PAPER, 2.0);
}

/* The patches must do work: with the PZT off the input work is the servo's
 * alone, so the two runs must differ (guards against a balance that holds
 * only because the PZT power is zero everywhere). */
static void pzt_does_work(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.modes = 2;
  simrun a = sim_run(&p);
  p.pzt_enabled = 0;
  simrun b = sim_run(&p);
  double dw = sim_coldiff(&a, &b, "work");
  print_message("work difference PZT on/off: %.3e J\n", dw);
  assert_true(dw > 1e-6);
  sim_done(&a);
  sim_done(&b);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(conservation_embedded_paper),
    cmocka_unit_test(conservation_embedded_full),
    cmocka_unit_test(conservation_multipliers_paper),
    cmocka_unit_test(conservation_multipliers_full),
    cmocka_unit_test(balance_embedded),
    cmocka_unit_test(balance_embedded_full),
    cmocka_unit_test(balance_multipliers),
    cmocka_unit_test(balance_saturated),
    cmocka_unit_test(pzt_does_work),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
