/* test_optimize_servo.c — the co-design study of the servo as built
 * (configs/codesign_servo.yaml, docs/servo.md §7), from a start near its
 * optimum (tests/optimize/codesign_servo_near.yaml) so that it fits the CI
 * budget:
 *  - SLSQP and Ipopt from the same start reach the same optimum: the
 *    objectives within 2 % and k_p, k_d within 2 % (the objective is flat
 *    in k_i and k_f there, docs/servo.md §7, so the optimizers stop at
 *    slightly different points; measured 2e-4, 0.3 % and 0.1 %);
 *  - the optimum is feasible, and design.yaml evaluated afresh satisfies
 *    every constraint (the stability margin on every eigenvalue with it);
 *  - k_p and k_d are not at their bounds, and optimum.json names what holds
 *    them (the stability margin of a closed-loop mode);
 *  - the sampled 10 kHz controller on design.yaml (`flexpm simulate
 *    design.yaml --set control.sample_rate=10000`) is stable and settles.
 * argv[1]: the source root.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "flexpm/config.h"
#include "flexpm/design.h"
#include "flexpm/run.h"
#include "flexpm/sim.h"

static const char *root;
static char tmpdir[256];
static volatile sig_atomic_t stop_flag;

static cJSON *load_json(const char *dir)
{
  char p[1200];
  snprintf(p, sizeof p, "%s/optimum.json", dir);
  FILE *f = fopen(p, "rb");
  assert_non_null(f);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
  b[n] = '\0';
  fclose(f);
  cJSON *j = cJSON_Parse(b);
  free(b);
  assert_non_null(j);
  return j;
}

/* Run the study with ALG from the near start into DIR; returns optimum.json. */
static cJSON *solve(const char *alg, const char *dir)
{
  char study[1024], problem[1100], set_alg[64], set_prob[1200];
  snprintf(study, sizeof study, "%s/configs/codesign_servo.yaml", root);
  snprintf(problem, sizeof problem, "%s/tests/optimize/codesign_servo_near.yaml", root);
  snprintf(set_alg, sizeof set_alg, "optimizer.algorithm=%s", alg);
  snprintf(set_prob, sizeof set_prob, "study.problem=%s", problem);
  const char *sets[] = {set_alg, set_prob, "optimizer.max_evals=60"};
  fpm_study *st;
  fpm_study_outcome out;
  fpm_error e;
  if (fpm_study_load(study, sets, 3, &st, &e) != FPM_OK) fail_msg("load: %s", e.msg);
  fpm_study_run_opts o = {dir, 0, NULL, 0, &stop_flag, study, sets, 3, NULL, 1, NULL, NULL, 0};
  if (fpm_study_run(st, &o, &out, &e) != FPM_OK) fail_msg("run: %s", e.msg);
  print_message("%s: %d evaluations, f %.8g, feasible %d\n", alg, out.evaluations, out.f_best,
                out.feasible);
  assert_true(out.feasible);
  fpm_study_free(st);
  return load_json(dir);
}

/* Variable NAME of optimum.json: its entry. */
static const cJSON *var(const cJSON *j, const char *name)
{
  const cJSON *v;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables"))
    if (!strcmp(cJSON_GetObjectItem(v, "name")->valuestring, name)) return v;
  fail_msg("no variable %s", name);
  return NULL;
}

static double opt_of(const cJSON *j, const char *name)
{
  return cJSON_GetObjectItem(var(j, name), "optimum")->valuedouble;
}

/* design.yaml of DIR evaluated afresh: every constraint within ctol. */
static void constraints_hold_again(const char *dir, const cJSON *j)
{
  char p[1200], problem[1100], set_prob[1200], study[1024];
  snprintf(p, sizeof p, "%s/design.yaml", dir);
  snprintf(study, sizeof study, "%s/configs/codesign_servo.yaml", root);
  snprintf(problem, sizeof problem, "%s/tests/optimize/codesign_servo_near.yaml", root);
  snprintf(set_prob, sizeof set_prob, "study.problem=%s", problem);
  const char *sets[] = {set_prob};
  fpm_config *cfg;
  fpm_study *st;
  fpm_design_eval *ev;
  fpm_opt_problem op;
  fpm_error e;
  double x[FPM_OPT_MAX_VARS], c[FPM_OPT_MAX_CONS], f;
  assert_int_equal(fpm_config_load(p, NULL, 0, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_study_load(study, sets, 1, &st, &e), FPM_OK);
  assert_int_equal(fpm_design_eval_create(fpm_config_params(cfg), fpm_study_problem(st), &ev, &e),
                   FPM_OK);
  fpm_design_eval_problem(ev, &op);
  int k = 0;
  const cJSON *v;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(j, "variables"))
    x[k++] = cJSON_GetObjectItem(v, "optimum")->valuedouble;
  assert_int_equal(k, op.n);
  assert_int_equal(fpm_design_evaluate(x, &f, NULL, c, NULL, ev), FPM_EVAL_OK);
  double worst = -HUGE_VAL;
  for (int i = 0; i < op.m; i++)
    worst = fmax(worst, c[i] / op.c_scale[i]);
  print_message("%s: %d constraints from design.yaml, largest scaled c %.2e\n", dir, op.m, worst);
  assert_true(worst <= fpm_study_optimizer(st)->ctol);
  fpm_design_eval_free(ev);
  fpm_study_free(st);
  fpm_config_free(cfg);
}

/* k_p and k_d off their bounds, and held by a named constraint. */
static void gains_set_by_the_machine(const cJSON *j)
{
  static const char *const gains[] = {"control.kp", "control.kd"};
  const cJSON *lim = cJSON_GetObjectItem(j, "limits"), *v;
  assert_true(cJSON_IsObject(lim));
  for (int g = 0; g < 2; g++) {
    assert_string_equal(cJSON_GetObjectItem(var(j, gains[g]), "at_bound")->valuestring, "none");
    const char *by = NULL;
    cJSON_ArrayForEach (v, cJSON_GetObjectItem(lim, "variables"))
      if (!strcmp(cJSON_GetObjectItem(v, "variable")->valuestring, gains[g]))
        by = cJSON_GetObjectItem(v, "limited_by")->valuestring;
    assert_non_null(by);
    print_message("%s = %.6g, limited by %s\n", gains[g], opt_of(j, gains[g]), by);
    assert_true(strstr(by, "bound") == NULL);
  }
}

/* The sampled 10 kHz controller on design.yaml: stable, settles. */
static void sampled_check(const char *dir, double ts_cont)
{
  char p[1200];
  const char *sets[] = {"control.sample_rate=10000"};
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  snprintf(p, sizeof p, "%s/design.yaml", dir);
  assert_int_equal(fpm_config_load(p, sets, 1, &cfg, &e), FPM_OK);
  assert_int_equal(fpm_model_create(fpm_config_params(cfg), &m, &e), FPM_OK);
  assert_int_equal(fpm_sim_create(m, &s, &e), FPM_OK);
  assert_int_equal(fpm_sim_run(s, &e), FPM_OK);
  const fpm_summary *S = fpm_sim_get_summary(s);
  print_message("sampled at 10 kHz: settled %d at %.4g ms (continuous %.4g ms), residual %.3g um,"
                " peak force %.4g N\n",
                S->settled, 1e3 * S->settling_time, 1e3 * ts_cont, 1e6 * S->residual_rms,
                S->max_abs_F);
  assert_true(S->settled);
  assert_true(S->settling_time < 0.02);
  assert_false(S->force_saturated);
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
}

static void servo_study(void **st)
{
  (void)st;
  char d1[300], d2[300];
  snprintf(d1, sizeof d1, "%s/slsqp", tmpdir);
  snprintf(d2, sizeof d2, "%s/ipopt", tmpdir);
  cJSON *a = solve("LD_SLSQP", d1), *b = solve("IPOPT", d2);
  double fa = cJSON_GetObjectItem(cJSON_GetObjectItem(a, "objective"), "optimum")->valuedouble;
  double fb = cJSON_GetObjectItem(cJSON_GetObjectItem(b, "objective"), "optimum")->valuedouble;
  double kpa = opt_of(a, "control.kp"), kpb = opt_of(b, "control.kp");
  double kda = opt_of(a, "control.kd"), kdb = opt_of(b, "control.kd");
  print_message("SLSQP f %.6g kp %.6g kd %.6g | Ipopt f %.6g kp %.6g kd %.6g\n", fa, kpa, kda, fb,
                kpb, kdb);
  assert_true(fabs(fa - fb) / fb < 0.02);
  assert_true(fabs(kpa - kpb) / kpb < 0.02);
  assert_true(fabs(kda - kdb) / kdb < 0.02);
  constraints_hold_again(d1, a);
  constraints_hold_again(d2, b);
  gains_set_by_the_machine(a);
  gains_set_by_the_machine(b);
  double ts = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(b, "metrics"), "optimum"),
                                  "settling_time")
                ->valuedouble;
  sampled_check(d2, ts);
  cJSON_Delete(a);
  cJSON_Delete(b);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: %s SOURCE_ROOT\n", argv[0]);
    return 2;
  }
  root = argv[1];
  snprintf(tmpdir, sizeof tmpdir, "/tmp/flexpm_optservoXXXXXX");
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 1;
  }
  const struct CMUnitTest tests[] = {cmocka_unit_test(servo_study)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[400];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tmpdir);
  return rc;
}
