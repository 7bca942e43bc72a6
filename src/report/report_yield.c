/* report_yield.c — the yield section of a Monte Carlo sweep's report
 * (report_impl.h): a Latin-hypercube sweep whose file states a `spec:`
 * (docs/sweeps.md).  sweep.json holds the spec, the yield with its Wilson
 * interval and how many points fail each spec key (src/sweep/sweep_spec.c);
 * this writes them as a paragraph and a table, and draws the empirical
 * distribution (CDF) of the settling time, the residual and every other
 * spec'd metric over the points, with the spec as a dashed line.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/metrics.h"
#include "report_impl.h"

/* The re-optimized metric if the sweep has it, else the plain one: the
 * column the spec reads (src/sweep/sweep_spec.c). */
static int value_col(const fpm_csv *t, const char *metric)
{
  char opt[128];
  snprintf(opt, sizeof opt, "opt.%s", metric);
  int c = fpm_csv_col(t, opt);
  return c >= 0 ? c : fpm_csv_col(t, metric);
}

static double cell_num(const fpm_csv *t, int row, int col)
{
  const char *s = fpm_csv_cell(t, row + 1, col);
  char *end;
  double v = strtod(s, &end);
  return *s && *end == '\0' ? v : NAN;
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* "≤ 12 ms" for spec item IT of sweep.json. */
static void limit_text(const cJSON *it, char *buf, size_t size)
{
  char v[64];
  fpm_rp_metric_text(fpm_rp_str(it, "metric"), fpm_rp_num(it, "limit"), v, sizeof v);
  snprintf(buf, size, "%s %s", strcmp(fpm_rp_str(it, "bound"), "max") ? "≥" : "≤", v);
}

static void yield_text(fpm_doc *d, const cJSON *y)
{
  double n = fpm_rp_num(y, "points"), k = fpm_rp_num(y, "meeting_spec");
  if (!(n > 0)) {
    fpm_doc_para(d, "No point was evaluated, so there is no yield.");
    return;
  }
  fpm_doc_para(d,
               "Yield: %g of %g points meet every spec, %.1f %% (%s interval %.1f %% to "
               "%.1f %%); the metrics are those of %s. A point that failed, or a settling time "
               "that never came, meets no spec.",
               k, n, 100 * fpm_rp_num(y, "yield"), fpm_rp_str(y, "interval"),
               100 * fpm_rp_num(y, "low"), 100 * fpm_rp_num(y, "high"), fpm_rp_str(y, "of"));
}

static void spec_table(fpm_doc *d, const cJSON *spec, const cJSON *y)
{
  static const char *const head[] = {"spec key", "metric", "limit", "points out of spec"};
  const cJSON *it, *by = cJSON_GetObjectItem(y, "out_of_spec");
  fpm_doc_table(d, 4, head);
  cJSON_ArrayForEach (it, spec) {
    char lim[96], cnt[32];
    limit_text(it, lim, sizeof lim);
    snprintf(cnt, sizeof cnt, "%g of %g", fpm_rp_num(by, fpm_rp_str(it, "key")),
             fpm_rp_num(y, "points"));
    fpm_doc_row(d,
                (const char *const[]){fpm_rp_str(it, "key"),
                                      fpm_rp_metric_label(fpm_rp_str(it, "metric")), lim, cnt});
  }
  fpm_doc_table_end(d);
  const char *most = fpm_rp_str(y, "most_failed");
  if (most[0])
    fpm_doc_para(d, "The spec that fails most: %s (%g points).", most, fpm_rp_num(by, most));
  else
    fpm_doc_para(d, "Every evaluated point meets every spec.");
}

/* The staircase of the empirical CDF of V[0..n-1] (sorted, finite) over
 * N points: (v_i, i/N) to (v_i, (i+1)/N), into X, Y (2n each). */
static void staircase(const double *v, int n, int total, double *x, double *y)
{
  for (int i = 0; i < n; i++) {
    x[2 * i] = x[2 * i + 1] = v[i];
    y[2 * i] = (double)i / total;
    y[2 * i + 1] = (double)(i + 1) / total;
  }
}

/* The spec items of SPEC on METRIC as dashed vertical lines. */
static fpm_status spec_lines(fpm_figure *f, const cJSON *spec, const char *metric, double scale,
                             fpm_error *err)
{
  const cJSON *it;
  fpm_status st = FPM_OK;
  cJSON_ArrayForEach (it, spec) {
    if (st != FPM_OK || strcmp(fpm_rp_str(it, "metric"), metric)) continue;
    char label[128], lim[96];
    double x[2], y[2] = {0.0, 1.0};
    x[0] = x[1] = scale * fpm_rp_num(it, "limit");
    limit_text(it, lim, sizeof lim);
    snprintf(label, sizeof label, "spec %s", lim);
    st = fpm_figure_add_line(f, label, x, y, 2, FPM_FIG_DASHED, err);
  }
  return st;
}

static fpm_status cdf_figure(fpm_doc *d, const fpm_csv *t, const cJSON *spec, const char *metric,
                             fpm_error *err)
{
  int n = t->nrows, m = 0, col = value_col(t, metric);
  const char *unit;
  double scale = fpm_rp_metric_scale(metric, &unit);
  double *v = malloc((size_t)(n + 1) * sizeof *v), *x = malloc((size_t)(2 * n + 1) * sizeof *x);
  double *y = malloc((size_t)(2 * n + 1) * sizeof *y);
  fpm_figure *f = NULL;
  fpm_status st =
    v && x && y ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  for (int r = 0; st == FPM_OK && col >= 0 && r < n; r++) {
    double val = cell_num(t, r, col);
    if (isfinite(val)) v[m++] = scale * val;
  }
  if (st == FPM_OK) qsort(v, (size_t)m, sizeof *v, cmp_double);
  staircase(v, m, n, x, y);
  char title[160], xlabel[160], name[96], caption[512];
  snprintf(title, sizeof title, "%s: distribution over the points", fpm_rp_metric_label(metric));
  snprintf(xlabel, sizeof xlabel, unit[0] ? "%s [%s]" : "%s", fpm_rp_metric_label(metric), unit);
  if (st == FPM_OK)
    st = fpm_figure_create(title, xlabel, "fraction of points at or below", &f, err);
  if (st == FPM_OK) st = fpm_figure_add_line(f, "points", x, y, 2 * m, FPM_FIG_SOLID, err);
  if (st == FPM_OK) st = spec_lines(f, spec, metric, scale, err);
  snprintf(name, sizeof name, "cdf_%s", metric);
  snprintf(caption, sizeof caption,
           "%s (%s), its empirical distribution over the %d points: the fraction of points at "
           "or below each value (%d with a value%s). Dashed: the spec.",
           fpm_rp_metric_label(metric), metric, n, m,
           m < n ? "; the others never settled or failed, so the curve ends below 1" : "");
  if (st == FPM_OK) st = fpm_doc_figure(d, name, f, caption, err);
  fpm_figure_free(f);
  free(v);
  free(x);
  free(y);
  return st;
}

/* 1 if METRIC is drawn already (the settling time, the residual, or a
 * metric of the first I items of SPEC), or is no metric (a damaged
 * sweep.json: the name would become a file name). */
static int drawn_before(const cJSON *spec, int i, const char *metric)
{
  if (fpm_metric_find(metric) < 0) return 1;
  if (!strcmp(metric, "settling_time") || !strcmp(metric, "residual_rms")) return 1;
  for (int k = 0; k < i; k++)
    if (!strcmp(fpm_rp_str(cJSON_GetArrayItem(spec, k), "metric"), metric)) return 1;
  return 0;
}

fpm_status fpm_report_yield(fpm_doc *d, const cJSON *sj, const fpm_csv *t, fpm_error *err)
{
  const cJSON *spec = cJSON_GetObjectItem(sj, "spec"), *y = cJSON_GetObjectItem(sj, "yield");
  if (!cJSON_IsArray(spec) || !cJSON_IsObject(y)) return FPM_OK;
  fpm_doc_section(d, "yield", "Yield against the spec");
  yield_text(d, y);
  spec_table(d, spec, y);
  fpm_status st = cdf_figure(d, t, spec, "settling_time", err);
  if (st == FPM_OK) st = cdf_figure(d, t, spec, "residual_rms", err);
  for (int i = 0; st == FPM_OK && i < cJSON_GetArraySize(spec); i++) {
    const char *metric = fpm_rp_str(cJSON_GetArrayItem(spec, i), "metric");
    if (!drawn_before(spec, i, metric)) st = cdf_figure(d, t, spec, metric, err);
  }
  return st;
}
