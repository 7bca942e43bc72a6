/* report_sim.c — the report of `flexpm simulate`'s results: summary.json
 * and trajectory.csv, plotted as the paper's Figs. 5-10. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "report_impl.h"

/* The move's numbers from summary.json. */
static void summary_table(fpm_doc *d, const cJSON *s)
{
  static const char *const head[] = {"quantity", "value"};
  char v[8][64];
  double ts = fpm_rp_num(s, "settling_time_s");
  fpm_rp_metric_text("settling_time", cJSON_IsTrue(cJSON_GetObjectItem(s, "settled")) ? ts : NAN,
                     v[0], sizeof v[0]);
  snprintf(v[1], sizeof v[1], "%.4g µm", 1e6 * fpm_rp_num(s, "band_m"));
  fpm_rp_metric_text("residual_rms", fpm_rp_num(s, "residual_rms_m"), v[2], sizeof v[2]);
  snprintf(v[3], sizeof v[3], "%.4g mm", 1e3 * fpm_rp_num(s, "max_abs_w_m"));
  snprintf(v[4], sizeof v[4], "%.4g V%s", fpm_rp_num(s, "max_abs_V_V"),
           cJSON_IsTrue(cJSON_GetObjectItem(s, "voltage_saturated")) ? " (saturated)" : "");
  snprintf(v[5], sizeof v[5], "%.4g N", fpm_rp_num(s, "max_abs_F_N"));
  snprintf(v[6], sizeof v[6], "%.3g m", fpm_rp_num(s, "max_constraint_residual_m"));
  snprintf(v[7], sizeof v[7], "%.3g J", fpm_rp_num(s, "max_energy_balance_error_J"));
  static const char *const what[] = {"Settling time",
                                     "Settling band",
                                     "Residual vibration (RMS after the move)",
                                     "Largest tip deflection",
                                     "Largest PZT voltage",
                                     "Largest actuator force",
                                     "Largest closed-chain constraint residual |Γ|",
                                     "Largest energy-balance error"};
  fpm_doc_table(d, 2, head);
  for (int i = 0; i < 8; i++)
    fpm_doc_row(d, (const char *const[]){what[i], v[i]});
  fpm_doc_table_end(d);
}

/* The servo as built (summary.json's "controller", docs/servo.md): which
 * controller ran and the force command it held. */
static fpm_status controller_figure(fpm_doc *d, const cJSON *s, const fpm_run_ref *run,
                                    fpm_error *err)
{
  const cJSON *c = cJSON_GetObjectItem(s, "controller");
  if (!c) return FPM_OK; /* the ideal PD of docs/model.md §3 */
  double fs = fpm_rp_num(c, "sample_rate_hz");
  int sampled = !strcmp(fpm_rp_str(c, "kind"), "sampled");
  if (sampled)
    fpm_doc_para(d,
                 "The controller ran sampled at %g Hz with a loop delay of %g µs: the command "
                 "is computed at the samples and held (docs/servo.md §4).",
                 fs, 1e6 * fpm_rp_num(c, "loop_delay_s"));
  else
    fpm_doc_para(d,
                 "The controller ran continuously, its loop delay of %g µs as a Padé "
                 "approximant (docs/servo.md §1)%s.",
                 1e6 * fpm_rp_num(c, "loop_delay_s"),
                 cJSON_IsTrue(cJSON_GetObjectItem(c, "force_saturated"))
                   ? "; the drive's force limit clamped the command"
                   : "");
  /* the move and a little after it, where the steps are visible */
  return fpm_plot_held_force(d, run, sampled ? fs : 0.0, 15e-3, err);
}

fpm_status fpm_report_simulation(const char *dir, const char *html, fpm_error *err)
{
  cJSON *s = NULL;
  fpm_doc *d = NULL;
  fpm_trace t = {0};
  char title[512], *path = fpm_path_printf("%s/trajectory.csv", dir);
  fpm_status st = path ? fpm_rp_read_json(dir, "summary.json", &s, err)
                       : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  if (st == FPM_OK) st = fpm_rp_input(fpm_trace_read_csv(path, &t, err), err);
  free(path);
  snprintf(title, sizeof title, "flexpm simulation: %s", fpm_rp_str(s, "config_name"));
  if (st == FPM_OK) st = fpm_doc_create(title, &d, err);
  if (st == FPM_OK) {
    fpm_doc_section(d, "summary", "Summary");
    fpm_doc_para(d, "The 2 mm / 10 ms move of config %s (%s), simulated by flexpm.",
                 fpm_rp_str(s, "config_name"), fpm_rp_str(s, "config_path"));
    summary_table(d, s);
    fpm_doc_section(d, "figures", "Figures");
    fpm_run_ref run = {&t, fpm_rp_str(s, "config_name")};
    st = fpm_plot_errors(d, &run, 1, fpm_rp_num(s, "band_m"), err);
    if (st == FPM_OK) st = fpm_plot_tip(d, &run, 1, err);
    if (st == FPM_OK) st = fpm_plot_modal(d, &run, err);
    if (st == FPM_OK) st = fpm_plot_inputs(d, &run, 1, err);
    if (st == FPM_OK) st = controller_figure(d, s, &run, err);
  }
  /* The resolved config gives the Eq. (34) map and the solver settings. */
  fpm_config *cfg = NULL;
  if (st == FPM_OK &&
      fpm_config_load_string(fpm_rp_str(s, "config_resolved"), "summary.json", NULL, 0, &cfg,
                             err) == FPM_OK)
    st = fpm_plot_eq34(d, fpm_config_params(cfg), err);
  if (st == FPM_OK) {
    char cells[FPM_RP_SOLVER_ROWS][2][128];
    const char *rows[2 * FPM_RP_SOLVER_ROWS];
    int n = cfg ? fpm_rp_solver_rows(fpm_config_params(cfg), cells) : 0;
    for (int i = 0; i < n; i++)
      rows[2 * i] = cells[i][0], rows[2 * i + 1] = cells[i][1];
    const char *titles[] = {"Config source", "Resolved config (every key)"};
    const char *texts[] = {fpm_rp_str(s, "config_source"), fpm_rp_str(s, "config_resolved")};
    fpm_rp_provenance(d, rows, n, titles, texts, 2);
    st = fpm_doc_write(d, dir, html, err);
  }
  fpm_config_free(cfg);
  fpm_doc_free(d);
  fpm_trace_free(&t);
  cJSON_Delete(s);
  return st;
}
