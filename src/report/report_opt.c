/* report_opt.c — the report of `flexpm optimize`'s results: optimum.json
 * (what was optimized, baseline and optimum, constraints), design.yaml
 * (the optimum as a config, simulated again with the baseline for the
 * figures) and study.db (the convergence history). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "flexpm/numbers.h"
#include "flexpm/opt.h"
#include "flexpm/recorder.h"
#include "report_impl.h"

static void summary(fpm_doc *d, const cJSON *o)
{
  const cJSON *st = cJSON_GetObjectItem(o, "status"), *obj = cJSON_GetObjectItem(o, "objective");
  const cJSON *terms = cJSON_GetObjectItem(obj, "terms"), *t;
  char expr[1024] = "";
  size_t n = 0;
  cJSON_ArrayForEach (t, terms)
    n += (size_t)snprintf(expr + n, n < sizeof expr ? sizeof expr - n : 0, "%s%g·%s/%g",
                          n ? " + " : "", fpm_rp_num(t, "weight"), fpm_rp_str(t, "metric"),
                          fpm_rp_num(t, "scale"));
  fpm_doc_section(d, "summary", "Summary");
  fpm_doc_para(d,
               "Study %s, problem %s: minimize %s over the design variables below, subject to "
               "the constraints below.",
               fpm_rp_str(o, "study"), fpm_rp_str(o, "problem"), expr);
  fpm_doc_para(
    d,
    "Result: %s after %g evaluations (%g failed); %s; largest scaled constraint "
    "violation %.3g. Objective %.6g at the baseline, %.6g at the optimum.",
    fpm_rp_str(st, "solver"), fpm_rp_num(st, "evaluations"), fpm_rp_num(st, "failed_evaluations"),
    cJSON_IsTrue(cJSON_GetObjectItem(st, "feasible")) ? "feasible" : "NOT feasible",
    fpm_rp_num(st, "max_violation"), fpm_rp_num(obj, "baseline"), fpm_rp_num(obj, "optimum"));
  if (cJSON_IsTrue(cJSON_GetObjectItem(st, "interrupted")))
    fpm_doc_note(d,
                 "The study was interrupted: this is the best design found so far, not an "
                 "optimum. Resume it with flexpm optimize --resume.");
  const cJSON *m = cJSON_GetObjectItem(o, "metrics");
  const cJSON *mb = cJSON_GetObjectItem(m, "baseline"), *mo = cJSON_GetObjectItem(m, "optimum");
  double vb[16], vo[16];
  int nm = fpm_rp_nsummary_metrics;
  for (int i = 0; i < nm; i++) {
    vb[i] = fpm_rp_num(mb, fpm_rp_summary_metrics[i]);
    vo[i] = fpm_rp_num(mo, fpm_rp_summary_metrics[i]);
  }
  const double *vals[] = {vb, vo};
  fpm_rp_metric_table(d, fpm_rp_summary_metrics, nm, (const char *const[]){"baseline", "optimum"},
                      vals, 2);
}

static void num(char *buf, size_t size, double v)
{
  if (isfinite(v))
    snprintf(buf, size, "%.6g", v);
  else
    snprintf(buf, size, "—");
}

static void variables_table(fpm_doc *d, const cJSON *o)
{
  static const char *const head[] = {"variable", "unit",    "lower",   "upper",
                                     "baseline", "optimum", "at bound"};
  const cJSON *v;
  char c[4][32];
  fpm_doc_subsection(d, "Design variables");
  fpm_doc_table(d, 7, head);
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(o, "variables")) {
    num(c[0], 32, fpm_rp_num(v, "lower"));
    num(c[1], 32, fpm_rp_num(v, "upper"));
    num(c[2], 32, fpm_rp_num(v, "baseline"));
    num(c[3], 32, fpm_rp_num(v, "optimum"));
    fpm_doc_row(d,
                (const char *const[]){fpm_rp_str(v, "name"), fpm_rp_str(v, "unit"), c[0], c[1],
                                      c[2], c[3], fpm_rp_str(v, "at_bound")});
  }
  fpm_doc_table_end(d);
}

/* One row of the prices table: the limit named KEY at VALUE, its price. */
static void price_row(fpm_doc *d, const char *key, double value, double mult, const cJSON *price)
{
  char c[5][48];
  num(c[0], 48, value);
  num(c[1], 48, mult);
  const cJSON *ts = cJSON_GetObjectItem(price, "settling_time");
  const cJSON *rr = cJSON_GetObjectItem(price, "residual_rms");
  if (cJSON_IsNumber(ts))
    snprintf(c[2], 48, "%.3g µs", 1e6 * ts->valuedouble);
  else
    snprintf(c[2], 48, "—");
  if (cJSON_IsNumber(rr))
    snprintf(c[3], 48, "%.3g nm", 1e9 * rr->valuedouble);
  else
    snprintf(c[3], 48, "—");
  snprintf(c[4], 48, "%s",
           !price                                                ? "—"
             : cJSON_IsTrue(cJSON_GetObjectItem(price, "exact")) ? "exact (a vertex)"
                                                                 : "first-order estimate");
  fpm_doc_row(d, (const char *const[]){key, c[0], c[1], c[2], c[3], c[4]});
}

/* "What each active limit costs": the multipliers of optimum.json. */
static void prices_table(fpm_doc *d, const cJSON *o)
{
  static const char *const head[] = {"limit (problem key)", "value",
                                     "∂f*/∂limit",          "settling time per unit",
                                     "residual per unit",   "physical price"};
  const cJSON *st = cJSON_GetObjectItem(o, "status"), *v;
  if (!cJSON_GetObjectItem(st, "kkt_residual")) return; /* results of an older flexpm */
  fpm_doc_subsection(d, "What each active limit costs");
  fpm_doc_para(d,
               "The change of the optimal objective per unit of each active limit (the Lagrange "
               "multiplier; negative: relaxing the limit lowers the objective), and what the "
               "settling time and the residual would do. Multipliers from %s; KKT residual %.2g.",
               fpm_rp_str(st, "multipliers"), fpm_rp_num(st, "kkt_residual"));
  if (fpm_rp_str(st, "warning")[0]) fpm_doc_note(d, "%s", fpm_rp_str(st, "warning"));
  fpm_doc_table(d, 6, head);
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(o, "constraints"))
    if (cJSON_IsTrue(cJSON_GetObjectItem(v, "active")) && fpm_rp_str(v, "key")[0])
      price_row(d, fpm_rp_str(v, "key"), fpm_rp_num(v, "key_value"), fpm_rp_num(v, "multiplier"),
                cJSON_GetObjectItem(v, "price"));
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(o, "variables")) {
    const char *at = fpm_rp_str(v, "at_bound");
    if (strcmp(at, "lower") && strcmp(at, "upper")) continue;
    char key[160];
    snprintf(key, sizeof key, "variables.%s.%s", fpm_rp_str(v, "name"), at);
    price_row(d, key, fpm_rp_num(v, at), fpm_rp_num(v, "multiplier"),
              cJSON_GetObjectItem(v, "price"));
  }
  fpm_doc_table_end(d);
}

/* optimum.json's "limits" (studies of the servo as built): what holds
 * each variable where it is. */
static void limits_table(fpm_doc *d, const cJSON *o)
{
  static const char *const head[] = {"variable", "optimum", "limited by", "shares of the balance"};
  const cJSON *lim = cJSON_GetObjectItem(o, "limits"), *v, *sh;
  if (!cJSON_IsObject(lim)) return;
  fpm_doc_subsection(d, "What limits each variable at the optimum");
  fpm_doc_para(d, "%s.", fpm_rp_str(lim, "method"));
  fpm_doc_table(d, 4, head);
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(lim, "variables")) {
    char x[32], by[160], shares[512] = "";
    size_t n = 0;
    num(x, sizeof x, fpm_rp_num(v, "optimum"));
    if (cJSON_GetObjectItem(v, "mode_freq_hz"))
      snprintf(by, sizeof by, "%s (the %.4g Hz mode, ζ = %.3g)", fpm_rp_str(v, "limited_by"),
               fpm_rp_num(v, "mode_freq_hz"), fpm_rp_num(v, "mode_damping_ratio"));
    else
      snprintf(by, sizeof by, "%s", fpm_rp_str(v, "limited_by"));
    cJSON_ArrayForEach (sh, cJSON_GetObjectItem(v, "shares"))
      n += (size_t)snprintf(shares + n, n < sizeof shares ? sizeof shares - n : 0, "%s%s %.0f %%",
                            n ? ", " : "", sh->string, 100.0 * sh->valuedouble);
    fpm_doc_row(d, (const char *const[]){fpm_rp_str(v, "variable"), x, by, shares});
  }
  fpm_doc_table_end(d);
}

static void constraints_table(fpm_doc *d, const cJSON *o)
{
  static const char *const head[] = {"constraint",        "limit",  "margin at the optimum",
                                     "scaled margin",     "active", "satisfied",
                                     "baseline satisfies"};
  const cJSON *v;
  char c[3][32];
  fpm_doc_subsection(d, "Constraints (g ≤ 0; margin = −g, in the constraint's unit)");
  fpm_doc_table(d, 7, head);
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(o, "constraints")) {
    num(c[0], 32, fpm_rp_num(v, "limit"));
    num(c[1], 32, fpm_rp_num(v, "margin"));
    num(c[2], 32, fpm_rp_num(v, "scaled_margin"));
    int active = cJSON_IsTrue(cJSON_GetObjectItem(v, "active"));
    int sat = cJSON_IsTrue(cJSON_GetObjectItem(v, "satisfied"));
    fpm_doc_row(d,
                (const char *const[]){fpm_rp_str(v, "name"), c[0], c[1], c[2],
                                      active ? "yes" : "no", sat ? "yes" : "NO",
                                      fpm_rp_num(v, "baseline_g") <= 0 ? "yes" : "no"});
  }
  fpm_doc_table_end(d);
}

/* The baseline as design.yaml with every variable set back (--set). */
static fpm_status simulate_pair(const char *dir, const cJSON *o, fpm_trace *tb, fpm_trace *to,
                                fpm_params *po, fpm_error *eb, fpm_error *err)
{
  const cJSON *vars = cJSON_GetObjectItem(o, "variables"), *v;
  int nv = cJSON_GetArraySize(vars), n = 0;
  char **sets = calloc((size_t)nv + 1, sizeof *sets),
       *design = fpm_path_printf("%s/design.yaml", dir);
  fpm_status st =
    sets && design ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  cJSON_ArrayForEach (v, vars) {
    char num[FPM_NUM_LEN];
    if (st == FPM_OK &&
        !(sets[n++] = fpm_path_printf("%s=%s", fpm_rp_str(v, "name"),
                                      fpm_num_text(fpm_rp_num(v, "baseline"), num, sizeof num))))
      st = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  }
  if (st == FPM_OK) st = fpm_rp_simulate_file(design, NULL, 0, to, po, err);
  if (st == FPM_OK &&
      fpm_rp_simulate_file(design, (const char *const *)sets, n, tb, NULL, eb) != FPM_OK)
    fpm_trace_free(tb); /* reported in the figures section; the optimum still plots */
  for (int k = 0; sets && k < n; k++)
    free(sets[k]);
  free(sets);
  free(design);
  return st;
}

/* The largest scaled violation of every recorded evaluation, by the
 * optimizer's own rule (fpm_opt_violation) with the constraint scales of
 * optimum.json O: the quantity ctol bounds.  NaN for a failed point. */
static void scaled_violations(const cJSON *o, const fpm_recorder_history *h, double *v)
{
  fpm_opt_problem p = {.m = h->m};
  const cJSON *c;
  int j = 0;
  cJSON_ArrayForEach (c, cJSON_GetObjectItem(o, "constraints"))
    if (j < FPM_OPT_MAX_CONS) p.c_scale[j++] = fpm_rp_num(c, "scale");
  int ok = j == h->m && h->m <= FPM_OPT_MAX_CONS;
  for (j = 0; ok && j < h->m; j++)
    ok = p.c_scale[j] > 0.0;
  for (long i = 0; i < h->n; i++)
    v[i] = ok && h->status[i] == FPM_EVAL_OK ? fpm_opt_violation(&p, h->c + (size_t)i * h->m) : NAN;
}

static fpm_status history(fpm_doc *d, const char *dir, const cJSON *o, double ctol, fpm_error *err)
{
  fpm_recorder_history h;
  if (!fpm_rp_exists(dir, "study.db")) {
    fpm_doc_para(d, "No study.db in this directory: no convergence history.");
    return FPM_OK;
  }
  char *path = fpm_path_printf("%s/study.db", dir);
  fpm_status st = path ? fpm_rp_input(fpm_recorder_read_history(path, &h, err), err)
                       : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  free(path);
  if (st) return st;
  double *f = malloc((size_t)(h.n ? h.n : 1) * sizeof *f);
  double *v = malloc((size_t)(h.n ? h.n : 1) * sizeof *v);
  if (!f || !v) st = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  for (long i = 0; f && i < h.n; i++)
    f[i] = h.status[i] == FPM_EVAL_OK ? h.f[i] : NAN;
  if (v) scaled_violations(o, &h, v);
  if (st == FPM_OK) st = fpm_plot_history(d, f, v, (int)h.n, ctol, err);
  free(f);
  free(v);
  fpm_recorder_history_free(&h);
  return st;
}

static fpm_status figures(fpm_doc *d, const char *dir, const cJSON *o, fpm_params *po_out,
                          fpm_error *err)
{
  fpm_trace tb = {0}, to = {0};
  fpm_params po;
  fpm_error eb = {0};
  fpm_doc_section(d, "figures", "Figures");
  fpm_status st = simulate_pair(dir, o, &tb, &to, &po, &eb, err);
  if (st) return st;
  fpm_run_ref runs[2] = {{&tb, "baseline"}, {&to, "optimum"}};
  int first = tb.nrows ? 0 : 1;
  if (!tb.nrows)
    fpm_doc_note(d, "The baseline could not be simulated again, so only the optimum is plotted: %s",
                 eb.msg);
  st = fpm_plot_errors(d, runs + first, 2 - first, po.settle_band, err);
  if (st == FPM_OK) st = fpm_plot_tip(d, runs + first, 2 - first, err);
  if (st == FPM_OK) st = fpm_plot_modal(d, &runs[1], err);
  if (st == FPM_OK) st = fpm_plot_inputs(d, runs + first, 2 - first, err);
  if (st == FPM_OK && fpm_params_servo_extended(&po)) st = fpm_plot_loop(d, &po, err);
  if (st == FPM_OK) st = fpm_plot_eq34(d, &po, err);
  double ctol = fpm_rp_num(cJSON_GetObjectItem(o, "optimizer"), "ctol");
  if (st == FPM_OK) st = history(d, dir, o, isfinite(ctol) ? ctol : 1e-6, err);
  *po_out = po;
  fpm_trace_free(&tb);
  fpm_trace_free(&to);
  return st;
}

/* Every optimizer setting, how the study was started and the solver
 * settings of the optimum (p), as provenance rows. */
static void provenance(fpm_doc *d, const char *dir, const cJSON *o, const fpm_params *p)
{
  char cells[44][2][256], solver[FPM_RP_SOLVER_ROWS][2][128];
  char *path = fpm_path_printf("%s/study.db", dir), *meta_val[2] = {NULL, NULL};
  const char *rows[88];
  int n = 0;
  const cJSON *v;
  cJSON_ArrayForEach (v, cJSON_GetObjectItem(o, "optimizer")) {
    if (n == 36) break;
    snprintf(cells[n][0], 256, "optimizer.%s", v->string);
    if (cJSON_IsNumber(v))
      snprintf(cells[n][1], 256, "%.10g", v->valuedouble);
    else
      snprintf(cells[n][1], 256, "%s",
               cJSON_IsString(v)   ? v->valuestring
                 : cJSON_IsTrue(v) ? "true"
                                   : "false");
    n++;
  }
  /* Not the start and end times (study.db's meta has them): a report of
   * the same study is then the same file. */
  static const char *const meta[] = {"study_path", "sets"};
  for (int i = 0; i < n; i++)
    rows[2 * i] = cells[i][0], rows[2 * i + 1] = cells[i][1];
  for (int i = 0; i < 2 && path && fpm_rp_exists(dir, "study.db"); i++) {
    fpm_error e; /* a value of any length: no cell cuts it */
    if (fpm_recorder_read_meta(path, meta[i], &meta_val[i], &e) == FPM_OK && meta_val[i]) {
      snprintf(cells[n][0], 256, "study %s", meta[i]);
      rows[2 * n] = cells[n][0];
      rows[2 * n++ + 1] = meta_val[i];
    }
  }
  if (fpm_rp_parallel_row(dir, "study.db", cells[n])) {
    rows[2 * n] = cells[n][0];
    rows[2 * n + 1] = cells[n][1];
    n++;
  }
  for (int i = 0, ns = fpm_rp_solver_rows(p, solver); i < ns; i++, n++)
    rows[2 * n] = solver[i][0], rows[2 * n + 1] = solver[i][1];
  const char *titles[] = {"Study, problem and system configs (source)"};
  const char *texts[] = {fpm_rp_str(o, "config_source")};
  fpm_rp_provenance(d, rows, n, titles, texts, 1);
  free(meta_val[0]);
  free(meta_val[1]);
  free(path);
}

fpm_status fpm_report_optimization(const char *dir, const char *html, fpm_error *err)
{
  cJSON *o = NULL;
  fpm_doc *d = NULL;
  fpm_params po;
  char title[512];
  fpm_status st = fpm_rp_read_json(dir, "optimum.json", &o, err);
  snprintf(title, sizeof title, "flexpm optimization study: %s", fpm_rp_str(o, "study"));
  if (st == FPM_OK) st = fpm_doc_create(title, &d, err);
  if (st == FPM_OK) {
    summary(d, o);
    fpm_doc_section(d, "design", "Design");
    variables_table(d, o);
    constraints_table(d, o);
    prices_table(d, o);
    limits_table(d, o);
    st = fpm_report_robust(d, o, err);
    if (st == FPM_OK) st = figures(d, dir, o, &po, err);
  }
  if (st == FPM_OK) {
    provenance(d, dir, o, &po);
    st = fpm_doc_write(d, dir, html, err);
  }
  fpm_doc_free(d);
  cJSON_Delete(o);
  return st;
}
