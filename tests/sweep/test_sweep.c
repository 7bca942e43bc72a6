/* test_sweep.c — parameter sweeps (flexpm/sweep.h):
 *  - the shipped stiffness sweep has Figure 4's cases: rigid, then a
 *    geometric series from 73 to 730 GPa with both ends exact;
 *  - full-factorial order (first axis slowest) and Latin-hypercube
 *    stratification (one point per stratum and axis, seeded);
 *  - every row of sweep.csv equals a simulation of that point's config run
 *    on its own, and the rigid row equals configs/rigid.yaml;
 *  - a point that fails at run time is recorded with its error and the
 *    sweep goes on; a bad axis value is bad input naming the point;
 *  - a re-optimized sweep: each point's optimum re-simulates to its opt.*
 *    columns, and the second point starts from the first one's optimum;
 *  - an existing sweep.db is not overwritten;
 *  - units of work (sweep_units.c, white box): categorical axes and Latin
 *    hypercubes are not chained, the rigid case is its own unit,
 *    sweep.segments cuts a chain into runs (and is refused where there is
 *    nothing to cut, naming file, line and column), the default segments
 *    keep R ranks busy, and the largest unit by measured cost goes first.
 * argv[1]: the source root.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "flexpm/sim.h"
#include "flexpm/sweep.h"
#include "sweep_impl.h"
#include "sweep_point.h"

static const char *root;
static char tmpdir[256];

static char *path_of(const char *rel)
{
  static char buf[8][1024];
  static int k;
  k = (k + 1) % 8;
  snprintf(buf[k], sizeof buf[k], "%s/%s", root, rel);
  return buf[k];
}

static char *out_of(const char *name)
{
  static char buf[8][1024];
  static int k;
  k = (k + 1) % 8;
  snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
  return buf[k];
}

static fpm_sweep *load(const char *rel)
{
  fpm_sweep *sw;
  fpm_error e;
  if (fpm_sweep_load(path_of(rel), NULL, 0, &sw, &e) != FPM_OK) fail_msg("load %s: %s", rel, e.msg);
  return sw;
}

static fpm_sweep_outcome run(const fpm_sweep *sw, const char *dir)
{
  fpm_sweep_run_opts o = {dir, NULL, 0, NULL, 1, 0};
  fpm_sweep_outcome out;
  fpm_error e;
  if (fpm_sweep_run(sw, &o, &out, &e) != FPM_OK) fail_msg("run: %s", e.msg);
  return out;
}

/* ---- sweep.csv ------------------------------------------------------------ */

typedef struct {
  int nrows, ncols;
  char *cell[64][160];
} csv;

/* A small reader: fields without quotes are enough except for the message,
 * which is the last field and may be quoted. */
static void read_csv(const char *path, csv *t)
{
  FILE *f = fopen(path, "r");
  char line[65536];
  assert_non_null(f);
  memset(t, 0, sizeof *t);
  while (fgets(line, sizeof line, f) && t->nrows < 64) {
    line[strcspn(line, "\n")] = '\0';
    int c = 0;
    char *p = line;
    while (p && c < 160) {
      char *end;
      if (*p == '"') {
        end = strchr(p + 1, '"');
        while (end && end[1] == '"')
          end = strchr(end + 2, '"');
        *end = '\0';
        t->cell[t->nrows][c++] = strdup(p + 1);
        p = end[1] == ',' ? end + 2 : NULL;
        continue;
      }
      end = strchr(p, ',');
      if (end) *end = '\0';
      t->cell[t->nrows][c++] = strdup(p);
      p = end ? end + 1 : NULL;
    }
    if (t->nrows == 0) t->ncols = c;
    assert_int_equal(c, t->ncols);
    t->nrows++;
  }
  fclose(f);
}

static void free_csv(csv *t)
{
  for (int r = 0; r < t->nrows; r++)
    for (int c = 0; c < t->ncols; c++)
      free(t->cell[r][c]);
}

static int col(const csv *t, const char *name)
{
  for (int c = 0; c < t->ncols; c++)
    if (!strcmp(t->cell[0][c], name)) return c;
  fail_msg("no column %s", name);
  return -1;
}

static double num(const csv *t, int row, const char *name)
{
  const char *s = t->cell[row][col(t, name)];
  return s[0] ? strtod(s, NULL) : NAN;
}

static char *csv_path(const char *dir)
{
  static char p[1200];
  snprintf(p, sizeof p, "%s/sweep.csv", dir);
  return p;
}

/* ---- the points ----------------------------------------------------------- */

static void stiffness_cases(void **st)
{
  (void)st;
  fpm_sweep *sw = load("configs/sweep_stiffness.yaml");
  assert_int_equal(fpm_sweep_npoints(sw), 10);
  assert_int_equal(fpm_sweep_naxes(sw), 1);
  assert_string_equal(fpm_sweep_axis_name(sw, 0), "link.youngs_modulus");
  assert_string_equal(fpm_sweep_point_label(sw, 0, 0), "rigid");
  assert_true(fpm_sweep_point_value(sw, 1, 0) == 73e9);
  assert_true(fpm_sweep_point_value(sw, 9, 0) == 730e9);
  /* A geometric series: the ratio 10^(1/8) between neighbours, to the
   * few ulps of x · 10^u and of the quotient. */
  for (int k = 1; k < 9; k++) {
    double q = fpm_sweep_point_value(sw, k + 1, 0) / fpm_sweep_point_value(sw, k, 0);
    assert_true(fabs(q / pow(10.0, 0.125) - 1.0) < 8 * 2.3e-16);
  }
  fpm_config *cfg;
  fpm_error e;
  assert_int_equal(fpm_sweep_point_config(sw, 0, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_config_params(cfg)->modes, 0);
  fpm_config_free(cfg);
  assert_int_equal(fpm_sweep_point_config(sw, 5, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_config_params(cfg)->modes, 3);
  assert_true(fpm_config_params(cfg)->youngs_modulus == fpm_sweep_point_value(sw, 5, 0));
  fpm_config_free(cfg);
  fpm_sweep_free(sw);
}

static void factorial_order(void **st)
{
  (void)st;
  static const char *kp[] = {"8000", "8000", "8000", "12000", "12000", "12000"};
  static const char *kd[] = {"300", "500", "700", "300", "500", "700"};
  fpm_sweep *sw = load("tests/sweep/two_axes.yaml");
  assert_int_equal(fpm_sweep_npoints(sw), 6);
  for (int k = 0; k < 6; k++) {
    assert_string_equal(fpm_sweep_point_label(sw, k, 0), kp[k]);
    assert_string_equal(fpm_sweep_point_label(sw, k, 1), kd[k]);
  }
  fpm_sweep_free(sw);
}

static void latin_hypercube(void **st)
{
  (void)st;
  fpm_sweep *a = load("tests/sweep/lhs.yaml"), *b = load("tests/sweep/lhs.yaml");
  assert_int_equal(fpm_sweep_npoints(a), 5);
  int seen[2][5] = {{0}};
  for (int k = 0; k < 5; k++) {
    double kp = fpm_sweep_point_value(a, k, 0), kd = fpm_sweep_point_value(a, k, 1);
    /* Same seed, same points, bit for bit. */
    assert_true(kp == fpm_sweep_point_value(b, k, 0) && kd == fpm_sweep_point_value(b, k, 1));
    double u0 = (kp - 5000) / 15000, u1 = log(kd / 100) / log(10);
    assert_true(u0 > 0 && u0 < 1 && u1 > 0 && u1 < 1);
    seen[0][(int)(u0 * 5)]++;
    seen[1][(int)(u1 * 5)]++;
  }
  for (int s = 0; s < 5; s++)
    assert_true(seen[0][s] == 1 && seen[1][s] == 1);
  fpm_sweep_free(a);
  fpm_sweep_free(b);
}

/* ---- the run -------------------------------------------------------------- */

/* A point simulated on its own, from its config. */
static void simulate_point(const fpm_sweep *sw, int k, double *ts, double *rms)
{
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  assert_int_equal(fpm_sweep_point_config(sw, k, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_model_create(fpm_config_params(cfg), &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  const fpm_metric *T = fpm_sim_get_metric(s, FPM_M_SETTLING_TIME);
  *ts = T->defined ? T->value : NAN;
  *rms = fpm_sim_get_metric(s, FPM_M_RESIDUAL_RMS)->value;
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
}

static void stiffness_rows(void **st)
{
  (void)st;
  fpm_sweep *sw = load("configs/sweep_stiffness.yaml");
  const char *dir = out_of("stiffness");
  fpm_sweep_outcome out = run(sw, dir);
  assert_int_equal(out.points, 10);
  assert_int_equal(out.failed, 0);
  csv t;
  read_csv(csv_path(dir), &t);
  assert_int_equal(t.nrows, 11);
  assert_string_equal(t.cell[0][0], "point");
  assert_string_equal(t.cell[0][1], "link.youngs_modulus");
  for (int k = 0; k < 10; k++) {
    double ts, rms;
    simulate_point(sw, k, &ts, &rms);
    assert_string_equal(t.cell[k + 1][col(&t, "status")], "ok");
    /* The shortest exact digits: the same doubles. */
    assert_true(num(&t, k + 1, "settling_time") == ts);
    assert_true(num(&t, k + 1, "residual_rms") == rms);
    print_message("%-8s settling %.4f ms, residual %.3f um, min damping %.5f\n", t.cell[k + 1][1],
                  1e3 * ts, 1e6 * rms, num(&t, k + 1, "min_damping_ratio"));
  }
  /* The rigid case is configs/rigid.yaml's model (the PZT is off in both). */
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  assert_int_equal(fpm_config_load(path_of("configs/rigid.yaml"), NULL, 0, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_model_create(fpm_config_params(cfg), &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  assert_true(
    fabs(fpm_sim_get_metric(s, FPM_M_SETTLING_TIME)->value - num(&t, 1, "settling_time")) < 1e-12);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  free_csv(&t);
  /* The same sweep into an existing directory is refused. */
  fpm_sweep_run_opts o = {dir, NULL, 0, NULL, 1, 0};
  assert_int_not_equal(fpm_sweep_run(sw, &o, &out, &e), FPM_OK);
  assert_non_null(strstr(e.msg, "exists"));
  fpm_sweep_free(sw);
}

static void failed_point_recorded(void **st)
{
  (void)st;
  fpm_sweep *sw = load("tests/sweep/fail_point.yaml");
  const char *dir = out_of("fail_point");
  fpm_sweep_outcome out = run(sw, dir);
  assert_int_equal(out.points, 2);
  assert_int_equal(out.failed, 1);
  csv t;
  read_csv(csv_path(dir), &t);
  assert_int_equal(t.nrows, 3);
  assert_string_equal(t.cell[1][col(&t, "status")], "failed");
  assert_non_null(strstr(t.cell[1][col(&t, "message")], "max_steps"));
  assert_true(isnan(num(&t, 1, "settling_time")));
  assert_string_equal(t.cell[2][col(&t, "status")], "ok");
  assert_true(num(&t, 2, "settling_time") > 0.03);
  free_csv(&t);
  fpm_sweep_free(sw);
}

static void bad_value_names_point(void **st)
{
  (void)st;
  fpm_sweep *sw;
  fpm_error e;
  const char *sets[] = {"link.density=-1"};
  assert_int_equal(fpm_sweep_load(path_of("tests/sweep/two_axes.yaml"), sets, 1, &sw, &e),
                   FPM_ERR_CONFIG);
  print_message("%s\n", e.msg);
  assert_non_null(strstr(e.msg, "point 1"));
  assert_non_null(strstr(e.msg, "link.density"));
  const char *bad_key[] = {"sweep.samples=3"};
  assert_int_equal(fpm_sweep_load(path_of("tests/sweep/two_axes.yaml"), bad_key, 1, &sw, &e),
                   FPM_ERR_CONFIG);
  assert_non_null(strstr(e.msg, "latin_hypercube"));
}

/* ---- re-optimization ------------------------------------------------------ */

static cJSON *optimum_json(const char *dir, int point)
{
  char p[1300];
  snprintf(p, sizeof p, "%s/points/%04d/optimum.json", dir, point);
  FILE *f = fopen(p, "rb");
  assert_non_null(f);
  static char text[1 << 20];
  size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = '\0';
  fclose(f);
  cJSON *j = cJSON_Parse(text);
  assert_non_null(j);
  return j;
}

static void reoptimized(void **st)
{
  (void)st;
  fpm_sweep *sw = load("tests/sweep/reopt.yaml");
  const char *dir = out_of("reopt");
  fpm_sweep_outcome out = run(sw, dir);
  assert_int_equal(out.failed, 0);
  csv t;
  read_csv(csv_path(dir), &t);
  for (int k = 0; k < 2; k++) {
    assert_true(num(&t, k + 1, "feasible") == 1);
    /* The optimum's design.yaml simulated again gives the opt.* columns. */
    char p[1300];
    snprintf(p, sizeof p, "%s/points/%04d/design.yaml", dir, k + 1);
    fpm_config *cfg;
    fpm_model *m;
    fpm_sim *s;
    fpm_error e;
    assert_int_equal(fpm_config_load(p, NULL, 0, &cfg, &e), FPM_OK);
    assert_true(fpm_config_params(cfg)->density == fpm_sweep_point_value(sw, k, 0));
    assert_true(fpm_config_params(cfg)->kf == num(&t, k + 1, "opt.pzt.kf"));
    assert_int_equal(fpm_model_create(fpm_config_params(cfg), &m, &e), FPM_OK);
    assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
    assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
    assert_true(fpm_sim_get_metric(s, FPM_M_RESIDUAL_RMS)->value ==
                num(&t, k + 1, "opt.residual_rms"));
    print_message("density %s: settling %.4f -> %.4f ms, kf %.1f, %g evaluations\n",
                  t.cell[k + 1][1], 1e3 * num(&t, k + 1, "settling_time"),
                  1e3 * num(&t, k + 1, "opt.settling_time"), num(&t, k + 1, "opt.pzt.kf"),
                  num(&t, k + 1, "evaluations"));
    fpm_sim_free(s);
    fpm_model_free(m);
    fpm_config_free(cfg);
  }
  /* Warm start: point 2 starts where point 1 ended. */
  cJSON *j1 = optimum_json(dir, 1), *j2 = optimum_json(dir, 2);
  const cJSON *v1 = cJSON_GetObjectItem(j1, "variables")->child;
  const cJSON *v2 = cJSON_GetObjectItem(j2, "variables")->child;
  for (; v1 && v2; v1 = v1->next, v2 = v2->next)
    assert_true(cJSON_GetObjectItem(v2, "start")->valuedouble ==
                cJSON_GetObjectItem(v1, "optimum")->valuedouble);
  cJSON_Delete(j1);
  cJSON_Delete(j2);
  free_csv(&t);
  fpm_sweep_free(sw);
}

/* ---- units of work ------------------------------------------------------------ */

/* A sweep file written into the test's folder (paths in it absolute). */
static const char *sweep_file(const char *name, const char *text)
{
  const char *p = out_of(name);
  FILE *f = fopen(p, "w");
  assert_non_null(f);
  fprintf(f, "sweep:\n  system: %s\n  reoptimize: %s\n%s", path_of("configs/tip_patch.yaml"),
          path_of("configs/study_gains.yaml"), text);
  fclose(f);
  return p;
}

static fpm_sweep *load_sets(const char *path, const char *set)
{
  fpm_sweep *sw;
  fpm_error e;
  if (fpm_sweep_load(path, set ? &set : NULL, set ? 1 : 0, &sw, &e) != FPM_OK)
    fail_msg("load %s: %s", path, e.msg);
  return sw;
}

/* The units of a plan as "first+count" text, e.g. "0+1 1+2 3+3". */
static const char *units_text(const fpm_sweep *sw, int ranks)
{
  static char buf[512];
  fpm_sweep_plan p;
  fpm_error e;
  assert_int_equal(fpm_sweep_plan_make(sw, ranks, &p, &e), FPM_OK);
  buf[0] = 0;
  for (int u = 0; u < p.nunits; u++)
    snprintf(buf + strlen(buf), sizeof buf - strlen(buf), "%s%d+%d", u ? " " : "", p.unit[u].first,
             p.unit[u].count);
  fpm_sweep_plan_free(&p);
  return buf;
}

static void units_and_segments(void **st)
{
  (void)st;
  /* Materials are categorical: nine units on any number of ranks. */
  fpm_sweep *sw = load("configs/sweep_materials.yaml");
  assert_int_equal(fpm_sweep_chain_length(sw), 0);
  assert_string_equal(units_text(sw, 2), "0+1 1+1 2+1 3+1 4+1 5+1 6+1 7+1 8+1");
  fpm_sweep_free(sw);
  /* Two chains of two: whole on 1 or 2 ranks, cut for 3. */
  sw = load("tests/sweep/reopt_units.yaml");
  assert_string_equal(units_text(sw, 1), "0+2 2+2");
  assert_string_equal(units_text(sw, 2), "0+2 2+2");
  assert_int_equal(fpm_sweep_default_segments(sw, 3), 2);
  fpm_sweep_free(sw);
  sw = load_sets(path_of("tests/sweep/reopt_units.yaml"), "sweep.segments=2");
  assert_string_equal(units_text(sw, 1), "0+1 1+1 2+1 3+1");
  fpm_sweep_free(sw);
  /* One numeric chain with the rigid case: the rigid case alone, then
   * one run per rank (sizes differing by one at most). */
  const char *f = sweep_file("chain.yaml",
                             "axes:\n  - key: link.youngs_modulus\n    rigid: true\n"
                             "    range: {from: 73e9, to: 730e9, count: 5}\n");
  sw = load_sets(f, NULL);
  assert_int_equal(fpm_sweep_chain_length(sw), 5);
  assert_string_equal(units_text(sw, 1), "0+1 1+5");
  assert_string_equal(units_text(sw, 2), "0+1 1+2 3+3");
  assert_string_equal(units_text(sw, 4), "0+1 1+1 2+1 3+1 4+2");
  assert_int_equal(fpm_sweep_default_segments(sw, 8), 5);
  /* The largest first: 3 points, then 2, then the rigid case; until the
   * rigid case is measured to cost more. */
  fpm_sweep_plan p;
  fpm_sweep_costs c;
  fpm_error e;
  assert_int_equal(fpm_sweep_plan_make(sw, 2, &p, &e), FPM_OK);
  fpm_sweep_costs_init(&c);
  assert_true(fpm_sweep_unit_cost(&p, 2, &c) > fpm_sweep_unit_cost(&p, 1, &c));
  assert_int_equal(fpm_sweep_plan_next(&p, &c), 2);
  fpm_sweep_row rigid = {.k = 0, .done = 1, .wall_s = 100.0};
  fpm_sweep_costs_add(&c, sw, &p, &rigid);
  assert_int_equal(fpm_sweep_plan_next(&p, &c), 0);
  assert_int_equal(fpm_sweep_plan_next(&p, &c), 1);
  assert_int_equal(fpm_sweep_plan_next(&p, &c), -1);
  fpm_sweep_plan_free(&p);
  fpm_sweep_free(sw);
  /* warm_start none and Latin hypercubes: one point per unit. */
  sw = load_sets(f, "sweep.warm_start=none");
  assert_string_equal(units_text(sw, 1), "0+1 1+1 2+1 3+1 4+1 5+1");
  fpm_sweep_free(sw);
}

/* sweep.segments where it cannot apply: bad input at its line and column. */
static void segments_refused(void **st)
{
  (void)st;
  static const struct {
    const char *text, *want;
  } cases[] = {
    {"  segments: 2\naxes:\n  - {materials: [aluminium, steel]}\n", "categorical"},
    {"  segments: 4\naxes:\n  - {key: link.density, values: [2700, 2800, 2900]}\n", "give 1 to 3"},
    {"  segments: 2\n  warm_start: none\naxes:\n  - {key: link.density, values: [2700, 2800]}\n",
     "warm_start: neighbour"},
    {"  segments: 0\naxes:\n  - {key: link.density, values: [2700, 2800]}\n", "sweep.segments"},
    {"  segments: 2\n  design: latin_hypercube\n  samples: 4\naxes:\n"
     "  - {key: link.density, range: {from: 2700, to: 2900, count: 2}}\n",
     "Latin hypercube"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char name[32], where[64];
    snprintf(name, sizeof name, "seg%zu.yaml", i);
    const char *f = sweep_file(name, cases[i].text);
    fpm_sweep *sw = NULL;
    fpm_error e;
    assert_int_equal(fpm_sweep_load(f, NULL, 0, &sw, &e), FPM_ERR_CONFIG);
    print_message("%s\n", e.msg);
    snprintf(where, sizeof where, "%s:4:13: ", name);
    assert_non_null(strstr(e.msg, where));
    assert_non_null(strstr(e.msg, cases[i].want));
  }
  /* Without a reoptimize: no such use either (from --set: no position). */
  fpm_sweep *sw = NULL;
  fpm_error e;
  const char *set = "sweep.segments=2";
  assert_int_equal(fpm_sweep_load(path_of("configs/sweep_stiffness.yaml"), &set, 1, &sw, &e),
                   FPM_ERR_CONFIG);
  assert_non_null(strstr(e.msg, "reoptimize"));
}

int main(int argc, char **argv)
{
  root = argc > 1 ? argv[1] : ".";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/flexpm_sweepXXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(stiffness_cases),       cmocka_unit_test(factorial_order),
    cmocka_unit_test(latin_hypercube),       cmocka_unit_test(stiffness_rows),
    cmocka_unit_test(failed_point_recorded), cmocka_unit_test(bad_value_names_point),
    cmocka_unit_test(reoptimized),           cmocka_unit_test(units_and_segments),
    cmocka_unit_test(segments_refused),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (system(cmd) != 0) rc = rc ? rc : 1;
  return rc;
}
