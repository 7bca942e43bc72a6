/* bench_sens.c — cost of the metric gradients for the 7 design parameters
 * (pzt.a1, pzt.a2, control.kp, control.kd, pzt.kf, link.width,
 * link.thickness): one simulation with CVODES forward sensitivities, as a
 * ratio to the plain simulation measured in the same run, next to the
 * central finite-difference gradient (1 + 2·7 plain runs, timed).  Median of
 * repeated runs at rtol 1e-8, for two designs that are stable in closed
 * loop; each design again with the output samples on a second thread.
 * Column "integ": how many of the 7 CVODES integrates (without the PZT,
 * pzt.a1, pzt.a2 and pzt.kf do not move the model, and their zero
 * sensitivities are left out: fpm_sim_sens_integrated).
 *
 * usage: bench_sens [min_seconds_per_case (default 2)]
 */
#include <stdio.h>
#include <stdlib.h>

#include "flexpm/sim.h"
#include "bench_common.h"

/* Median wall time of one run (its samples on a second thread if thread),
 * the step count and, if integ, how many sensitivities CVODES integrates. */
static double median_run_on(const fpm_params *p, int ns, const int *ids, double min_s, long *steps,
                            int thread, int *integ)
{
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  if (fpm_model_create(p, &m, &e) || fpm_sim_create(m, &s, &e) ||
      (ns && fpm_sim_set_sensitivities(s, ids, ns, &e))) {
    fprintf(stderr, "bench_sens: %s\n", e.msg);
    exit(1);
  }
  fpm_sim_set_sample_thread(s, thread);
  double med = bench_median_run(s, min_s, 5, 200, "bench_sens", NULL);
  *steps = fpm_sim_get_stats(s)->steps;
  if (integ) *integ = fpm_sim_sens_integrated(s);
  fpm_sim_free(s);
  fpm_model_free(m);
  return med;
}

static double median_run(const fpm_params *p, int ns, const int *ids, double min_s, long *steps)
{
  return median_run_on(p, ns, ids, min_s, steps, 0, NULL);
}

int main(int argc, char **argv)
{
  double min_s = argc > 1 ? atof(argv[1]) : 2.0;
  const int ids[7] = {FPM_DP_A1, FPM_DP_A2,    FPM_DP_KP,       FPM_DP_KD,
                      FPM_DP_KF, FPM_DP_WIDTH, FPM_DP_THICKNESS};
  struct {
    const char *name;
    int modes, pzt;
  } cases[] = {{"paper, PZT on, r = 2", 2, 1}, {"aluminium, no PZT, r = 3", 3, 0}};
  printf("%-26s %10s %8s %12s %8s %6s %9s %12s\n", "design", "plain_ms", "steps", "sens7_ms",
         "steps", "integ", "x_plain", "fd_x_plain");
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    fpm_params p;
    fpm_params_default(&p);
    p.modes = cases[c].modes;
    p.pzt_enabled = cases[c].pzt;
    p.rtol = 1e-8;
    long st0, st1;
    double plain = median_run(&p, 0, NULL, min_s, &st0);
    int integrated;
    double sens = median_run_on(&p, 7, ids, min_s, &st1, 0, &integrated);
    /* Central differences, measured: the base run plus the runs at
     * p ± h for each parameter (h = 1e-6 |p|). */
    double t0 = fpm_clock_monotonic();
    long dummy;
    median_run(&p, 0, NULL, 0.0, &dummy);
    for (int k = 0; k < 7; k++)
      for (int sg = -1; sg <= 1; sg += 2) {
        fpm_params q = p;
        double v = fpm_design_get(&p, (fpm_design_id)ids[k]);
        fpm_design_set(&q, (fpm_design_id)ids[k], v * (1.0 + sg * 1e-6));
        median_run(&q, 0, NULL, 0.0, &dummy);
      }
    double fd = (fpm_clock_monotonic() - t0) / 5.0 / plain; /* median_run does at least 5 runs */
    printf("%-26s %10.2f %8ld %12.2f %8ld %6d %9.2f %12.1f\n", cases[c].name, 1e3 * plain, st0,
           1e3 * sens, st1, integrated, sens / plain, fd);
    /* The same with the output samples on a second thread, as flexpm runs
     * them where a second CPU is free. */
    double plain2 = median_run_on(&p, 0, NULL, min_s, &st0, 1, NULL);
    double sens2 = median_run_on(&p, 7, ids, min_s, &st1, 1, NULL);
    printf("%-26s %10.2f %8ld %12.2f %8ld %6d %9.2f %12s\n", "  samples on a 2nd thread",
           1e3 * plain2, st0, 1e3 * sens2, st1, integrated, sens2 / plain2, "");
  }
  return 0;
}
