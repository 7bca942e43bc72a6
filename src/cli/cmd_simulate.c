/* cmd_simulate.c — `flexpm simulate`: run the move, write the results. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "flexpm/results.h"
#include "flexpm/sim.h"

static const char usage[] =
  "flexpm simulate CONFIG [--set section.key=value ...] [-o DIR] [--quiet]\n"
  "                [--sens p1,p2,... [--sens-trajectory]]";

static const char help[] =
  "Simulate the configured move (Eq. 35) from rest at the home pose to the\n"
  "horizon and write, into DIR (default results/<config name>/):\n"
  "  trajectory.csv  one row per output_dt: t, platform pose and error, slider\n"
  "                  positions, link angles, tip deflections, forces, voltages,\n"
  "                  modal coordinates, energy, input work, constraint residuals\n"
  "  summary.json    settling time, residual vibration, peaks, solver settings\n"
  "                  and statistics, version and config\n"
  "Files are written only when the run succeeds (temporary file, then rename).\n"
  "\n"
  "  --set section.key=value   override a config key (repeatable)\n"
  "  -o DIR                    output directory\n"
  "  --quiet                   no summary on stdout\n"
  "  --sens p1,p2,...          forward sensitivities with respect to these design\n"
  "                            parameters (config keys, see flexpm gradcheck --help);\n"
  "                            summary.json gains \"gradients\" (metric -> parameter ->\n"
  "                            value, null where not differentiable, with the reason\n"
  "                            in \"gradient_notes\"); not with the sampled\n"
  "                            controller (control.sample_rate > 0), whose command\n"
  "                            jumps at every sample\n"
  "  --sens-trajectory         also write sensitivity.csv: d(xp, yp, phi)/dp per sample\n";

static void print_summary(const char *name, const fpm_params *p, const fpm_sim *sim,
                          const char *dir)
{
  const fpm_summary *S = fpm_sim_get_summary(sim);
  const fpm_sim_stats *st = fpm_sim_get_stats(sim);
  printf("flexpm simulate: %s (%s formulation, r = %d): %d samples, %ld steps\n", name,
         p->formulation == FPM_FORM_MULTIPLIERS ? "multipliers" : "embedded", p->modes,
         fpm_sim_nrows(sim), st->steps);
  if (S->settled)
    printf("  settling time       %.6g ms (band %g um)\n", 1e3 * S->settling_time, 1e6 * S->band);
  else
    printf("  settling time       not settled within %g um by the horizon (%g ms)\n", 1e6 * S->band,
           1e3 * p->horizon);
  printf("  residual vibration  %.4g um RMS over [%g, %g] ms\n", 1e6 * S->residual_rms,
         1e3 * p->duration, 1e3 * p->horizon);
  printf("  peak tip deflection %.4g um\n", 1e6 * S->max_abs_w);
  printf("  peak force          %.4g N\n", S->max_abs_F);
  printf("  peak PZT voltage    %.4g V%s\n", S->max_abs_V,
         S->voltage_saturated ? " (saturated)" : "");
  if (p->sample_rate > 0.0)
    printf("  controller          sampled at %g Hz, loop delay %g us (docs/servo.md §4)\n",
           p->sample_rate, 1e6 * p->loop_delay);
  else if (p->loop_delay > 0.0 || p->tau_f > 0.0 || p->tau_a > 0.0 || p->ki > 0.0)
    printf("  controller          continuous, loop delay %g us (Pade %d)%s\n", 1e6 * p->loop_delay,
           p->pade_order, S->force_saturated ? ", force clamped" : "");
  printf("  results in          %s/\n", dir);
}

/* --sens p1,p2,... into ids[*nsens] and --sens-trajectory: 0, or 2 (said). */
static int take_sens(int *argc, char **argv, int *ids, int *nsens, int *want_traj)
{
  const char *sens_list = NULL;
  int want_sens = fpm_cli_take("simulate", argc, argv, "--sens", 1, &sens_list);
  *want_traj = fpm_cli_take("simulate", argc, argv, "--sens-trajectory", 0, NULL);
  *nsens = 0;
  if (want_sens < 0 || *want_traj < 0) return 2;
  if (*want_traj && !want_sens) {
    fprintf(stderr, "flexpm simulate: --sens-trajectory needs --sens p1,p2,...\n");
    return 2;
  }
  if (want_sens &&
      (*nsens = fpm_cli_parse_list("simulate", sens_list, fpm_design_find, ids, FPM_NDESIGN,
                                   "design parameter")) < 0)
    return 2;
  return 0;
}

/* The run of cfg into dir (claimed): its files, and the summary unless
 * quiet.  The exit status. */
static int simulate_into(const fpm_config *cfg, const fpm_cli_args *a, const char *dir,
                         const int *ids, int nsens, int want_traj)
{
  const fpm_params *p = fpm_config_params(cfg);
  fpm_error err;
  fpm_error_clear(&err);
  fpm_model *m = NULL;
  fpm_sim *sim = NULL;
  char *resolved = NULL;
  fpm_status st = fpm_model_create(p, &m, &err);
  if (st == FPM_OK) st = fpm_sim_create(m, &sim, &err);
  if (st == FPM_OK) fpm_sim_set_sample_thread(sim, 1); /* one run: the second core makes its rows */
  if (st == FPM_OK && nsens) {
    st = fpm_sim_set_sensitivities(sim, ids, nsens, &err);
    fpm_sim_record_sensitivities(sim, want_traj);
  }
  /* trajectory.csv is written by the sample thread while the run goes on */
  fpm_results_sim *out = NULL;
  if (st == FPM_OK) st = fpm_results_sim_open(dir, sim, &out, &err);
  if (st == FPM_OK) st = fpm_sim_run(sim, &err);
  if (st == FPM_OK) {
    resolved = fpm_config_yaml_text(p);
    fpm_provenance pv = {fpm_config_name(cfg), a->config_path, fpm_config_source_text(cfg),
                         resolved};
    st = fpm_results_sim_commit(out, sim, m, &pv, &err);
    out = NULL;
  }
  fpm_results_sim_abort(out);
  int rc = 0;
  if (st == FPM_OK && !a->quiet) print_summary(fpm_config_name(cfg), p, sim, dir);
  if (st != FPM_OK) rc = fpm_cli_fail("simulate", st, &err);
  free(resolved);
  fpm_sim_free(sim);
  fpm_model_free(m);
  return rc;
}

int fpm_cmd_simulate(int argc, char **argv)
{
  int ids[FPM_NDESIGN], nsens, want_traj;
  if (fpm_cli_has_help(argc, argv)) {
    printf("usage: %s\n\n%s", usage, help);
    return 0;
  }
  if (take_sens(&argc, argv, ids, &nsens, &want_traj)) return 2;
  fpm_cli_args a;
  fpm_config *cfg = NULL;
  const fpm_cli_command c = {"simulate", usage, help, FPM_OPT_OUTDIR | FPM_OPT_QUIET};
  int rc = fpm_cli_begin(&c, argc, argv, &a, &cfg);
  if (rc >= 0) return rc;
  char *dir = fpm_cli_outdir("simulate", a.outdir, fpm_config_name(cfg));
  fpm_claim *held = NULL;
  rc = dir ? fpm_cli_claim("simulate", dir, FPM_RESULTS_SIMULATION, &held) : 2;
  if (rc == 0) {
    rc = simulate_into(cfg, &a, dir, ids, nsens, want_traj);
    fpm_results_release(held, rc == 0);
  }
  fpm_config_free(cfg);
  free(dir);
  return rc;
}
