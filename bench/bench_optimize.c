/* bench_optimize.c — cost of the co-design study (configs/codesign.yaml, 7
 * variables, 12 constraints) with a gradient-based optimizer (SLSQP, exact
 * gradients from CVODES sensitivities) against a derivative-free one
 * (COBYLA, plain simulations), in the same run: wall time, evaluations, the
 * optimum reached, and the time as a multiple of one plain simulation of the
 * SLSQP optimum (the baseline, the paper's unstable design, saturates and is
 * ten times slower than a typical design).  Each study runs once into a
 * fresh temporary directory.
 *
 * usage: bench_optimize [SOURCE_ROOT (default .)]
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "flexpm/config.h"
#include "flexpm/run.h"
#include "flexpm/sim.h"
#include "bench_common.h"

static void die(const char *what, const fpm_error *e)
{
  fprintf(stderr, "bench_optimize: %s: %s\n", what, e->msg);
  exit(1);
}

/* Median of 5 plain simulations of the design in the config DIR/design.yaml. */
static double plain_run_time(const char *dir)
{
  char path[1300];
  fpm_config *cfg;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  snprintf(path, sizeof path, "%s/design.yaml", dir);
  if (fpm_config_load(path, NULL, 0, &cfg, &e) ||
      fpm_model_create(fpm_config_params(cfg), &m, &e) || fpm_sim_create(m, &s, &e))
    die(path, &e);
  double t[5];
  for (int k = 0; k < 5; k++) {
    double t0 = fpm_clock_monotonic();
    if (fpm_sim_run(s, &e) != FPM_OK) die("baseline", &e);
    t[k] = fpm_clock_monotonic() - t0;
  }
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  for (int i = 0; i < 5; i++) /* insertion sort, then the middle */
    for (int j = i; j > 0 && t[j] < t[j - 1]; j--) {
      double x = t[j];
      t[j] = t[j - 1];
      t[j - 1] = x;
    }
  return t[2];
}

int main(int argc, char **argv)
{
  const char *root = argc > 1 ? argv[1] : ".";
  static const char *algs[] = {"LD_SLSQP", "LN_COBYLA"};
  char study[1024], tmp[] = "/tmp/flexpm_bench_optXXXXXX";
  snprintf(study, sizeof study, "%s/configs/codesign.yaml", root);
  if (!mkdtemp(tmp)) return 1;
  double wall[2], plain = 0.0;
  fpm_study_outcome out[2];
  for (int a = 0; a < 2; a++) {
    char set[64], dir[1200];
    snprintf(set, sizeof set, "optimizer.algorithm=%s", algs[a]);
    /* COBYLA needs more evaluations than the study's SLSQP budget. */
    const char *sets[] = {set, "optimizer.max_evals=400"};
    snprintf(dir, sizeof dir, "%s/%s", tmp, algs[a]);
    fpm_study *st;
    fpm_error e;
    if (fpm_study_load(study, sets, 2, &st, &e) != FPM_OK) die(study, &e);
    fpm_study_run_opts o = {dir, 0, NULL, 0, NULL, study, sets, 2, NULL, 1, NULL, NULL, 0};
    double t0 = fpm_clock_monotonic();
    if (fpm_study_run(st, &o, &out[a], &e) != FPM_OK) die(algs[a], &e);
    wall[a] = fpm_clock_monotonic() - t0;
    fpm_study_free(st);
    if (a == 0) plain = plain_run_time(dir);
  }
  printf("%-10s %8s %10s %12s %12s %10s\n", "algorithm", "evals", "wall_s", "x_plain_run",
         "objective", "status");
  for (int a = 0; a < 2; a++)
    printf("%-10s %8d %10.2f %12.0f %12.6f %10s\n", algs[a], out[a].evaluations, wall[a],
           wall[a] / plain, out[a].f_best, out[a].feasible ? "feasible" : "INFEASIBLE");
  printf("one plain simulation of the SLSQP optimum: %.1f ms; COBYLA/SLSQP wall time %.2f\n",
         1e3 * plain, wall[1] / wall[0]);
  char cmd[200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp);
  return system(cmd) != 0;
}
