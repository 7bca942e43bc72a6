/* bench_sim.c — wall time of one simulation of the 100 ms move (r = 3,
 * rtol 1e-8), median over repeated runs, for the aluminium links without
 * PZT and for the paper configuration, in both formulations, with the
 * integrator's step, RHS and Jacobian counts.  Times are also reported as
 * ratios to the rigid model (r = 0) measured in the same run, which makes
 * them comparable across machines.  The embedded rows are repeated with
 * the output samples on a second thread, as `flexpm simulate` runs.
 *
 * usage: bench_sim [min_seconds_per_case (default 2)]
 */
#include <stdio.h>
#include <stdlib.h>

#include "flexpm/sim.h"
#include "bench_common.h"

typedef struct {
  const char *name;
  int modes, pzt;
  fpm_formulation form;
  int sample_thread; /* the output samples on a second thread (fpm_sim_set_sample_thread) */
} bench_case;

static double run_case(const bench_case *c, double min_s, double base)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = c->modes;
  p.pzt_enabled = c->pzt;
  p.formulation = c->form;
  p.rtol = 1e-8;
  fpm_model *m;
  fpm_sim *s;
  fpm_error e;
  if (fpm_model_create(&p, &m, &e) || fpm_sim_create(m, &s, &e)) {
    fprintf(stderr, "%s: %s\n", c->name, e.msg);
    exit(1);
  }
  fpm_sim_set_sample_thread(s, c->sample_thread);
  int n;
  double med = bench_median_run(s, min_s, 5, 1000, c->name, &n);
  const fpm_sim_stats *st = fpm_sim_get_stats(s);
  printf("%-28s %-12s %9.3f %8.2f %4d %8ld %8ld %6ld\n", c->name,
         c->form == FPM_FORM_EMBEDDED ? "embedded" : "multipliers", 1e3 * med,
         base > 0 ? med / base : 1.0, n, st->steps, st->rhs_evals, st->jac_evals);
  fpm_sim_free(s);
  fpm_model_free(m);
  return med;
}

int main(int argc, char **argv)
{
  double min_s = argc > 1 ? atof(argv[1]) : 2.0;
  const bench_case base = {"rigid (r=0, baseline)", 0, 0, FPM_FORM_EMBEDDED, 0};
  const bench_case cases[] = {
    {"aluminium, no PZT (r=3)", 3, 0, FPM_FORM_EMBEDDED, 0},
    {"  samples on a 2nd thread", 3, 0, FPM_FORM_EMBEDDED, 1},
    {"aluminium, no PZT (r=3)", 3, 0, FPM_FORM_MULTIPLIERS, 0},
    {"paper, PZT on (r=3)", 3, 1, FPM_FORM_EMBEDDED, 0},
    {"  samples on a 2nd thread", 3, 1, FPM_FORM_EMBEDDED, 1},
    {"paper, PZT on (r=3)", 3, 1, FPM_FORM_MULTIPLIERS, 0},
  };
  printf("%-28s %-12s %9s %8s %4s %8s %8s %6s\n", "case", "formulation", "median_ms", "x_rigid",
         "runs", "steps", "rhs", "jacs");
  double b = run_case(&base, min_s, 0.0);
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
    run_case(&cases[k], min_s, b);
  return 0;
}
