/* test_prices.c — the prices of the active limits in optimum.json against
 * re-optimization: for each shipped study, every active limit (a
 * constraint's problem key, a variable's bound) is relaxed by a small step
 * δ (0.2 % of it), the study is optimized again from its optimum, and the
 * change of the optimal objective must match multiplier × δ to a few per
 * cent (the bounds of the larger studies are left to the smaller ones,
 * whose bounds are the same kind).  With as many active limits as
 * variables (a vertex) the prices in settling time and residual are exact
 * and are checked the same way.  Ipopt's own multipliers are checked too
 * (the gains study).
 * argv[1]: the source root (configs/, problems/).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "flexpm/files.h"
#include "flexpm/run.h"

/* A change of f* within this fraction of the price × step (a first-order
 * price against a finite step: the curvature and the optimizer's own
 * tolerance stay well below it at δ = 0.2 %). */
#define FPM_PRICE_TOL 0.05
#define FPM_PRICE_STEP 2e-3

static const char *root;
static char tmpdir[256];
static int nrun;

static cJSON *read_json(const char *dir, const char *name)
{
  char *path = fpm_path_printf("%s/%s", dir, name), *text = NULL;
  size_t len;
  assert_int_equal(fpm_file_read_max(path, 1L << 26, &text, &len, NULL), 0);
  cJSON *j = cJSON_Parse(text);
  assert_non_null(j);
  free(text);
  free(path);
  return j;
}

/* Optimize STUDY with tight tolerances and SETS (from x0 if not NULL);
 * returns its optimum.json. */
static cJSON *optimize(const char *study, const char *const *extra, int nextra, const double *x0)
{
  /* Tight tolerances: the integration error of f (about rtol × f) and of
   * the settling time must stay far below the changes a 0.2 % step makes. */
  const char *sets[16] = {"optimizer.xtol_rel=1e-9", "optimizer.ftol_rel=1e-13",
                          "optimizer.max_evals=60", "simulation.rtol=1e-10",
                          "simulation.atol=1e-14"};
  int n = 5;
  for (int i = 0; i < nextra; i++)
    sets[n++] = extra[i];
  char *dir = fpm_path_printf("%s/run%d", tmpdir, nrun++),
       *path = fpm_path_printf("%s/configs/%s", root, study);
  fpm_study *st;
  fpm_error e;
  if (fpm_study_load(path, sets, n, &st, &e) != FPM_OK) fail_msg("load %s: %s", study, e.msg);
  fpm_study_run_opts o = {dir, 0, NULL, 0, NULL, path, sets, n, x0, 1, NULL, NULL, 0};
  fpm_study_outcome out;
  if (fpm_study_run(st, &o, &out, &e) != FPM_OK) fail_msg("run %s: %s", study, e.msg);
  assert_true(out.feasible);
  fpm_study_free(st);
  cJSON *j = read_json(dir, "optimum.json");
  free(dir);
  free(path);
  return j;
}

static double num(const cJSON *o, const char *key)
{
  const cJSON *v = cJSON_GetObjectItem(o, key);
  return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static double optimum_f(const cJSON *j)
{
  return num(cJSON_GetObjectItem(j, "objective"), "optimum");
}

/* The --set options of every run of a study, the re-optimizations too. */
typedef struct {
  const char *const *sets;
  int n;
} carry_sets;

/* Re-optimize with SET relaxed from the optimum of J (variables x0), with
 * the sets C carries, and compare with the price MULT (per unit), the
 * physical prices PRICE. */
static void check_one(const char *study, const carry_sets *C, const cJSON *j, const double *x0,
                      const char *key, double value, double step, double mult, const cJSON *price,
                      int *checked)
{
  char set[256];
  snprintf(set, sizeof set, "problem.%s=%.17g", key, value + step);
  const char *sets[8];
  int n = 0;
  for (int i = 0; i < C->n && n < 7; i++)
    sets[n++] = C->sets[i];
  sets[n++] = set;
  cJSON *r = optimize(study, sets, n, x0);
  double df = optimum_f(r) - optimum_f(j), want = mult * step;
  print_message("  %s %s: f* moved by %.6g, the price says %.6g (%.2f %%)\n", study, set, df, want,
                want != 0 ? 100.0 * (df - want) / want : 0.0);
  /* A price that is zero must move f* by (nearly) nothing. */
  if (fabs(want) < 1e-12 * fmax(1.0, fabs(optimum_f(j))))
    assert_true(fabs(df) <= 1e-7 * fmax(1.0, fabs(optimum_f(j))));
  else if (fabs(df - want) > FPM_PRICE_TOL * fabs(want))
    fail_msg("%s: %s: f* moved by %g, the multiplier %g × step %g says %g", study, set, df, mult,
             step, want);
  /* At a vertex the physical prices are exact too (first order).  The
   * settling time, found by root finding on a band crossing, carries an
   * integration error of some 1e-8 s even at rtol 1e-10: it is compared
   * only where the price predicts a move well above that. */
  if (cJSON_IsTrue(cJSON_GetObjectItem(price, "exact"))) {
    const char *m[] = {"settling_time", "residual_rms"};
    const double floor[] = {1e-6, 1e-12};
    for (int q = 0; q < 2; q++) {
      double p = num(price, m[q]),
             d0 = num(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "metrics"), "optimum"), m[q]);
      double d1 = num(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "metrics"), "optimum"), m[q]);
      if (isfinite(p) && isfinite(d0) && isfinite(d1) && fabs(p * step) > floor[q]) {
        print_message("    %s moved by %.6g, its price says %.6g\n", m[q], d1 - d0, p * step);
        if (fabs((d1 - d0) - p * step) > 0.25 * fabs(p * step))
          fail_msg("%s: %s: %s moved by %g, its price says %g", study, set, m[q], d1 - d0,
                   p * step);
      }
    }
  }
  cJSON_Delete(r);
  (*checked)++;
}

/* Every active limit of STUDY's optimum, relaxed.  EXTRA: sets of the
 * first run only; C: of every run. */
static void check_study(const char *study, const char *const *extra, int nextra,
                        const carry_sets *C, int want_ipopt, int bounds)
{
  const char *first[16];
  int nf = 0;
  for (int i = 0; i < C->n && nf < 16; i++)
    first[nf++] = C->sets[i];
  for (int i = 0; i < nextra && nf < 16; i++)
    first[nf++] = extra[i];
  cJSON *j = optimize(study, first, nf, NULL);
  const cJSON *s = cJSON_GetObjectItem(j, "status"), *v;
  double x0[32];
  int n = 0, checked = 0;
  print_message("%s: f* = %.10g, multipliers from %s, KKT residual %.3g\n", study, optimum_f(j),
                cJSON_GetStringValue(cJSON_GetObjectItem(s, "multipliers")),
                num(s, "kkt_residual"));
  if (want_ipopt)
    assert_string_equal(cJSON_GetStringValue(cJSON_GetObjectItem(s, "multipliers")), "Ipopt");
  assert_true(num(s, "kkt_residual") < 1e-2);
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables"))
    x0[n++] = num(v, "optimum");
  /* A key's price is the sum over the constraints it sets (the stability
   * margin sets one per eigenvalue); each key is relaxed once, in the
   * direction that lowers f*. */
  const char *keys[64];
  double value[64], mult[64];
  const cJSON *price[64];
  int nk = 0;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "constraints")) {
    const char *key = cJSON_GetStringValue(cJSON_GetObjectItem(v, "key"));
    if (!key || !cJSON_IsTrue(cJSON_GetObjectItem(v, "active"))) continue;
    int q = 0;
    while (q < nk && strcmp(keys[q], key) != 0)
      q++;
    if (q == nk) {
      keys[nk] = key;
      value[nk] = num(v, "key_value");
      mult[nk] = 0.0;
      price[nk++] = cJSON_GetObjectItem(v, "price");
    }
    mult[q] += num(v, "multiplier");
    if (q != nk - 1 || mult[q] != num(v, "multiplier")) price[q] = NULL; /* several: no single dx */
  }
  for (int q = 0; q < nk; q++)
    if (mult[q] != 0.0)
      check_one(study, C, j, x0, keys[q], value[q],
                (mult[q] < 0 ? 1.0 : -1.0) * FPM_PRICE_STEP * fabs(value[q]), mult[q], price[q],
                &checked);
  int i = 0;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables")) {
    const char *at = cJSON_GetStringValue(cJSON_GetObjectItem(v, "at_bound"));
    if (bounds && at && strcmp(at, "none") != 0) {
      char key[128];
      int up = !strcmp(at, "upper");
      snprintf(key, sizeof key, "variables.%s.%s",
               cJSON_GetStringValue(cJSON_GetObjectItem(v, "name")), up ? "upper" : "lower");
      double b = num(v, up ? "upper" : "lower"), range = num(v, "upper") - num(v, "lower");
      check_one(study, C, j, x0, key, b, (up ? 1.0 : -1.0) * FPM_PRICE_STEP * range,
                num(v, "multiplier"), cJSON_GetObjectItem(v, "price"), &checked);
    }
    i++;
  }
  print_message("%s: %d active limits checked\n", study, checked);
  cJSON_Delete(j);
}

static const carry_sets none = {NULL, 0};

static void test_gains(void **state)
{
  (void)state;
  check_study("study_gains.yaml", NULL, 0, &none, 0, 1);
}

static void test_gains_ipopt(void **state)
{
  (void)state;
  const char *sets[] = {"optimizer.algorithm=IPOPT"};
  check_study("study_gains.yaml", sets, 1, &none, 1, 0);
}

static void test_placement(void **state)
{
  (void)state;
  check_study("study_pzt_placement.yaml", NULL, 0, &none, 0, 1);
}

static void test_cross_section(void **state)
{
  (void)state;
  check_study("study_cross_section.yaml", NULL, 0, &none, 0, 1);
}

static void test_codesign(void **state)
{
  (void)state;
  check_study("codesign.yaml", NULL, 0, &none, 0, 0); /* its bounds: as in the others */
}

static void test_material(void **state)
{
  (void)state;
  check_study("study_material_design.yaml", NULL, 0, &none, 0, 0);
}

/* The servo co-design from the rounded nominal optimum, by SLSQP in every
 * run (Ipopt's interior point, restarted at an optimum, pulls away from the
 * active limits first).  Its active limits are the voltage and the damping
 * floor (measured: f* moves by -2.399e-5 against -2.451e-5, and by
 * -1.4086e-4 against -1.4095e-4); its bounds are checked in the others. */
static void test_codesign_servo(void **state)
{
  (void)state;
  const char *all[] = {"optimizer.algorithm=LD_SLSQP", "optimizer.max_evals=120"};
  const char *first[] = {"study.start=servo_optimum.yaml"};
  const carry_sets C = {all, 2};
  check_study("codesign_servo.yaml", first, 1, &C, 0, 0);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: %s SOURCE_ROOT\n", argv[0]);
    return 2;
  }
  root = argv[1];
  snprintf(tmpdir, sizeof tmpdir, "/tmp/fpm_test_prices_XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_gains),          cmocka_unit_test(test_gains_ipopt),
    cmocka_unit_test(test_placement),      cmocka_unit_test(test_cross_section),
    cmocka_unit_test(test_codesign),       cmocka_unit_test(test_material),
    cmocka_unit_test(test_codesign_servo),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (system(cmd) != 0) rc = 1;
  return rc;
}
