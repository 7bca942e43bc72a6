/* report_robust.c — the robustness section of a robust study's report
 * (report_impl.h), from optimum.json's `robust` and `scenarios`: the worst
 * and the mean case of the start and the optimum (what robustness costs
 * on the nominal case and what it buys in the worst), a table of every
 * case at the start and at the optimum, and for a scatter the distribution
 * of the settling time and the residual over its samples.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report_impl.h"

/* Objective and metric of scenario S at design WHICH ("start", or NULL:
 * the optimum). */
static const cJSON *at(const cJSON *s, const char *which)
{
  return which ? cJSON_GetObjectItem(s, which) : s;
}

static double metric(const cJSON *s, const char *which, const char *m)
{
  return fpm_rp_num(cJSON_GetObjectItem(at(s, which), "metrics"), m);
}

static void summary_para(fpm_doc *d, const cJSON *o)
{
  const cJSON *r = cJSON_GetObjectItem(o, "robust"), *w = cJSON_GetObjectItem(r, "worst");
  const cJSON *m = cJSON_GetObjectItem(r, "mean"), *ws = cJSON_GetObjectItem(w, "start");
  const cJSON *wo = cJSON_GetObjectItem(w, "optimum");
  fpm_doc_para(d,
               "%g cases; the objective is the %s case%s. Worst case: %.6g (%s) at the start, "
               "%.6g (%s) at the optimum; mean over the cases: %.6g at the start, %.6g at the "
               "optimum. Every constraint is one row per case (static ones once per group of "
               "cases that share them).",
               fpm_rp_num(r, "cases"), fpm_rp_str(r, "aggregate"),
               !strcmp(fpm_rp_str(r, "aggregate"), "worst") ? " (a KS aggregate, above the worst "
                                                              "by at most ln(S)/ρ)"
                                                            : "",
               fpm_rp_num(ws, "objective"), fpm_rp_str(ws, "case"), fpm_rp_num(wo, "objective"),
               fpm_rp_str(wo, "case"), fpm_rp_num(m, "start"), fpm_rp_num(m, "optimum"));
  const cJSON *first = cJSON_GetArrayItem(cJSON_GetObjectItem(o, "scenarios"), 0);
  double fs = fpm_rp_num(cJSON_GetObjectItem(first, "start"), "objective");
  double fo = fpm_rp_num(first, "objective");
  if (isfinite(fs) && isfinite(fo))
    fpm_doc_para(d,
                 "What robustness costs and buys: on the first case (%s) the objective goes "
                 "from %.6g at the start to %.6g at the optimum (%+.1f %%); in the worst case "
                 "from %.6g to %.6g (%+.1f %%). When the study starts from the nominal optimum "
                 "(study.start), these compare the nominal design with the robust one.",
                 fpm_rp_str(first, "name"), fs, fo, 100.0 * (fo - fs) / fabs(fs),
                 fpm_rp_num(ws, "objective"), fpm_rp_num(wo, "objective"),
                 100.0 * (fpm_rp_num(wo, "objective") - fpm_rp_num(ws, "objective")) /
                   fabs(fpm_rp_num(ws, "objective")));
}

static void cases_table(fpm_doc *d, const cJSON *o)
{
  static const char *const head[] = {"case",          "objective: start → optimum",
                                     "settling time", "residual RMS",
                                     "peak voltage",  "peak force",
                                     "weight"};
  static const char *const m[] = {"settling_time", "residual_rms", "peak_voltage", "peak_force"};
  const cJSON *s;
  fpm_doc_subsection(d, "Every case at the start and at the optimum");
  fpm_doc_table(d, 7, head);
  cJSON_ArrayForEach (s, cJSON_GetObjectItem(o, "scenarios")) {
    char c[6][96], a[40], b[40];
    snprintf(c[0], sizeof c[0], "%.6g → %.6g", fpm_rp_num(at(s, "start"), "objective"),
             fpm_rp_num(s, "objective"));
    for (int k = 0; k < 4; k++) {
      fpm_rp_metric_text(m[k], metric(s, "start", m[k]), a, sizeof a);
      fpm_rp_metric_text(m[k], metric(s, NULL, m[k]), b, sizeof b);
      snprintf(c[1 + k], sizeof c[1 + k], "%s → %s", a, b);
    }
    snprintf(c[5], sizeof c[5], "%.3g", fpm_rp_num(s, "weight"));
    fpm_doc_row(d,
                (const char *const[]){fpm_rp_str(s, "name"), c[0], c[1], c[2], c[3], c[4], c[5]});
  }
  fpm_doc_table_end(d);
}

static int by_value(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The empirical distribution of metric M (×SCALE) over the cases, at the
 * start and the optimum: sorted values against the fraction at or below. */
static fpm_status distribution(fpm_doc *d, const cJSON *o, const char *m, double scale,
                               const char *xlabel, const char *name, fpm_error *err)
{
  const cJSON *sc = cJSON_GetObjectItem(o, "scenarios"), *s;
  int n = cJSON_GetArraySize(sc);
  double *x = calloc((size_t)n + 1, sizeof *x), *p = calloc((size_t)n + 1, sizeof *p);
  fpm_figure *f = NULL;
  fpm_status st =
    x && p ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  char title[160];
  snprintf(title, sizeof title, "Distribution over the cases: %s", fpm_rp_metric_label(m));
  if (st == FPM_OK) st = fpm_figure_create(title, xlabel, "fraction of cases at or below", &f, err);
  static const char *const which[] = {"start", NULL}, *const label[] = {"start", "optimum"};
  for (int w = 0; st == FPM_OK && w < 2; w++) {
    int k = 0;
    cJSON_ArrayForEach (s, sc) {
      double v = metric(s, which[w], m);
      if (isfinite(v)) x[k++] = scale * v;
    }
    qsort(x, (size_t)k, sizeof *x, by_value);
    for (int i = 0; i < k; i++)
      p[i] = (i + 1.0) / n; /* a case that never settles stays out */
    if (k) st = fpm_figure_add_line(f, label[w], x, p, k, FPM_FIG_LINE_POINTS, err);
  }
  if (st == FPM_OK)
    st = fpm_doc_figure(d, name, f,
                        "The empirical distribution over the cases (a case that never settles "
                        "is left out, so its curve ends below 1).",
                        err);
  fpm_figure_free(f);
  free(x);
  free(p);
  return st;
}

fpm_status fpm_report_robust(fpm_doc *d, const cJSON *o, fpm_error *err)
{
  if (!cJSON_IsObject(cJSON_GetObjectItem(o, "robust"))) return FPM_OK;
  fpm_doc_section(d, "robustness", "Robustness over the cases");
  summary_para(d, o);
  cases_table(d, o);
  /* a scatter: the cases are samples */
  const cJSON *first = cJSON_GetArrayItem(cJSON_GetObjectItem(o, "scenarios"), 0);
  const char *name = fpm_rp_str(first, "name");
  if (strncmp(name, "sample_", 7) != 0 && !strchr(name, '/')) return FPM_OK;
  fpm_status st =
    distribution(d, o, "settling_time", 1e3, "settling time [ms]", "robust_settling", err);
  if (st == FPM_OK)
    st = distribution(d, o, "residual_rms", 1e6, "residual RMS [µm]", "robust_residual", err);
  return st;
}
