/* write_sim.c — trajectory.csv and summary.json of a simulation.
 *
 * summary.json holds the metrics, the solver settings and statistics, the
 * version and the config (as given and fully resolved), so that a result
 * can always be traced back to what made it.  No wall-clock time is
 * written: the same config gives byte-identical files.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "flexpm/json.h"
#include "flexpm/numbers.h"
#include "flexpm/results.h"
#include "fpm_version.h"

/* One row of CSV numbers, each as %.15g prints it (fpm_num_g15), made in
 * a line and handed to the stream at once (a call a number was a tenth of
 * the writing). */
static void write_row(FILE *f, const double *row, int n)
{
  char line[64 * (FPM_NUM_LEN + 1)];
  size_t len = 0;
  for (int c = 0; c < n; c++) {
    if (len + FPM_NUM_LEN + 2 > sizeof line) {
      fwrite(line, 1, len, f);
      len = 0;
    }
    if (c) line[len++] = ',';
    len += strlen(fpm_num_g15(row[c], line + len));
  }
  line[len++] = '\n';
  fwrite(line, 1, len, f);
}

static void write_header(FILE *f, const fpm_sim *sim)
{
  for (int c = 0; c < fpm_sim_ncols(sim); c++)
    fprintf(f, "%s%s", c ? "," : "", fpm_sim_colname(sim, c));
  fputc('\n', f);
}

static const char *formulation_name(fpm_formulation f)
{
  return f == FPM_FORM_MULTIPLIERS ? "multipliers" : "embedded";
}

static cJSON *solver_json(const fpm_params *p, const fpm_sim_stats *st)
{
  cJSON *s = cJSON_CreateObject();
  cJSON_AddStringToObject(s, "integrator",
                          "SUNDIALS CVODES "
                          "BDF");
  cJSON_AddStringToObject(
    s, "linear_solver", "dense direct on the kinematic rows' Schur complement, analytic Jacobian");
  cJSON_AddStringToObject(s, "formulation", formulation_name(p->formulation));
  cJSON_AddNumberToObject(s, "rtol", p->rtol);
  cJSON_AddNumberToObject(s, "atol", p->atol);
  cJSON_AddNumberToObject(s, "output_dt_s", p->output_dt);
  fpm_json_add_int(s, "max_steps", p->max_steps);
  if (p->formulation == FPM_FORM_MULTIPLIERS)
    cJSON_AddNumberToObject(s, "baumgarte_per_s", p->baumgarte);
  cJSON *t = cJSON_AddObjectToObject(s, "stats");
  cJSON_AddNumberToObject(t, "steps", (double)st->steps);
  cJSON_AddNumberToObject(t, "rhs_evals", (double)st->rhs_evals);
  cJSON_AddNumberToObject(t, "jac_evals", (double)st->jac_evals);
  cJSON_AddNumberToObject(t, "err_test_fails", (double)st->err_test_fails);
  cJSON_AddNumberToObject(t, "nonlin_conv_fails", (double)st->nonlin_conv_fails);
  cJSON_AddNumberToObject(t, "projections", (double)st->proj_evals);
  cJSON_AddNumberToObject(t, "band_crossings", (double)st->root_events);
  cJSON_AddNumberToObject(t, "clamp_switches", (double)st->clamp_switches);
  return s;
}

/* Every metric with its value; with sensitivities also its gradient
 * (metric → parameter → value, or null with the reason in "notes"). */
static void metrics_json(cJSON *j, const fpm_sim *sim)
{
  const int np = fpm_sim_sens_nparams(sim);
  const int *ids = fpm_sim_sens_params(sim);
  cJSON *mj = cJSON_AddObjectToObject(j, "metrics");
  cJSON *gj = np ? cJSON_AddObjectToObject(j, "gradients") : NULL;
  cJSON *nj = np ? cJSON_AddObjectToObject(j, "gradient_notes") : NULL;
  for (int id = 0; id < FPM_NMETRICS; id++) {
    const fpm_metric *M = fpm_sim_get_metric(sim, id);
    cJSON *e = cJSON_AddObjectToObject(mj, fpm_metric_name(id));
    if (M->defined)
      cJSON_AddNumberToObject(e, "value", M->value);
    else
      cJSON_AddNullToObject(e, "value");
    cJSON_AddStringToObject(e, "unit", fpm_metric_unit(id));
    if (id >= FPM_M_FIRST_PEAK && id <= FPM_M_LAST_PEAK)
      cJSON_AddNumberToObject(e, "exact_max", M->exact_max);
    if (M->note[0]) cJSON_AddStringToObject(e, "note", M->note);
    if (!np) continue;
    cJSON *g = cJSON_AddObjectToObject(gj, fpm_metric_name(id));
    for (int k = 0; k < np; k++) {
      const char *pn = fpm_design_info_of(ids[k])->name;
      if (M->defined && M->differentiable)
        cJSON_AddNumberToObject(g, pn, M->grad[k]);
      else
        cJSON_AddNullToObject(g, pn);
    }
    if (M->note[0]) cJSON_AddStringToObject(nj, fpm_metric_name(id), M->note);
  }
}

/* Which controller ran (docs/servo.md): written only when the servo as
 * built is configured; without it the run is the ideal continuous PD of
 * docs/model.md §3 and summary.json is what it always was. */
static void controller_json(cJSON *j, const fpm_sim *sim, const fpm_model *m)
{
  const fpm_params *p = fpm_model_params(m);
  const fpm_summary *S = fpm_sim_get_summary(sim);
  if (!fpm_model_servo_extended(m)) return;
  cJSON *c = cJSON_AddObjectToObject(j, "controller");
  int sampled = p->sample_rate > 0.0;
  cJSON_AddStringToObject(c, "kind", sampled ? "sampled" : "continuous");
  if (sampled) cJSON_AddNumberToObject(c, "sample_rate_hz", p->sample_rate);
  cJSON_AddNumberToObject(c, "loop_delay_s", p->loop_delay);
  if (!sampled && p->loop_delay > 0.0)
    cJSON_AddNumberToObject(c, "delay_pade_order", p->pade_order);
  cJSON_AddNumberToObject(c, "ki", p->ki);
  cJSON_AddNumberToObject(c, "derivative_filter_tau_s", p->tau_f);
  cJSON_AddNumberToObject(c, "actuator_tau_s", p->tau_a);
  cJSON_AddNumberToObject(c, "amplifier_tau_s", p->tau_v);
  if (p->force_unlimited)
    cJSON_AddNullToObject(c, "force_max_N");
  else
    cJSON_AddNumberToObject(c, "force_max_N", p->force_max);
  cJSON_AddBoolToObject(c, "force_saturated", S->force_saturated);
  cJSON_AddNumberToObject(c, "states_per_chain", fpm_model_servo_states(m));
  int rw = fpm_sim_col(sim, "rail_work"), n = fpm_sim_nrows(sim);
  if (rw >= 0 && n > 0) cJSON_AddNumberToObject(c, "rail_work_J", fpm_sim_row(sim, n - 1)[rw]);
}

static cJSON *summary_json(const fpm_sim *sim, const fpm_model *m, const fpm_provenance *pv)
{
  const fpm_summary *S = fpm_sim_get_summary(sim);
  const fpm_params *p = fpm_model_params(m);
  cJSON *j = cJSON_CreateObject();
  cJSON_AddStringToObject(j, "flexpm_version", FPM_VERSION);
  cJSON_AddStringToObject(j, "config_name", pv->config_name);
  cJSON_AddStringToObject(j, "config_path", pv->config_path);
  if (S->settled)
    cJSON_AddNumberToObject(j, "settling_time_s", S->settling_time);
  else
    cJSON_AddNullToObject(j, "settling_time_s");
  cJSON_AddBoolToObject(j, "settled", S->settled);
  cJSON_AddNumberToObject(j, "band_m", S->band);
  cJSON_AddNumberToObject(j, "residual_rms_m", S->residual_rms);
  cJSON_AddNumberToObject(j, "max_abs_w_m", S->max_abs_w);
  cJSON_AddNumberToObject(j, "max_abs_V_V", S->max_abs_V);
  cJSON_AddNumberToObject(j, "max_abs_F_N", S->max_abs_F);
  cJSON_AddBoolToObject(j, "voltage_saturated", S->voltage_saturated);
  cJSON_AddNumberToObject(j, "max_constraint_residual_m", S->max_constraint_pos);
  cJSON_AddNumberToObject(j, "max_constraint_rate_mps", S->max_constraint_vel);
  cJSON_AddNumberToObject(j, "energy_initial_J", S->energy_initial);
  cJSON_AddNumberToObject(j, "max_energy_balance_error_J", S->max_energy_balance);
  cJSON *mo = cJSON_AddObjectToObject(j, "model");
  cJSON_AddNumberToObject(mo, "modes", p->modes);
  cJSON_AddStringToObject(mo, "kinetic_energy",
                          p->kinetic_energy == FPM_KE_FULL ? "full" : "paper");
  cJSON_AddStringToObject(mo, "gamma", p->gamma == FPM_GAMMA_EXACT ? "exact" : "paper");
  cJSON_AddNumberToObject(mo, "link_mass_kg", fpm_model_link_mass(m));
  cJSON_AddNumberToObject(mo, "link_EI_Nm2", fpm_model_link_EI(m));
  cJSON_AddNumberToObject(mo, "pzt_moment_per_volt_NmV", fpm_params_moment_per_volt(p));
  controller_json(j, sim, m);
  metrics_json(j, sim);
  cJSON_AddItemToObject(j, "solver", solver_json(p, fpm_sim_get_stats(sim)));
  cJSON_AddStringToObject(j, "config_resolved", pv->config_resolved ? pv->config_resolved : "");
  cJSON_AddStringToObject(j, "config_source", pv->config_source ? pv->config_source : "");
  return j;
}

static fpm_status write_json(FILE *f, const fpm_sim *sim, const fpm_model *m,
                             const fpm_provenance *pv, fpm_error *err)
{
  cJSON *j = summary_json(sim, m, pv);
  char *text = j ? fpm_json_print(j, 1) : NULL;
  cJSON_Delete(j);
  if (!text) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory writing summary.json");
  fputs(text, f);
  fputc('\n', f);
  free(text);
  return FPM_OK;
}

static void write_sens_csv(FILE *f, const fpm_sim *sim)
{
  const int np = fpm_sim_sens_nparams(sim), *ids = fpm_sim_sens_params(sim);
  static const char *const what[3] = {"xp", "yp", "phi"};
  fputs("t", f);
  for (int k = 0; k < np; k++)
    for (int c = 0; c < 3; c++)
      fprintf(f, ",d%s_d(%s)", what[c], fpm_design_info_of(ids[k])->name);
  fputc('\n', f);
  for (int r = 0; r < fpm_sim_sens_nrows(sim); r++)
    write_row(f, fpm_sim_sens_row(sim, r), 1 + 3 * np);
}

struct fpm_results_sim {
  char *dir;
  fpm_atomic_file *traj;
  FILE *f;
  fpm_sim *fed; /* the sim whose rows are fed to f as they are made, or NULL */
  int rows;     /* fed so far */
};

/* The rows fed as the run makes them.  (Asking the kernel every 128 rows to
 * start writing them out made `simulate` 0.4-0.6 ms slower, on two cores
 * and on one: measured, not kept.) */
static void row_sink(void *ctx, const double *row, int ncols)
{
  fpm_results_sim *w = ctx;
  write_row(w->f, row, ncols);
  w->rows++;
}

fpm_status fpm_results_sim_open(const char *dir, fpm_sim *feed, fpm_results_sim **out,
                                fpm_error *err)
{
  *out = NULL;
  fpm_status st = fpm_results_mkdir(dir, err);
  if (st != FPM_OK) return st;
  fpm_results_sim *w = calloc(1, sizeof *w);
  if (!w || !(w->dir = strdup(dir))) {
    free(w);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  if ((st = fpm_atomic_open_in(dir, "trajectory.csv", &w->traj, &w->f, err)) != FPM_OK) {
    free(w->dir);
    free(w);
    return st;
  }
  if (feed) {
    write_header(w->f, feed);
    fpm_sim_set_row_sink(feed, row_sink, w);
    w->fed = feed;
  }
  *out = w;
  return FPM_OK;
}

static void results_sim_free(fpm_results_sim *w)
{
  if (w->fed) fpm_sim_set_row_sink(w->fed, NULL, NULL);
  free(w->dir);
  free(w);
}

void fpm_results_sim_abort(fpm_results_sim *w)
{
  if (!w) return;
  fpm_atomic_abort(w->traj);
  results_sim_free(w);
}

/* A sensitivity file of an earlier run would not belong to these. */
static fpm_status remove_stale_sensitivities(const char *dir, fpm_error *err)
{
  char *sens_path = fpm_path_printf("%s/sensitivity.csv", dir);
  fpm_status st = FPM_OK;
  if (!sens_path)
    st = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  else if (unlink(sens_path) != 0 && errno != ENOENT)
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot remove the stale '%s': %s", sens_path,
                       strerror(errno));
  free(sens_path);
  return st;
}

fpm_status fpm_results_sim_commit(fpm_results_sim *w, const fpm_sim *sim, const fpm_model *m,
                                  const fpm_provenance *pv, fpm_error *err)
{
  fpm_atomic_file *files[3] = {w->traj, NULL, NULL};
  FILE *fb, *fc;
  int nf = 1;
  fpm_status st = FPM_OK;
  if (!w->fed) { /* the rows of a finished run */
    write_header(w->f, sim);
    for (int k = 0; k < fpm_sim_nrows(sim); k++)
      write_row(w->f, fpm_sim_row(sim, k), fpm_sim_ncols(sim));
  } else if (w->fed != sim || w->rows != fpm_sim_nrows(sim)) {
    st = fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                       "trajectory.csv was fed %d rows, the run has %d: one run per open", w->rows,
                       fpm_sim_nrows(sim));
  }
  if (st == FPM_OK && fpm_sim_sens_nrows(sim) > 0 &&
      (st = fpm_atomic_open_in(w->dir, "sensitivity.csv", &files[nf], &fc, err)) == FPM_OK) {
    write_sens_csv(fc, sim);
    nf++;
  }
  /* summary.json last: its presence means the other files are complete. */
  if (st == FPM_OK &&
      (st = fpm_atomic_open_in(w->dir, "summary.json", &files[nf], &fb, err)) == FPM_OK) {
    nf++;
    st = write_json(fb, sim, m, pv, err);
  }
  if (st != FPM_OK) {
    for (int k = 0; k < nf; k++)
      fpm_atomic_abort(files[k]);
  } else {
    st = fpm_atomic_commit_all(files, nf, err);
    if (st == FPM_OK && fpm_sim_sens_nrows(sim) == 0) st = remove_stale_sensitivities(w->dir, err);
  }
  results_sim_free(w);
  return st;
}

fpm_status fpm_results_write_simulation(const char *dir, const fpm_sim *sim, const fpm_model *m,
                                        const fpm_provenance *pv, fpm_error *err)
{
  fpm_results_sim *w;
  fpm_status st = fpm_results_sim_open(dir, NULL, &w, err);
  return st == FPM_OK ? fpm_results_sim_commit(w, sim, m, pv, err) : st;
}
