/* test_front.c — the tangents a front's figure draws agree with the front's
 * own slope (src/report/report_front.c, fpm_front_data: the numbers the
 * figure draws, from sweep.csv and each point's optimum.json).
 *
 *  - epsilon-constraint front (front_voltage.yaml: the gains study at
 *    99/100/101 V and 299/300/301 V): the price at each limit V, the
 *    "multiplier" of constraints.voltage_max = d(f*)/dV, against the
 *    finite differences of f* itself;
 *  - weighted-sum front (front_weights.yaml: the gains study, k_p freed,
 *    for residual weights 1/1.05, 1, 1.05): the tangent slope
 *    dS/dR = −(w_R/s_R)/(w_S/s_S) against the secants of the (R, S) front.
 *
 * Both use the same two checks.  The front is convex here (the slope rises
 * monotonically along it), so by the mean-value theorem the secant between
 * two neighbouring points lies between the tangent slopes at its ends, and
 * the tangent at the middle point of three lies between the two secants.
 * The width of those brackets is the change of slope across one step:
 * the curvature sets the tolerance.  The optimizer's accuracy widens each
 * secant by 2 ε / Δx, with ε = XTOL · |y| for the tight tolerances the
 * sweeps are run with (xtol_rel 1e-10, ftol_rel 1e-14): y is stationary
 * on the active set, so its error is at most first order in the relative
 * error of x.  For a weighted-sum front the bracket holds without
 * convexity: each optimum minimizes its own weighted sum, so S1 + k1 R1 ≤
 * S2 + k1 R2 and S2 + k2 R2 ≤ S1 + k2 R1.
 *
 * The test fails if the prices are off by 2 % or more (prices.c), or the
 * weights' slope by 3 % (report_front.c): the brackets are 0.4 to 0.8 %
 * (voltage) and 5 % (weights) wide, and the points sit inside them.
 * argv[1]: the source root.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flexpm/sweep.h"
#include "report_impl.h" /* src/report, white-box */

#define XTOL 1e-10

static const char *root;
static char tmpdir[256];

static const char *const tight[] = {"optimizer.xtol_rel=1e-10", "optimizer.ftol_rel=1e-14",
                                    "problem.variables.control.kp.lower=100"};

/* Run sweep file REL (with the tight tolerances; FREE_KP: k_p's lower
 * bound at 100 N/m) into TMPDIR/NAME and read its front. */
static void run_front(const char *rel, const char *name, int free_kp, fpm_front *fr)
{
  char path[1024], dir[512];
  fpm_sweep *sw;
  fpm_error e;
  snprintf(path, sizeof path, "%s/%s", root, rel);
  snprintf(dir, sizeof dir, "%s/%s", tmpdir, name);
  if (fpm_sweep_load(path, tight, free_kp ? 3 : 2, &sw, &e) != FPM_OK)
    fail_msg("load %s: %s", rel, e.msg);
  fpm_sweep_run_opts o = {dir, NULL, 0, NULL, 1, 0};
  fpm_sweep_outcome out;
  if (fpm_sweep_run(sw, &o, &out, &e) != FPM_OK) fail_msg("run %s: %s", rel, e.msg);
  assert_int_equal(out.failed, 0);
  fpm_sweep_free(sw);
  cJSON *sj;
  fpm_csv t;
  char csvp[600];
  snprintf(csvp, sizeof csvp, "%s/sweep.csv", dir);
  if (fpm_rp_read_json(dir, "sweep.json", &sj, &e) != FPM_OK) fail_msg("%s", e.msg);
  if (fpm_csv_read(csvp, &t, &e) != FPM_OK) fail_msg("%s", e.msg);
  if (fpm_front_data(dir, sj, &t, fr, &e) != FPM_OK) fail_msg("%s", e.msg);
  /* fr->key points into sj: keep neither. */
  fr->key = NULL;
  fpm_csv_free(&t);
  cJSON_Delete(sj);
}

/* 1 if V lies in [min(a, b) − tol, max(a, b) + tol]. */
static int between(double v, double a, double b, double tol)
{
  return v >= fmin(a, b) - tol && v <= fmax(a, b) + tol;
}

/* The secant of the front from point i to j, and its noise from the
 * optimizer's accuracy in y and x. */
static double secant(const fpm_front *fr, int i, int j, double *noise)
{
  double dx = fr->x[j] - fr->x[i], s = (fr->y[j] - fr->y[i]) / dx;
  *noise = 2 * XTOL * (fabs(fr->y[i]) + fabs(s) * fabs(fr->x[i])) / fabs(dx);
  return s;
}

/* The checks on the triple of points m−1, m, m+1 (see the header). */
static void check_triple(const fpm_front *fr, int m, const char *what)
{
  double n1, n2, n3;
  double s1 = secant(fr, m - 1, m, &n1), s2 = secant(fr, m, m + 1, &n2);
  double c = secant(fr, m - 1, m + 1, &n3), p = fr->slope[m];
  printf("# %s at x = %.10g: tangent %.10g, central secant %.10g (relative %.2e); "
         "secants %.10g, %.10g; tangents at the neighbours %.10g, %.10g\n",
         what, fr->x[m], p, c, (p - c) / c, s1, s2, fr->slope[m - 1], fr->slope[m + 1]);
  assert_true(isfinite(p) && isfinite(s1) && isfinite(s2));
  if (!between(s1, fr->slope[m - 1], p, n1))
    fail_msg("%s: the secant %.10g left of x = %g is not between the tangents %.10g, %.10g", what,
             s1, fr->x[m], fr->slope[m - 1], p);
  if (!between(s2, p, fr->slope[m + 1], n2))
    fail_msg("%s: the secant %.10g right of x = %g is not between the tangents %.10g, %.10g", what,
             s2, fr->x[m], p, fr->slope[m + 1]);
  if (!between(p, s1, s2, fmax(n1, n2)))
    fail_msg("%s: the tangent %.10g at x = %g is not between the secants %.10g, %.10g", what, p,
             fr->x[m], s1, s2);
}

static void test_voltage_prices(void **state)
{
  (void)state;
  fpm_front fr;
  run_front("tests/report/front_voltage.yaml", "voltage", 0, &fr);
  assert_int_equal(fr.kind, FPM_FRONT_CONSTRAINT);
  assert_int_equal(fr.n, 6);
  for (int i = 0; i < fr.n; i++)
    assert_true(fr.slope[i] < 0); /* the limit is active */
  check_triple(&fr, 1, "voltage price");
  check_triple(&fr, 4, "voltage price");
  fpm_front_free(&fr);
}

static void test_weight_slopes(void **state)
{
  (void)state;
  fpm_front fr;
  run_front("tests/report/front_weights.yaml", "weights", 1, &fr);
  assert_int_equal(fr.kind, FPM_FRONT_WEIGHTS);
  assert_int_equal(fr.n, 3);
  /* A real trade: more residual weight, less residual, more settling. */
  assert_true(fr.x[0] > fr.x[1] && fr.x[1] > fr.x[2]);
  assert_true(fr.y[0] < fr.y[1] && fr.y[1] < fr.y[2]);
  check_triple(&fr, 1, "weighted-sum slope");
  fpm_front_free(&fr);
}

int main(int argc, char **argv)
{
  root = argc > 1 ? argv[1] : ".";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/fpm_front_XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_voltage_prices),
    cmocka_unit_test(test_weight_slopes),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (rc == 0 && system(cmd) != 0) rc = 1;
  return rc;
}
