/* test_limits.c — docs/model.md §6, limits:
 *  - as E grows the flexible model tends to the rigid one (r = 0): the
 *    platform error differs from the rigid run by an amount that falls like
 *    1/E (link deflections are inversely proportional to EI), and the
 *    settling time tends to the rigid one;
 *  - results converge as r grows (r = 1 … 6 against r = 7).
 */
#include "simtest.h"

static void stiff_links_tend_to_rigid(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  p.modes = 0;
  simrun rigid = sim_run(&p);
  double ts_rigid = fpm_sim_get_summary(rigid.s)->settling_time, prev = INFINITY;
  p.modes = 3;
  for (double f = 1.0; f <= 1000.0; f *= 10.0) {
    p.youngs_modulus = 73e9 * f;
    simrun s = sim_run(&p);
    double d = sim_pose_diff(&s, &rigid), ts = fpm_sim_get_summary(s.s)->settling_time;
    print_message(
      "E = %g GPa: max pose difference to rigid %.3e m, settling %.6f ms (rigid %.6f)\n", 73.0 * f,
      d, 1e3 * ts, 1e3 * ts_rigid);
    /* Once the link modes lie far above the move's spectrum (a 10 ms move
     * has its energy below ~300 Hz; at 73 GPa the first chain mode is at
     * 87 Hz and resonates, at 730 GPa it is at 277 Hz) the deflections are
     * quasi-static, ∝ 1/EI: each decade of E then takes a decade off the
     * difference (±25 %).  The first decade gains more (leaving resonance). */
    if (isfinite(prev)) assert_true(d < prev / 7.5);
    if (f >= 100.0) assert_true(d > prev / 13.0);
    prev = d;
    if (f >= 100.0) /* within the first digits of a 38 ms settling time */
      assert_true(fabs(ts - ts_rigid) < 1e-5);
    sim_done(&s);
  }
  assert_true(prev < 1e-8); /* at 73 TPa: below 10 nm */
  sim_done(&rigid);
}

static void convergence_in_modes(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  p.rtol = 1e-10;
  p.atol = 1e-14;
  p.modes = 7;
  simrun ref = sim_run(&p);
  double prev = INFINITY, first = 0.0;
  for (int r = 1; r <= 6; r++) {
    p.modes = r;
    simrun s = sim_run(&p);
    double d = sim_pose_diff(&s, &ref);
    print_message("r = %d: max pose difference to r = 7: %.3e m (settling %.6f ms)\n", r, d,
                  1e3 * fpm_sim_get_summary(s.s)->settling_time);
    assert_true(d < prev); /* monotone */
    if (r == 1) first = d;
    prev = d;
    sim_done(&s);
  }
  /* Six shapes are within ~1 % of the single-shape model's difference. */
  assert_true(prev < first / 50.0);
  sim_done(&ref);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(stiff_links_tend_to_rigid),
    cmocka_unit_test(convergence_in_modes),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
