/* test_optimize.c — optimization studies end to end (flexpm/run.h):
 *  - every shipped study reaches a feasible optimum that, evaluated again
 *    from its design.yaml (a fresh simulation and linearization), satisfies
 *    every constraint of its problem and improves the baseline settling
 *    time and residual vibration; the placement optimum is also checked
 *    directly (modes, Eq. 34, patch length);
 *  - SLSQP, MMA and Ipopt reach the same optimum of the pzt_placement,
 *    gains and codesign studies;
 *  - a study killed with SIGKILL after 4 evaluations and resumed ends with
 *    byte-identical results to an uninterrupted run, computing only the
 *    remaining evaluations; an interrupt (SIGINT) stops cleanly with the
 *    best design so far and resumes to the same end;
 *  - a directory that holds a study is not overwritten.
 * argv[1]: the source root (configs/, problems/).
 */
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "flexpm/config.h"
#include "flexpm/design.h"
#include "flexpm/run.h"
#include "flexpm/sim.h"

static const char *root;
static char tmpdir[256];
/* Set by SIGINT in the child of run_faulty, as the command line does. */
static volatile sig_atomic_t stop_flag;

static void on_sigint(int sig)
{
  (void)sig;
  stop_flag = 1;
}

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

/* Run a study in this process; returns the status. */
static fpm_status run_study(const char *study, const char *const *sets, int nsets,
                            const char *outdir, int resume, fpm_study_outcome *out)
{
  fpm_study *st;
  fpm_error e;
  fpm_status s = fpm_study_load(study, sets, nsets, &st, &e);
  if (s != FPM_OK) fail_msg("load %s: %s", study, e.msg);
  fpm_study_run_opts o = {outdir, resume, NULL, 0,    &stop_flag, study, sets,
                          nsets,  NULL,   1,    NULL, NULL,       0};
  s = fpm_study_run(st, &o, out, &e);
  if (s != FPM_OK) print_message("run: %s\n", e.msg);
  fpm_study_free(st);
  return s;
}

static char *slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  if (fread(b, 1, (size_t)n, f) != (size_t)n) n = 0;
  b[n] = '\0';
  fclose(f);
  return b;
}

static cJSON *load_json(const char *dir)
{
  char p[1200];
  snprintf(p, sizeof p, "%s/optimum.json", dir);
  char *t = slurp(p);
  assert_non_null(t);
  cJSON *j = cJSON_Parse(t);
  free(t);
  assert_non_null(j);
  return j;
}

static double num(const cJSON *j, const char *a, const char *b, const char *c)
{
  const cJSON *x = cJSON_GetObjectItem(j, a);
  if (b) x = cJSON_GetObjectItem(x, b);
  if (c) x = cJSON_GetObjectItem(x, c);
  return cJSON_IsNumber(x) ? x->valuedouble : NAN;
}

/* The optimum of optimum.json, in the order of the problem's variables. */
static int optimum_x(const cJSON *j, double *x)
{
  int k = 0;
  const cJSON *v;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables"))
    x[k++] = cJSON_GetObjectItem(v, "optimum")->valuedouble;
  return k;
}

/* design.yaml, evaluated afresh as the system of the study's problem:
 * every constraint within the optimizer's tolerance (scaled as the
 * optimizer sees it), the objective as optimum.json reports it. */
static void constraints_hold_again(const char *study, const char *dir, const cJSON *j)
{
  char p[1200];
  fpm_config *cfg;
  fpm_study *st;
  fpm_design_eval *ev;
  fpm_opt_problem op;
  fpm_error e;
  double x[FPM_OPT_MAX_VARS], c[FPM_OPT_MAX_CONS], f;
  snprintf(p, sizeof p, "%s/design.yaml", dir);
  assert_int_equal(fpm_config_load(p, NULL, 0, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_study_load(study, NULL, 0, &st, &e), FPM_OK);
  assert_int_equal(fpm_design_eval_create(fpm_config_params(cfg), fpm_study_problem(st), &ev, &e),
                   FPM_OK);
  fpm_design_eval_problem(ev, &op);
  assert_int_equal(optimum_x(j, x), op.n);
  assert_int_equal(fpm_design_evaluate(x, &f, NULL, c, NULL, ev), FPM_EVAL_OK);
  double worst = -HUGE_VAL, ctol = fpm_study_optimizer(st)->ctol;
  int jw = 0;
  for (int k = 0; k < op.m; k++)
    if (c[k] / op.c_scale[k] > worst) {
      worst = c[k] / op.c_scale[k];
      jw = k;
    }
  print_message("%s: %d constraints hold again from design.yaml, largest scaled c %.2e (%s); "
                "objective %.10g\n",
                dir, op.m, worst, fpm_design_eval_con_name(ev, jw), f);
  assert_true(worst <= ctol);
  assert_true(fabs(f - num(j, "objective", "optimum", NULL)) <= 1e-9 * fabs(f));
  fpm_design_eval_free(ev);
  fpm_study_free(st);
  fpm_config_free(cfg);
}

/* The optimum settles earlier (the baseline may never settle: null) and
 * vibrates less after the move than the baseline. */
static void improves_baseline(const cJSON *j)
{
  double ts0 = num(j, "metrics", "baseline", "settling_time");
  double ts1 = num(j, "metrics", "optimum", "settling_time");
  double r0 = num(j, "metrics", "baseline", "residual_rms");
  double r1 = num(j, "metrics", "optimum", "residual_rms");
  print_message("settling %.4g -> %.4g ms, residual %.4g -> %.4g um\n", 1e3 * ts0, 1e3 * ts1,
                1e6 * r0, 1e6 * r1);
  assert_true(ts1 > 0.0 && ts1 < 0.1);
  assert_true(isnan(ts0) || ts1 < ts0);
  assert_true(r1 < r0);
}

/* Run STUDY with ALG into DIR; the optimum is feasible, holds when
 * evaluated again and improves the baseline.  Returns optimum.json. */
static cJSON *solved(const char *study, const char *alg, const char *dir)
{
  char set[64];
  snprintf(set, sizeof set, "optimizer.algorithm=%s", alg);
  /* Ipopt's path (limited-memory Hessian) is the most sensitive to the
   * last digits of the evaluations: on the co-design study it took 67
   * evaluations with the difference-quotient Jacobian kernel and takes 124
   * with the analytic one (values ~1e-8 apart; its iterates part after 24
   * iterations), to the same optimum (0.4466339 against SLSQP's
   * 0.4466337).  The study's 80 stopped it on the way.  A budget, not a
   * tolerance: the agreement below is unchanged. */
  const char *sets[] = {set, "optimizer.max_evals=200"};
  int nsets = strcmp(alg, "IPOPT") == 0 ? 2 : 1;
  fpm_study_outcome out;
  assert_int_equal(run_study(study, sets, nsets, dir, 0, &out), FPM_OK);
  assert_true(out.feasible);
  assert_false(out.interrupted);
  cJSON *j = load_json(dir);
  print_message("%s: %d evaluations, f %.10g\n", alg, out.evaluations, out.f_best);
  const cJSON *c;
  cJSON_ArrayForEach (c, cJSON_GetObjectItem(j, "constraints"))
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(c, "satisfied")));
  constraints_hold_again(study, dir, j);
  improves_baseline(j);
  return j;
}

/* SLSQP, MMA and Ipopt from the same start reach the same optimum: each
 * stops at its own tolerance (xtol_rel 1e-4 on the scaled variables), so
 * the objectives agree to 1e-4 and the variables to 1e-3 of their range
 * (measured: 1e-6 and 7e-6 at worst). */
static void algorithms_agree(const char *study, const char *name)
{
  static const char *algs[] = {"LD_SLSQP", "LD_MMA", "IPOPT"};
  double f[3], x[3][FPM_OPT_MAX_VARS], lo[FPM_OPT_MAX_VARS], hi[FPM_OPT_MAX_VARS];
  int n = 0;
  for (int a = 0; a < 3; a++) {
    char dir[64];
    snprintf(dir, sizeof dir, "%s_%s", name, algs[a]);
    cJSON *j = solved(study, algs[a], out_of(dir));
    f[a] = num(j, "objective", "optimum", NULL);
    n = optimum_x(j, x[a]);
    int k = 0;
    const cJSON *v;
    cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables")) {
      lo[k] = cJSON_GetObjectItem(v, "lower")->valuedouble;
      hi[k++] = cJSON_GetObjectItem(v, "upper")->valuedouble;
    }
    cJSON_Delete(j);
  }
  for (int a = 1; a < 3; a++) {
    assert_true(fabs(f[a] - f[0]) / fabs(f[0]) < 1e-4);
    for (int k = 0; k < n; k++)
      assert_true(fabs(x[a][k] - x[0][k]) / (hi[k] - lo[k]) < 1e-3);
  }
}

static void placement_algorithms_agree(void **st)
{
  (void)st;
  algorithms_agree(path_of("configs/study_pzt_placement.yaml"), "placement");
}

static void gains_algorithms_agree(void **st)
{
  (void)st;
  algorithms_agree(path_of("configs/study_gains.yaml"), "gains");
}

static void codesign_algorithms_agree(void **st)
{
  (void)st;
  algorithms_agree(path_of("configs/codesign.yaml"), "codesign");
}

static void cross_section_solved(void **st)
{
  (void)st;
  cJSON_Delete(
    solved(path_of("configs/study_cross_section.yaml"), "LD_SLSQP", out_of("cross_section")));
}

/* The placement optimum, simulated again from design.yaml: the settling
 * time of optimum.json, every closed-loop mode damped, Eq. (34) and the
 * patch length, checked on the model directly. */
static void placement_optimum_verified(void **st)
{
  (void)st;
  /* The SLSQP run of placement_algorithms_agree. */
  const char *dir = out_of("placement_LD_SLSQP");
  cJSON *j = load_json(dir);
  double ts1 = num(j, "metrics", "optimum", "settling_time");
  double r0 = num(j, "metrics", "baseline", "residual_rms");
  /* The paper's placement never settles (mode 3 unstable: null). */
  assert_true(isnan(num(j, "metrics", "baseline", "settling_time")));

  /* Re-simulate design.yaml: same settling, every mode damped, Eq. (34)
   * for modes 1 and 2, the patch 45 … 55 mm long. */
  char p[1200];
  snprintf(p, sizeof p, "%s/design.yaml", dir);
  fpm_config *cfg;
  fpm_error e;
  assert_int_equal(fpm_config_load(p, NULL, 0, &cfg, &e), FPM_OK);
  const fpm_params *pp = fpm_config_params(cfg);
  fpm_model *m;
  fpm_sim *s;
  fpm_modes lk, cl;
  assert_int_equal(fpm_model_create(pp, &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  const fpm_summary *S = fpm_sim_get_summary(s);
  print_message("optimum: a1 %.5f a2 %.5f, settling %.4f ms (baseline never), residual %.3e m "
                "(baseline %.3e)\n",
                pp->a1, pp->a2, 1e3 * S->settling_time, S->residual_rms, r0);
  assert_true(S->settled && fabs(S->settling_time - ts1) < 1e-9);
  assert_int_equal(fpm_linearize_modes(m, &lk, &cl, &e), FPM_OK);
  assert_true(cl.stable);
  for (int k = 0; k < cl.nmodes; k++)
    assert_true(cl.damping_ratio[k] >= 0.002 * (1.0 - 1e-4));
  assert_true(fpm_model_sign_condition(m, 1, pp->a1, pp->a2) >= -1e-9);
  assert_true(fpm_model_sign_condition(m, 2, pp->a1, pp->a2) >= -1e-9);
  assert_true(pp->a2 - pp->a1 >= 0.045 - 1e-9 && pp->a2 - pp->a1 <= 0.055 + 1e-9);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  cJSON_Delete(j);
}

/* A child runs the study with FLEXPM_FAULT set; returns its wait status. */
static int run_faulty(const char *study, const char *dir, const char *fault)
{
  pid_t pid = fork();
  if (pid == 0) {
    setenv("FLEXPM_FAULT", fault, 1);
    signal(SIGINT, on_sigint);
    fpm_study_outcome out;
    fpm_status s = run_study(study, NULL, 0, dir, 0, &out);
    _exit(s == FPM_OK && !out.interrupted ? 0 : 1);
  }
  int ws;
  waitpid(pid, &ws, 0);
  return ws;
}

static int files_equal(const char *a, const char *b, const char *name)
{
  char pa[1200], pb[1200];
  snprintf(pa, sizeof pa, "%s/%s", a, name);
  snprintf(pb, sizeof pb, "%s/%s", b, name);
  char *x = slurp(pa), *y = slurp(pb);
  int eq = x && y && strcmp(x, y) == 0;
  free(x);
  free(y);
  return eq;
}

static void kill_and_resume(void **st)
{
  (void)st;
  const char *study = path_of("configs/study_pzt_placement.yaml");
  fpm_study_outcome ref, out;
  assert_int_equal(run_study(study, NULL, 0, out_of("ref"), 0, &ref), FPM_OK);
  for (int k = 2; k <= 4; k += 2) {
    char name[32], fault[32];
    snprintf(name, sizeof name, "killed%d", k);
    snprintf(fault, sizeof fault, "%d:KILL", k);
    int ws = run_faulty(study, out_of(name), fault);
    assert_true(WIFSIGNALED(ws) && WTERMSIG(ws) == SIGKILL);
    assert_int_equal(run_study(study, NULL, 0, out_of(name), 1, &out), FPM_OK);
    print_message("killed after %d: resumed with %d evaluations, %d computed (uninterrupted: %d)\n",
                  k, out.evaluations, out.new_evaluations, ref.evaluations);
    assert_int_equal(out.evaluations, ref.evaluations);
    assert_int_equal(out.new_evaluations, ref.evaluations - k);
    assert_true(files_equal(out_of(name), out_of("ref"), "optimum.json"));
    assert_true(files_equal(out_of(name), out_of("ref"), "design.yaml"));
  }
  /* An interrupt stops cleanly: results with the best design so far. */
  int ws = run_faulty(study, out_of("interrupted"), "3:INT");
  assert_true(WIFEXITED(ws) && WEXITSTATUS(ws) == 1);
  cJSON *j = load_json(out_of("interrupted"));
  assert_true(cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "status"), "interrupted")));
  cJSON_Delete(j);
  assert_int_equal(run_study(study, NULL, 0, out_of("interrupted"), 1, &out), FPM_OK);
  assert_int_equal(out.new_evaluations, ref.evaluations - 3);
  assert_true(files_equal(out_of("interrupted"), out_of("ref"), "optimum.json"));
}

static void existing_study_not_overwritten(void **st)
{
  (void)st;
  fpm_study *s;
  fpm_error e;
  fpm_study_outcome out;
  assert_int_equal(fpm_study_load(path_of("configs/study_pzt_placement.yaml"), NULL, 0, &s, &e),
                   FPM_OK);
  fpm_study_run_opts o = {out_of("ref"), 0, NULL, 0, NULL, "x", NULL, 0, NULL, 1, NULL, NULL, 0};
  assert_int_not_equal(fpm_study_run(s, &o, &out, &e), FPM_OK);
  print_message("%s\n", e.msg);
  assert_non_null(strstr(e.msg, "resume"));
  fpm_study_free(s);
}

int main(int argc, char **argv)
{
  root = argc > 1 ? argv[1] : ".";
  snprintf(tmpdir, sizeof tmpdir, "/tmp/flexpm_optXXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(placement_algorithms_agree),     cmocka_unit_test(placement_optimum_verified),
    cmocka_unit_test(gains_algorithms_agree),         cmocka_unit_test(codesign_algorithms_agree),
    cmocka_unit_test(cross_section_solved),           cmocka_unit_test(kill_and_resume),
    cmocka_unit_test(existing_study_not_overwritten),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (system(cmd) != 0) rc = rc ? rc : 1;
  return rc;
}
