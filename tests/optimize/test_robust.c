/* test_robust.c — robust studies (scenarios, scatter; src/study/cases.c,
 * study_eval.c):
 *  - each case's objective and constraints are those of the nominal study
 *    of its scenario, bit for bit; the worst-case KS aggregate lies within
 *    [max, max + ln S / ρ] and the mean is the mean;
 *  - the aggregate's gradient against central differences, at a switch of
 *    the worst case (robust_switch.yaml, found by bisection on k_f);
 *  - a scatter: the Latin hypercube puts one sample in each stratum of
 *    every key, the truncated normal stays within its bounds, and a
 *    relative scatter of a design variable evaluates p = factor · x with
 *    the gradient by the chain rule;
 *  - the robust optimum of robust_gains.yaml, re-simulated scenario by
 *    scenario from design.yaml with each scenario's `set` list, meets every
 *    limit in every scenario, with the metrics optimum.json gives;
 *  - a case that fails at run time fails the design, naming the case and
 *    the key to change;
 *  - a process that may use two CPUs evaluates the cases on two threads
 *    (src/study/cases_threads.c), one bound to a CPU on one: the same
 *    optimum.json and design.yaml, byte for byte, and the same failure,
 *    and study.db says how many threads there were.
 * argv[1]: the source root.
 */
#define _GNU_SOURCE /* sched_setaffinity, CPU_* */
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
#include <sched.h>

#include "cases_threads.h" /* white box: the cases on a given number of threads */
#include "flexpm/config.h"
#include "flexpm/files.h"
#include "flexpm/random.h"
#include "flexpm/recorder.h"
#include "flexpm/run.h"
#include "flexpm/sim.h"
#include "flexpm/study_eval.h"

static const char *root;
static char tmpdir[256];

/* Tight integration: the differences below are of f, not of its error. */
static const char *const tight[] = {"simulation.rtol=1e-10", "simulation.atol=1e-14"};

static fpm_study *load(const char *rel, const char *const *extra, int nextra)
{
  const char *sets[16] = {tight[0], tight[1]};
  int n = 2;
  for (int i = 0; i < nextra; i++)
    sets[n++] = extra[i];
  char *path = fpm_path_printf("%s/%s", root, rel);
  fpm_study *st;
  fpm_error e;
  if (fpm_study_load(path, sets, n, &st, &e) != FPM_OK) fail_msg("load %s: %s", rel, e.msg);
  free(path);
  return st;
}

static fpm_study_eval *evaluator(const fpm_study *st, fpm_opt_problem *p)
{
  fpm_study_eval *ev;
  fpm_error e;
  if (fpm_study_eval_create(st, &ev, &e) != FPM_OK) fail_msg("evaluator: %s", e.msg);
  fpm_study_eval_problem(ev, p);
  return ev;
}

/* f (and grad, c when not NULL) at x; must succeed. */
static double eval(fpm_study_eval *ev, const double *x, double *grad)
{
  static double c[FPM_OPT_MAX_CONS], J[FPM_OPT_MAX_CONS * FPM_OPT_MAX_VARS];
  double f;
  if (fpm_study_evaluate(x, &f, grad, c, grad ? J : NULL, ev) != FPM_EVAL_OK)
    fail_msg("evaluation: %s", fpm_study_eval_error(ev)->msg);
  return f;
}

/* ---- cases against nominal studies ------------------------------------- */

static void test_cases_are_nominal_studies(void **state)
{
  (void)state;
  fpm_study *st = load("tests/optimize/robust_gains.yaml", NULL, 0);
  fpm_opt_problem p;
  fpm_study_eval *ev = evaluator(st, &p);
  static double c[FPM_OPT_MAX_CONS];
  double f;
  assert_int_equal(fpm_study_evaluate(p.x0, &f, NULL, c, NULL, ev), FPM_EVAL_OK);
  int S = fpm_study_eval_ncases(ev), w;
  assert_int_equal(S, 3);
  double worst = fpm_study_eval_worst(ev, &w), rho = fpm_study_ks_rho(st);
  print_message("KS %.12g, worst %.12g (case %s), bound %.3g\n", f, worst,
                fpm_study_eval_case_name(ev, w), log(S) / rho);
  assert_true(f >= worst && f <= worst + log(S) / rho);
  /* Each case: the nominal gains study with the scenario's overrides. */
  for (int s = 0; s < S; s++) {
    const fpm_study_case *cs = fpm_study_case_at(st, s);
    fpm_study *nom = load("configs/study_gains.yaml", (const char *const *)cs->sets, cs->nsets);
    fpm_opt_problem q;
    fpm_study_eval *ne = evaluator(nom, &q);
    static double cn[FPM_OPT_MAX_CONS];
    double fn;
    assert_int_equal(fpm_study_evaluate(p.x0, &fn, NULL, cn, NULL, ne), FPM_EVAL_OK);
    assert_true(fn == fpm_study_eval_case_f(ev, s)); /* bit for bit */
    /* Its rows in the robust problem are the nominal ones. */
    for (int j = 0; j < p.m; j++) {
      if (fpm_study_eval_con_case(ev, j) != s) continue;
      const char *name = fpm_study_eval_con_name(ev, j), *at = strchr(name, '@');
      assert_non_null(at);
      assert_string_equal(at + 1, cs->name);
      int found = 0;
      for (int k = 0; k < q.m; k++)
        if (!strncmp(fpm_study_eval_con_name(ne, k), name, (size_t)(at - name)) &&
            fpm_study_eval_con_name(ne, k)[at - name] == '\0') {
          assert_true(cn[k] == c[j]);
          found = 1;
        }
      assert_true(found);
    }
    fpm_study_eval_free(ne);
    fpm_study_free(nom);
  }
  /* The mean is the mean. */
  const char *mean[] = {"study.aggregate=mean"};
  fpm_study *sm = load("tests/optimize/robust_gains.yaml", mean, 1);
  fpm_opt_problem pm;
  fpm_study_eval *em = evaluator(sm, &pm);
  double fm = eval(em, p.x0, NULL), want = 0.0;
  for (int s = 0; s < S; s++)
    want += fpm_study_eval_case_f(ev, s) / S;
  assert_true(fabs(fm - want) <= 1e-15 * want);
  fpm_study_eval_free(em);
  fpm_study_free(sm);
  fpm_study_eval_free(ev);
  fpm_study_free(st);
}

/* ---- the gradient at a switch of the worst case ------------------------ */

/* f_fast − f_tool at k_f (k_p, k_d as in x). */
static double gap(fpm_study_eval *ev, double *x, double kf)
{
  x[2] = kf;
  eval(ev, x, NULL);
  return fpm_study_eval_case_f(ev, 0) - fpm_study_eval_case_f(ev, 1);
}

/* Central differences of fourth order: h_k = 1e-4 of the variable's scale.
 * The integration error of f at rtol 1e-10 is some 1e-10 × f, far below
 * h² f''' of the KS aggregate at the switch. */
static void check_gradient(fpm_study_eval *ev, const fpm_opt_problem *p, const double *x0)
{
  double g[FPM_OPT_MAX_VARS], x[FPM_OPT_MAX_VARS];
  eval(ev, x0, g);
  for (int k = 0; k < p->n; k++) {
    double h = 1e-4 * p->x_scale[k], fd;
    memcpy(x, x0, (size_t)p->n * sizeof *x);
    x[k] = x0[k] + h;
    double f1 = eval(ev, x, NULL);
    x[k] = x0[k] - h;
    double fm1 = eval(ev, x, NULL);
    x[k] = x0[k] + 2 * h;
    double f2 = eval(ev, x, NULL);
    x[k] = x0[k] - 2 * h;
    double fm2 = eval(ev, x, NULL);
    fd = (8.0 * (f1 - fm1) - (f2 - fm2)) / (12.0 * h);
    print_message("  df/dx_%d: exact %.10g, differences %.10g (rel %.2e)\n", k, g[k], fd,
                  fabs(g[k] - fd) / fmax(fabs(g[k]), 1e-300));
    assert_true(fabs(g[k] - fd) <= 2e-4 * fabs(g[k]) + 1e-9 / p->x_scale[k]);
  }
}

static void test_gradient_at_switch(void **state)
{
  (void)state;
  fpm_study *st = load("tests/optimize/robust_switch.yaml", NULL, 0);
  fpm_opt_problem p;
  fpm_study_eval *ev = evaluator(st, &p);
  double x[3] = {2000.0, 2000.0, 0.0}, lo = 0.0, hi = 1000.0;
  double glo = gap(ev, x, lo), ghi = gap(ev, x, hi);
  assert_true(glo > 0.0 && ghi < 0.0); /* the worst case switches in [0, 1000] */
  for (int it = 0; it < 30 && hi - lo > 1e-6; it++) {
    double mid = 0.5 * (lo + hi), g = gap(ev, x, mid);
    if (g > 0.0)
      lo = mid;
    else
      hi = mid;
  }
  x[2] = 0.5 * (lo + hi);
  eval(ev, x, NULL);
  double w0 = fpm_study_eval_case_weight(ev, 0);
  print_message("switch at k_f = %.6f: f_fast %.10g, f_tool %.10g, weights %.3f / %.3f\n", x[2],
                fpm_study_eval_case_f(ev, 0), fpm_study_eval_case_f(ev, 1), w0,
                fpm_study_eval_case_weight(ev, 1));
  assert_true(w0 > 0.3 && w0 < 0.7);
  check_gradient(ev, &p, x);
  /* and away from it, where one case carries the aggregate */
  x[2] = 600.0;
  check_gradient(ev, &p, x);
  fpm_study_eval_free(ev);
  fpm_study_free(st);
}

/* ---- a scatter --------------------------------------------------------- */

static void test_scatter(void **state)
{
  (void)state;
  fpm_study *st = load("tests/optimize/robust_scatter.yaml", NULL, 0);
  int S = fpm_study_ncases(st), seenE[4] = {0}, seenK[4] = {0};
  assert_int_equal(S, 4);
  double a = fpm_normal_cdf((69e9 - 73e9) / 2e9), b = fpm_normal_cdf((77e9 - 73e9) / 2e9);
  for (int s = 0; s < S; s++) {
    const fpm_study_case *c = fpm_study_case_at(st, s);
    char want[24];
    snprintf(want, sizeof want, "sample_%d", s + 1);
    assert_string_equal(c->name, want);
    assert_int_equal(c->nscatter, 2);
    double E = c->scatter_value[0], kf = c->scatter_value[1];
    assert_true(E >= 69e9 && E <= 77e9);
    assert_true(c->params.youngs_modulus == E);
    /* one sample per stratum of the (truncated) distribution */
    seenE[(int)floor(4.0 * (fpm_normal_cdf((E - 73e9) / 2e9) - a) / (b - a))]++;
    seenK[(int)floor(4.0 * (kf - 0.95) / 0.1)]++;
    assert_true(c->factor[1] == kf && c->factor[0] == 1.0 && c->factor[2] == 1.0);
  }
  for (int i = 0; i < 4; i++)
    assert_true(seenE[i] == 1 && seenK[i] == 1);
  /* Case 2 is the system with its E and k_d = factor · x, its gradient by
   * the chain rule. */
  fpm_opt_problem p;
  fpm_study_eval *ev = evaluator(st, &p);
  double g[3];
  eval(ev, p.x0, g);
  const fpm_study_case *c = fpm_study_case_at(st, 1);
  fpm_params q = c->params;
  fpm_design_eval *de;
  fpm_error e;
  assert_int_equal(fpm_design_eval_create(&q, fpm_study_problem(st), &de, &e), FPM_OK);
  double x[3] = {p.x0[0], c->factor[1] * p.x0[1], p.x0[2]}, f, gd[3];
  static double cc[FPM_OPT_MAX_CONS], J[FPM_OPT_MAX_CONS * 3];
  assert_int_equal(fpm_design_evaluate(x, &f, gd, cc, J, de), FPM_EVAL_OK);
  assert_true(f == fpm_study_eval_case_f(ev, 1));
  const fpm_metric *M = fpm_study_eval_case_metric(ev, 1, FPM_M_SETTLING_SURROGATE);
  const fpm_metric *N = fpm_design_eval_metric(de, FPM_M_SETTLING_SURROGATE);
  assert_true(fabs(M->grad[1] - c->factor[1] * N->grad[1]) <= 1e-14 * fabs(M->grad[1]));
  assert_true(M->grad[0] == N->grad[0]);
  fpm_design_eval_free(de);
  fpm_study_eval_free(ev);
  fpm_study_free(st);
}

/* ---- the robust optimum, scenario by scenario -------------------------- */

static cJSON *read_json(const char *path)
{
  char *text = NULL;
  size_t len;
  assert_int_equal(fpm_file_read_max(path, 1L << 26, &text, &len, NULL), 0);
  cJSON *j = cJSON_Parse(text);
  assert_non_null(j);
  free(text);
  return j;
}

static double num(const cJSON *o, const char *k)
{
  const cJSON *v = cJSON_GetObjectItem(o, k);
  return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* Simulate design.yaml with the scenario's --set list and check its limits. */
static void check_scenario(const char *design, const cJSON *sc, double ctol)
{
  const char *sets[16];
  int n = 0;
  const cJSON *v;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(sc, "set"))
    sets[n++] = v->valuestring;
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_stability stab;
  fpm_error e;
  if (fpm_config_load(design, sets, n, &cfg, &e) != FPM_OK) fail_msg("%s", e.msg);
  assert_int_equal(fpm_model_create(fpm_config_params(cfg), &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  assert_int_equal(fpm_stability_margins(m, NULL, 0, &stab, &e), FPM_OK);
  double V = fpm_sim_get_metric(s, FPM_M_PEAK_VOLTAGE)->exact_max;
  double F = fpm_sim_get_metric(s, FPM_M_PEAK_FORCE)->exact_max, zmin = INFINITY;
  for (int k = 0; k < stab.nmodes; k++)
    zmin = fmin(zmin, stab.zeta[k]);
  const cJSON *mt = cJSON_GetObjectItem(sc, "metrics");
  double ts = fpm_sim_get_metric(s, FPM_M_SETTLING_TIME)->value;
  print_message("  %s: peak %.4g V, %.4g N, smallest damping %.4g, settles %.6g s (optimum.json "
                "%.6g s)\n",
                cJSON_GetStringValue(cJSON_GetObjectItem(sc, "name")), V, F, zmin, ts,
                num(mt, "settling_time"));
  assert_true(V <= 200.0 * (1.0 + ctol));
  assert_true(F <= 200.0 * (1.0 + ctol));
  assert_true(zmin >= 0.002 - 1e-3 * ctol && stab.stable);
  /* design.yaml re-simulated is the optimum the study reported */
  assert_true(fabs(ts - num(mt, "settling_time")) <= 1e-9);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
}

static void test_optimum_holds_in_every_scenario(void **state)
{
  (void)state;
  char *path = fpm_path_printf("%s/tests/optimize/robust_gains.yaml", root);
  char *dir = fpm_path_printf("%s/robust", tmpdir);
  fpm_study *st;
  fpm_error e;
  assert_int_equal(fpm_study_load(path, NULL, 0, &st, &e), FPM_OK);
  fpm_study_run_opts o = {dir, 0, NULL, 0, NULL, path, NULL, 0, NULL, 1, NULL, NULL, 0};
  fpm_study_outcome out;
  if (fpm_study_run(st, &o, &out, &e) != FPM_OK) fail_msg("run: %s", e.msg);
  assert_true(out.feasible);
  char *opt = fpm_path_printf("%s/optimum.json", dir),
       *design = fpm_path_printf("%s/design.yaml", dir);
  cJSON *j = read_json(opt), *sc;
  const cJSON *r = cJSON_GetObjectItem(j, "robust");
  print_message("worst case: start %.6g, optimum %.6g (%s)\n",
                num(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "worst"), "start"), "objective"),
                num(cJSON_GetObjectItem(cJSON_GetObjectItem(r, "worst"), "optimum"), "objective"),
                cJSON_GetStringValue(cJSON_GetObjectItem(
                  cJSON_GetObjectItem(cJSON_GetObjectItem(r, "worst"), "optimum"), "case")));
  assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "scenarios")), 3);
  cJSON_ArrayForEach (sc, cJSON_GetObjectItem(j, "scenarios"))
    check_scenario(design, sc, fpm_study_optimizer(st)->ctol);
  cJSON_Delete(j);
  free(opt);
  free(design);
  free(dir);
  free(path);
  fpm_study_free(st);
}

/* ---- a case that fails ------------------------------------------------- */

static void test_failing_case(void **state)
{
  (void)state;
  char *path = fpm_path_printf("%s/fail.yaml", tmpdir);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fprintf(f,
          "study:\n  system: %s/configs/tip_patch.yaml\n  problem: %s/problems/gains.yaml\n"
          "scenarios:\n  - {name: fine, set: [trajectory.direction_deg=30]}\n"
          "  - {name: bad, set: [simulation.max_steps=5]}\n",
          root, root);
  fclose(f);
  fpm_study *st;
  fpm_error e;
  assert_int_equal(fpm_study_load(path, NULL, 0, &st, &e), FPM_OK);
  fpm_opt_problem p;
  fpm_study_eval *ev = evaluator(st, &p);
  static double c[FPM_OPT_MAX_CONS];
  double fx;
  assert_int_equal(fpm_study_evaluate(p.x0, &fx, NULL, c, NULL, ev), FPM_EVAL_FAILED);
  const char *msg = fpm_study_eval_error(ev)->msg;
  print_message("%s\n", msg);
  assert_non_null(strstr(msg, "case 'bad'"));
  assert_non_null(strstr(msg, "max_steps"));
  assert_int_equal(fpm_study_eval_case_status(ev, 0), FPM_EVAL_OK);
  fpm_study_eval_free(ev);
  fpm_study_free(st);
  free(path);
}

/* ---- the cases on two threads ----------------------------------------- */

/* Run study file PATH into DIR on the CPUs this process may use now; the
 * status, and the error in *e. */
static fpm_status run_study(const char *path, const char *dir, fpm_error *e)
{
  fpm_study *st;
  assert_int_equal(fpm_study_load(path, NULL, 0, &st, e), FPM_OK);
  fpm_study_run_opts o = {dir, 0, NULL, 0, NULL, path, NULL, 0, NULL, 1, NULL, NULL, 0};
  fpm_study_outcome out;
  fpm_status s = fpm_study_run(st, &o, &out, e);
  fpm_study_free(st);
  return s;
}

static char *file_text(const char *dir, const char *name)
{
  char *path = fpm_path_printf("%s/%s", dir, name), *text = NULL;
  size_t len;
  assert_int_equal(fpm_file_read_max(path, 1L << 26, &text, &len, NULL), 0);
  free(path);
  return text;
}

static int meta_int(const char *dir, const char *key)
{
  char *db = fpm_path_printf("%s/study.db", dir), *v = NULL;
  fpm_error e;
  assert_int_equal(fpm_recorder_read_meta(db, key, &v, &e), FPM_OK);
  assert_non_null(v);
  int x = atoi(v);
  free(v);
  free(db);
  return x;
}

/* The study at PATH on all the CPUs, then bound to one: the same result
 * (files or failure); the thread counts recorded when it ran. */
static void threads_against_one(const char *path, const char *name, int expect_ok)
{
  cpu_set_t all, one;
  assert_int_equal(sched_getaffinity(0, sizeof all, &all), 0);
  const int ncpu = CPU_COUNT(&all);
  char *d2 = fpm_path_printf("%s/%s_threads", tmpdir, name),
       *d1 = fpm_path_printf("%s/%s_one_cpu", tmpdir, name);
  fpm_error e2, e1;
  fpm_status s2 = run_study(path, d2, &e2);
  int first = 0;
  while (!CPU_ISSET(first, &all))
    first++;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  assert_int_equal(sched_setaffinity(0, sizeof one, &one), 0);
  fpm_status s1 = run_study(path, d1, &e1);
  assert_int_equal(sched_setaffinity(0, sizeof all, &all), 0);
  assert_int_equal(s2, s1);
  if (expect_ok) {
    assert_int_equal(s2, FPM_OK);
    for (const char *const *f = (const char *const[]){"optimum.json", "design.yaml", NULL}; *f;
         f++) {
      char *a = file_text(d2, *f), *b = file_text(d1, *f);
      assert_string_equal(a, b);
      free(a);
      free(b);
    }
    fpm_study *st;
    assert_int_equal(fpm_study_load(path, NULL, 0, &st, &e1), FPM_OK);
    int want = ncpu < fpm_study_ncases(st) ? ncpu : fpm_study_ncases(st);
    want = want > FPM_MAX_THREADS ? FPM_MAX_THREADS : want;
    fpm_study_free(st);
    assert_int_equal(meta_int(d2, "case_threads"), want);
    assert_int_equal(meta_int(d1, "case_threads"), 1);
    print_message("%s: %d thread(s) and 1: optimum.json and design.yaml the same bytes\n", name,
                  want);
  } else {
    assert_int_not_equal(s2, FPM_OK);
    assert_string_equal(e2.msg, e1.msg);
    print_message("%s: the same failure on either: %s\n", name, e2.msg);
  }
  free(d1);
  free(d2);
}

/* The cases on 2, 3 and 4 threads (more than this machine may have CPUs:
 * the count is the caller's here), against one: the same f, constraints
 * and gradients, bit for bit, and every case's own objective. */
static void test_cases_on_n_threads(void **state)
{
  (void)state;
  fpm_study *st = load("tests/optimize/robust_scatter.yaml", NULL, 0);
  fpm_opt_problem p;
  fpm_study_eval *ev = evaluator(st, &p);
  const int n = p.n, m = p.m, S = fpm_study_eval_ncases(ev);
  double f1, *c1 = calloc((size_t)m, sizeof *c1), g1[FPM_OPT_MAX_VARS],
             *J1 = calloc((size_t)(m * n), sizeof *J1);
  double fk, *ck = calloc((size_t)m, sizeof *ck), gk[FPM_OPT_MAX_VARS],
             *Jk = calloc((size_t)(m * n), sizeof *Jk);
  double *cf = calloc((size_t)S, sizeof *cf);
  assert_true(c1 && J1 && ck && Jk && cf && S >= 4);
  assert_int_equal(fpm_study_evaluate(p.x0, &f1, g1, c1, J1, ev), FPM_EVAL_OK);
  for (int s = 0; s < S; s++)
    cf[s] = fpm_study_eval_case_f(ev, s);
  for (int t = 2; t <= 4; t++) {
    fpm_error e;
    fpm_case_threads *ct = fpm_cases_threads_attach(ev, t, &e);
    assert_non_null(ct);
    assert_int_equal(fpm_cases_threads_count(ct), t);
    assert_int_equal(fpm_study_evaluate(p.x0, &fk, gk, ck, Jk, ev), FPM_EVAL_OK);
    fpm_cases_threads_release(ev, ct);
    assert_memory_equal(&fk, &f1, sizeof fk);
    assert_memory_equal(ck, c1, (size_t)m * sizeof *ck);
    assert_memory_equal(gk, g1, (size_t)n * sizeof *gk);
    assert_memory_equal(Jk, J1, (size_t)(m * n) * sizeof *Jk);
    for (int s = 0; s < S; s++)
      assert_true(fpm_study_eval_case_f(ev, s) == cf[s]);
    print_message("%d cases on %d threads: f, c, gradients the one thread's bits\n", S, t);
  }
  fpm_error e;
  assert_null(fpm_cases_threads_attach(ev, 1, &e));
  free(c1);
  free(J1);
  free(ck);
  free(Jk);
  free(cf);
  fpm_study_eval_free(ev);
  fpm_study_free(st);
}

static void test_cases_on_two_threads(void **state)
{
  (void)state;
  char *path = fpm_path_printf("%s/tests/optimize/robust_scatter.yaml", root);
  threads_against_one(path, "scatter", 1);
  free(path);
  path = fpm_path_printf("%s/fail2.yaml", tmpdir);
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fprintf(f,
          "study:\n  system: %s/configs/tip_patch.yaml\n  problem: %s/problems/gains.yaml\n"
          "scenarios:\n  - {name: fine, set: [trajectory.direction_deg=30]}\n"
          "  - {name: bad, set: [simulation.max_steps=5]}\n"
          "  - {name: fine_too, set: [trajectory.direction_deg=60]}\n",
          root, root);
  fclose(f);
  threads_against_one(path, "failing", 0);
  free(path);
}

int main(int argc, char **argv)
{
  root = argc > 1 ? argv[1] : ".";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/fpm_robust_XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_cases_are_nominal_studies),
    cmocka_unit_test(test_gradient_at_switch),
    cmocka_unit_test(test_scatter),
    cmocka_unit_test(test_optimum_holds_in_every_scenario),
    cmocka_unit_test(test_failing_case),
    cmocka_unit_test(test_cases_on_n_threads),
    cmocka_unit_test(test_cases_on_two_threads),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
  if (system(cmd) != 0) rc = rc ? rc : 1;
  return rc;
}
