/* test_formulations.c — docs/model.md §6, constraints and the two formulations:
 *  - the multiplier formulation keeps |Γ| and |G q̇| below 1e-10 (m, m/s)
 *    over the horizon (projection after every step);
 *  - the embedded formulation satisfies them to rounding by construction;
 *  - the two formulations, which share only the model's terms, agree on the
 *    platform pose, sliders and deflections to 1e-8 of the signal;
 *  - the settling time found by root finding lies between the output
 *    samples where the band is last left and finally entered.
 */
#include "simtest.h"

static void constraints_hold(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  for (int form = 0; form < 2; form++) {
    p.formulation = form ? FPM_FORM_MULTIPLIERS : FPM_FORM_EMBEDDED;
    simrun r = sim_run(&p);
    double gp = sim_colmax(&r, "res_pos"), gv = sim_colmax(&r, "res_vel");
    print_message("%s: max |Gamma| = %.3e m, max |G qdot| = %.3e m/s\n",
                  form ? "multipliers" : "embedded", gp, gv);
    assert_true(gp < 1e-10);
    assert_true(gv < 1e-10);
    if (!form) {
      /* Eq. (7) solved in closed form: only rounding of ~0.2 m lengths. */
      assert_true(gp < 1e-14);
      assert_true(gv < 1e-13);
    }
    sim_done(&r);
  }
}

static void agreement(int pzt, int modes, fpm_kinetic_energy ke)
{
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = pzt;
  p.modes = modes;
  p.kinetic_energy = ke;
  p.rtol = 1e-11;
  p.atol = 1e-15;
  p.formulation = FPM_FORM_EMBEDDED;
  simrun a = sim_run(&p);
  p.formulation = FPM_FORM_MULTIPLIERS;
  simrun b = sim_run(&p);
  /* Relative to the size of each signal; both runs carry an integration
   * error of order rtol (1e-11); rates such as V ∝ η̇ carry a few decades
   * more, so 1e-8 still leaves a margin of ~10x (measured 1e-9 for V). */
  /* N_i: the axial link forces from the multipliers; the embedded
   * formulation has none and recovers them from the chain equations. */
  const char *cols[] = {"ex", "ey", "ephi", "rho1", "rho2", "rho3", "w1",
                        "w2", "w3", "F1",   "V1",   "N1",   "N2",   "N3"};
  for (size_t k = 0; k < sizeof cols / sizeof cols[0]; k++) {
    double scale = sim_colmax(&a, cols[k]);
    if (cols[k][0] == 'r') /* slider motion, not position: the 2 mm move */
      scale = p.stroke;
    if (scale == 0.0) continue;
    double d = sim_coldiff(&a, &b, cols[k]) / scale;
    print_message("pzt %d r %d ke %d: %s relative difference %.3e\n", pzt, modes, ke, cols[k], d);
    assert_true(d < 1e-8);
  }
  double ts_a = fpm_sim_get_summary(a.s)->settling_time;
  double ts_b = fpm_sim_get_summary(b.s)->settling_time;
  assert_true(fabs(ts_a - ts_b) < 1e-9);
  sim_done(&a);
  sim_done(&b);
}

static void agree_aluminium(void **st)
{
  (void)st;
  agreement(0, 3, FPM_KE_PAPER);
}
static void agree_full_ke(void **st)
{
  (void)st;
  agreement(0, 3, FPM_KE_FULL);
}
static void agree_pzt(void **st)
{
  (void)st;
  agreement(1, 2, FPM_KE_PAPER);
}
static void agree_rigid(void **st)
{
  (void)st;
  agreement(0, 0, FPM_KE_PAPER);
}

/* The root-found settling time against the output samples. */
static void settling_between_samples(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  simrun r = sim_run(&p);
  const fpm_summary *S = fpm_sim_get_summary(r.s);
  assert_true(S->settled);
  double R = fpm_model_circumradius(r.m), band = p.settle_band, last_out = 0.0;
  int ce = sim_col(&r, "ex");
  for (int k = 0; k < fpm_sim_nrows(r.s); k++) {
    const double *row = fpm_sim_row(r.s, k);
    double e = fmax(fmax(fabs(row[ce]), fabs(row[ce + 1])), R * fabs(row[ce + 2]));
    if (e > band) last_out = row[0];
  }
  print_message("settling time %.9f s, last sample outside the band %.4f s\n", S->settling_time,
                last_out);
  assert_true(S->settling_time > last_out);
  assert_true(S->settling_time <= last_out + p.output_dt);
  sim_done(&r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(constraints_hold), cmocka_unit_test(agree_aluminium),
    cmocka_unit_test(agree_full_ke),    cmocka_unit_test(agree_pzt),
    cmocka_unit_test(agree_rigid),      cmocka_unit_test(settling_between_samples),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
