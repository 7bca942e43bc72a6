/* test_spec.c — the spec of a Monte Carlo sweep and its yield
 * (src/sweep/sweep_spec.c):
 *  - bad specs are bad input naming the file, line, column, key and what
 *    was expected: an unknown key, a value that is no number, a spec on a
 *    full-factorial sweep, a duplicate key, a _min above its _max, an
 *    Eq. (34) margin beyond the sweep's modes, a spec that is no mapping;
 *  - the yield of a small Latin hypercube on the rigid model: every
 *    point's meets_spec and out_of_spec against its row of sweep.csv, the
 *    counts (exact, known in advance), the key failing most, and the
 *    Wilson interval against its closed form and a published value;
 *  - --set spec.KEY=VALUE changes or adds a key, checked like the file's;
 *  - the same seed gives the same bytes; another seed other points.
 * argv[1]: the source root.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "flexpm/csv.h"
#include "flexpm/files.h"
#include "flexpm/sweep.h"

static const char *root;
static char tmpdir[256];

static cJSON *read_json(const char *path);
static double num(const cJSON *o, const char *k);

/* A sweep file over control.kp of configs/rigid.yaml (6 samples, SEED)
 * followed by the text SPEC (a "spec:" section or nothing), written to
 * TMPDIR/NAME; returns its path. */
static const char *sweep_file(const char *name, const char *design, int seed, const char *spec)
{
  static char path[8][600];
  static int k;
  k = (k + 1) % 8;
  snprintf(path[k], sizeof path[k], "%s/%s", tmpdir, name);
  FILE *f = fopen(path[k], "w");
  assert_non_null(f);
  fprintf(f, "sweep:\n  name: spec_test\n  system: %s/configs/rigid.yaml\n  design: %s\n", root,
          design);
  if (!strcmp(design, "latin_hypercube")) fprintf(f, "  samples: 6\n  seed: %d\n", seed);
  fprintf(f, "axes:\n  - key: control.kp\n    range: {from: 5000, to: 20000, count: 2}\n%s", spec);
  fclose(f);
  return path[k];
}

/* Loading NAME with SPEC fails as bad input, the message holding every
 * string of WANT (NULL-terminated). */
static void expect_bad(const char *name, const char *design, const char *spec,
                       const char *const *want)
{
  fpm_sweep *sw = NULL;
  fpm_error e;
  const char *path = sweep_file(name, design, 3, spec);
  fpm_status st = fpm_sweep_load(path, NULL, 0, &sw, &e);
  if (st == FPM_OK) fail_msg("%s: loaded, expected an error", name);
  assert_int_equal(st, FPM_ERR_CONFIG);
  assert_null(sw);
  printf("# %s: %s\n", name, e.msg);
  for (int i = 0; want[i]; i++)
    if (!strstr(e.msg, want[i])) fail_msg("%s: the message lacks '%s': %s", name, want[i], e.msg);
}

static void test_spec_errors(void **state)
{
  (void)state;
  /* The spec: section is on line 10 (8 for a full-factorial sweep). */
  expect_bad("unknown.yaml", "latin_hypercube", "spec: {settling_tim_max: 0.01}\n",
             (const char *const[]){"unknown.yaml:10:8", "spec.settling_tim_max", "unknown key",
                                   "METRIC_max or METRIC_min", "settling_time, residual_rms",
                                   NULL});
  expect_bad(
    "bound.yaml", "latin_hypercube", "spec:\n  settling_time_below: 0.01\n",
    (const char *const[]){"bound.yaml:11:3", "spec.settling_time_below", "unknown key", NULL});
  expect_bad("value.yaml", "latin_hypercube", "spec:\n  residual_rms_max: small\n",
             (const char *const[]){"value.yaml:11:21", "spec.residual_rms_max",
                                   "expected a finite number [m]", "small", NULL});
  expect_bad("inf.yaml", "latin_hypercube", "spec: {settling_time_max: .inf}\n",
             (const char *const[]){"inf.yaml:10:27", "spec.settling_time_max",
                                   "expected a finite number [s]", NULL});
  expect_bad(
    "factorial.yaml", "full_factorial", "spec: {settling_time_max: 0.01}\n",
    (const char *const[]){"factorial.yaml:8:7", "spec", "only for design: latin_hypercube", NULL});
  expect_bad("duplicate.yaml", "latin_hypercube",
             "spec:\n  settling_time_max: 0.01\n  settling_time_max: 0.02\n",
             (const char *const[]){"duplicate.yaml:12:3", "spec.settling_time_max", "duplicate key",
                                   "line 11, column 3", NULL});
  expect_bad("pair.yaml", "latin_hypercube", "spec: {peak_force_min: 50, peak_force_max: 40}\n",
             (const char *const[]){"pair.yaml:10:7",
                                   "peak_force_min (50) is above peak_force_max (40)", NULL});
  /* The rigid model has no link modes: no Eq. (34) margin is a metric here. */
  expect_bad(
    "margin.yaml", "latin_hypercube", "spec: {eq34_margin_1_min: 0}\n",
    (const char *const[]){"margin.yaml:10:8", "spec.eq34_margin_1_min", "unknown key", NULL});
  expect_bad("scalar.yaml", "latin_hypercube", "spec: 0.01\n",
             (const char *const[]){"scalar.yaml:10:7", "spec",
                                   "expected a mapping of METRIC_max or "
                                   "METRIC_min to a number",
                                   NULL});
  expect_bad("empty.yaml", "latin_hypercube", "spec: {}\n",
             (const char *const[]){"empty.yaml:10:7", "spec: empty", NULL});
  expect_bad(
    "section.yaml", "latin_hypercube", "specs: {settling_time_max: 0.01}\n",
    (const char *const[]){"section.yaml:10:1", "specs", "unknown key", "sweep, axes, spec", NULL});
}

/* --set spec.KEY=VALUE: a key of the file changed, a key added to a file
 * without a spec, and a bad key named with its --set. */
static void test_spec_set(void **state)
{
  (void)state;
  fpm_sweep *sw;
  fpm_error e;
  const char *with =
    sweep_file("set.yaml", "latin_hypercube", 3, "spec: {settling_time_max: 0.01}\n");
  const char *without = sweep_file("set0.yaml", "latin_hypercube", 3, "");
  const char *change[] = {"spec.settling_time_max=0.05", "spec.residual_rms_max=2e-5"};
  if (fpm_sweep_load(with, change, 2, &sw, &e) != FPM_OK) fail_msg("%s", e.msg);
  fpm_sweep_free(sw);
  if (fpm_sweep_load(without, change + 1, 1, &sw, &e) != FPM_OK) fail_msg("%s", e.msg);
  fpm_sweep_free(sw);
  const char *bad[] = {"spec.residual_rms_mx=2e-5"};
  assert_int_equal(fpm_sweep_load(with, bad, 1, &sw, &e), FPM_ERR_CONFIG);
  assert_non_null(
    strstr(e.msg, "--set 'spec.residual_rms_mx=2e-5': spec.residual_rms_mx: unknown key"));
  const char *value[] = {"spec.settling_time_max=soon"};
  assert_int_equal(fpm_sweep_load(without, value, 1, &sw, &e), FPM_ERR_CONFIG);
  assert_non_null(
    strstr(e.msg, "spec.settling_time_max: expected a finite number [s], got 'soon'"));
  /* The limits the run uses are the --set ones. */
  char dir[512], jp[600];
  snprintf(dir, sizeof dir, "%s/set", tmpdir);
  if (fpm_sweep_load(with, change, 2, &sw, &e) != FPM_OK) fail_msg("%s", e.msg);
  fpm_sweep_run_opts o = {dir, NULL, 0, NULL, 1, 0};
  fpm_sweep_outcome out;
  if (fpm_sweep_run(sw, &o, &out, &e) != FPM_OK) fail_msg("%s", e.msg);
  fpm_sweep_free(sw);
  snprintf(jp, sizeof jp, "%s/sweep.json", dir);
  cJSON *j = read_json(jp);
  const cJSON *spec = cJSON_GetObjectItem(j, "spec");
  assert_int_equal(cJSON_GetArraySize(spec), 2);
  assert_true(num(cJSON_GetArrayItem(spec, 0), "limit") == 0.05);
  assert_true(num(cJSON_GetArrayItem(spec, 1), "limit") == 2e-5);
  cJSON_Delete(j);
}

/* ---- the yield -------------------------------------------------------------- */

static void run_into(const char *path, const char *dir)
{
  fpm_sweep *sw;
  fpm_error e;
  if (fpm_sweep_load(path, NULL, 0, &sw, &e) != FPM_OK) fail_msg("load: %s", e.msg);
  fpm_sweep_run_opts o = {dir, NULL, 0, NULL, 1, 0};
  fpm_sweep_outcome out;
  if (fpm_sweep_run(sw, &o, &out, &e) != FPM_OK) fail_msg("run: %s", e.msg);
  fpm_sweep_free(sw);
}

static cJSON *read_json(const char *path)
{
  char *text;
  size_t len;
  if (fpm_file_read(path, &text, &len, NULL) != 0) fail_msg("cannot read %s", path);
  cJSON *j = cJSON_Parse(text);
  free(text);
  assert_non_null(j);
  return j;
}

static double num(const cJSON *o, const char *k)
{
  return cJSON_GetObjectItem(o, k)->valuedouble;
}

/* Whether sweep.csv row R's COLUMN meets "≤ LIMIT" (UPPER) or "≥ LIMIT". */
static int row_meets(const fpm_csv *t, int r, const char *column, double limit, int upper)
{
  const char *s = fpm_csv_cell(t, r + 1, fpm_csv_col(t, column));
  if (!s[0]) return 0;
  double v = strtod(s, NULL);
  return upper ? v <= limit : v >= limit;
}

/* The spec of the yield test: settling ≤ 40 ms, residual ≤ 18 µm, a peak
 * force of at least 1 N (every point meets it: nothing fails it). */
static const char yield_spec[] =
  "spec: {settling_time_max: 0.04, residual_rms_max: 1.8e-5, peak_force_min: 1}\n";

static void test_yield(void **state)
{
  (void)state;
  char dir[512], csvp[600], jp[600];
  snprintf(dir, sizeof dir, "%s/yield", tmpdir);
  run_into(sweep_file("yield.yaml", "latin_hypercube", 3, yield_spec), dir);
  snprintf(csvp, sizeof csvp, "%s/sweep.csv", dir);
  snprintf(jp, sizeof jp, "%s/sweep.json", dir);
  fpm_csv t;
  fpm_error e;
  if (fpm_csv_read(csvp, &t, &e) != FPM_OK) fail_msg("%s", e.msg);
  cJSON *j = read_json(jp), *p;
  const cJSON *spec = cJSON_GetObjectItem(j, "spec"), *y = cJSON_GetObjectItem(j, "yield");
  assert_int_equal(cJSON_GetArraySize(spec), 3);
  const cJSON *s0 = cJSON_GetArrayItem(spec, 0);
  assert_string_equal(cJSON_GetObjectItem(s0, "key")->valuestring, "settling_time_max");
  assert_string_equal(cJSON_GetObjectItem(s0, "column")->valuestring, "settling_time");
  assert_true(num(s0, "limit") == 0.04);
  /* Each point against its own row. */
  int r = 0, pass = 0, fails[3] = {0};
  cJSON_ArrayForEach (p, cJSON_GetObjectItem(j, "points")) {
    int m[3] = {row_meets(&t, r, "settling_time", 0.04, 1),
                row_meets(&t, r, "residual_rms", 1.8e-5, 1), row_meets(&t, r, "peak_force", 1, 0)};
    int all = m[0] && m[1] && m[2];
    assert_int_equal(cJSON_IsTrue(cJSON_GetObjectItem(p, "meets_spec")), all);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(p, "out_of_spec")),
                     !m[0] + !m[1] + !m[2]);
    pass += all;
    for (int i = 0; i < 3; i++)
      fails[i] += !m[i];
    r++;
  }
  assert_int_equal(r, 6);
  /* Known in advance for seed 3 (the rows of sweep.csv say so too). */
  assert_int_equal(pass, 2);
  assert_int_equal(fails[0], 3);
  assert_int_equal(fails[1], 4);
  assert_int_equal(fails[2], 0);
  assert_int_equal((int)num(y, "points"), 6);
  assert_int_equal((int)num(y, "meeting_spec"), 2);
  assert_true(num(y, "yield") == 2.0 / 6.0);
  const cJSON *by = cJSON_GetObjectItem(y, "out_of_spec");
  assert_int_equal((int)num(by, "settling_time_max"), 3);
  assert_int_equal((int)num(by, "residual_rms_max"), 4);
  assert_int_equal((int)num(by, "peak_force_min"), 0);
  assert_string_equal(cJSON_GetObjectItem(y, "most_failed")->valuestring, "residual_rms_max");
  /* Wilson, 2 of 6 at 95 %: (p + z²/2n ± z √(p(1−p)/n + z²/4n²)) / (1 + z²/n),
   * 0.0968 to 0.7000 in the tables (e.g. Newcombe 1998, Table I method 3). */
  double z = 1.959963984540054, n = 6, ph = 2 / n;
  double c = (ph + z * z / (2 * n)) / (1 + z * z / n);
  double h = z / (1 + z * z / n) * sqrt(ph * (1 - ph) / n + z * z / (4 * n * n));
  assert_true(fabs(num(y, "low") - (c - h)) < 1e-15 && fabs(num(y, "high") - (c + h)) < 1e-15);
  assert_true(fabs(num(y, "low") - 0.0968) < 5e-5 && fabs(num(y, "high") - 0.7000) < 5e-5);
  cJSON_Delete(j);
  fpm_csv_free(&t);
}

/* Every point passes: the upper bound of the interval is 1 exactly, and no
 * key fails. */
static void test_yield_all_pass(void **state)
{
  (void)state;
  char dir[512], jp[600];
  snprintf(dir, sizeof dir, "%s/all", tmpdir);
  run_into(sweep_file("all.yaml", "latin_hypercube", 3, "spec: {settling_time_max: 1}\n"), dir);
  snprintf(jp, sizeof jp, "%s/sweep.json", dir);
  cJSON *j = read_json(jp);
  const cJSON *y = cJSON_GetObjectItem(j, "yield");
  assert_int_equal((int)num(y, "meeting_spec"), 6);
  assert_true(num(y, "yield") == 1.0 && num(y, "high") == 1.0);
  assert_true(num(y, "low") > 0.60 && num(y, "low") < 0.61); /* 0.6097 for 6 of 6 */
  assert_true(cJSON_IsNull(cJSON_GetObjectItem(y, "most_failed")));
  cJSON_Delete(j);
}

static int same_file(const char *a, const char *b)
{
  char *x = NULL, *y = NULL;
  size_t nx = 0, ny = 0;
  if (fpm_file_read(a, &x, &nx, NULL) || fpm_file_read(b, &y, &ny, NULL))
    fail_msg("read %s, %s", a, b);
  int same = nx == ny && memcmp(x, y, nx) == 0;
  free(x);
  free(y);
  return same;
}

static void test_determinism(void **state)
{
  (void)state;
  char d[3][512], a[600], b[600];
  const char *files[] = {"sweep.json", "sweep.csv"};
  for (int i = 0; i < 3; i++)
    snprintf(d[i], sizeof d[i], "%s/det%d", tmpdir, i);
  run_into(sweep_file("det_a.yaml", "latin_hypercube", 3, yield_spec), d[0]);
  run_into(sweep_file("det_a.yaml", "latin_hypercube", 3, yield_spec), d[1]);
  run_into(sweep_file("det_a.yaml", "latin_hypercube", 4, yield_spec), d[2]);
  for (int f = 0; f < 2; f++) {
    snprintf(a, sizeof a, "%s/%s", d[0], files[f]);
    snprintf(b, sizeof b, "%s/%s", d[1], files[f]);
    if (!same_file(a, b)) fail_msg("%s differs between two runs with seed 3", files[f]);
    snprintf(b, sizeof b, "%s/%s", d[2], files[f]);
    if (same_file(a, b)) fail_msg("%s is the same for seeds 3 and 4", files[f]);
  }
}

int main(int argc, char **argv)
{
  root = argc > 1 ? argv[1] : ".";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/fpm_spec_XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_spec_errors), cmocka_unit_test(test_spec_set),
    cmocka_unit_test(test_yield),       cmocka_unit_test(test_yield_all_pass),
    cmocka_unit_test(test_determinism),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (rc == 0 && system(cmd) != 0) rc = 1;
  return rc;
}
