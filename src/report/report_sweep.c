/* report_sweep.c — the report of `flexpm sweep`'s results: sweep.json
 * (what was swept, each point's --set list) and sweep.csv (the metrics of
 * every point): metrics against each numeric axis, a bar chart per
 * material, and the paper's Fig. 4 comparison of error profiles from a few
 * points simulated again. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/csv.h"
#include "flexpm/files.h"
#include "report_impl.h"
#include "flexpm/schema.h"

/* sweep.csv as strings (flexpm/csv.h): a header row, then one row per
 * point; csv_get(t, r, c) is point r's (0-based) column c, "" outside. */
typedef fpm_csv csv;

static const char *csv_get(const csv *t, int row, int col)
{
  return fpm_csv_cell(t, row + 1, col);
}
static int csv_col(const csv *t, const char *name)
{
  return fpm_csv_col(t, name);
}

/* DIR/sweep.csv, checked against sweep.json SJ: the columns point, each
 * axis by name, status. */
static fpm_status csv_read(const char *dir, const cJSON *sj, csv *t, fpm_error *err)
{
  char *path = fpm_path_printf("%s/sweep.csv", dir);
  if (!path) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  fpm_status st = fpm_rp_input(fpm_csv_read(path, t, err), err);
  const cJSON *ax;
  int c = 1, ok = st == FPM_OK && !strcmp(fpm_csv_cell(t, 0, 0), "point");
  cJSON_ArrayForEach (ax, cJSON_GetObjectItem(sj, "axes"))
    ok = ok && !strcmp(fpm_csv_cell(t, 0, c++), fpm_rp_str(ax, "name"));
  ok = ok && !strcmp(fpm_csv_cell(t, 0, c), "status");
  if (st == FPM_OK && !ok)
    st = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                       "%s: the header does not match sweep.json (expected point, the %d axes "
                       "of sweep.json by name, status, then the metrics)",
                       path, c - 1);
  if (st) fpm_csv_free(t);
  free(path);
  return st;
}

/* A number of the table; NaN for an empty cell (a failed point). */
static double csv_num(const csv *t, int row, int col)
{
  const char *s = csv_get(t, row, col);
  char *end;
  double v = strtod(s, &end);
  return *s && *end == '\0' ? v : NAN;
}

/* ---- the sections --------------------------------------------------------------- */

/* The metric shown for a point: re-optimized if the sweep re-optimized. */
static int metric_col(const csv *t, const char *metric)
{
  char name[128];
  snprintf(name, sizeof name, "opt.%s", metric);
  int c = csv_col(t, name);
  return c >= 0 ? c : csv_col(t, metric);
}

static void points_table(fpm_doc *d, const csv *t, const cJSON *axes)
{
  enum { MAXROWS = 200 };
  static const char *const metrics[] = {"settling_time", "residual_rms", "peak_force",
                                        "peak_voltage"};
  const char *head[12];
  char cell[12][64];
  const char *row[12];
  int na = cJSON_GetArraySize(axes), nc = 0;
  if (na > 4) na = 4;
  head[nc++] = "point";
  for (int a = 0; a < na; a++)
    head[nc++] = fpm_rp_str(cJSON_GetArrayItem(axes, a), "name");
  head[nc++] = "status";
  for (int i = 0; i < 4; i++)
    head[nc++] = fpm_rp_metric_label(metrics[i]);
  fpm_doc_table(d, nc, head);
  for (int r = 0; r < t->nrows && r < MAXROWS; r++) {
    int k = 0;
    row[k++] = csv_get(t, r, 0);
    for (int a = 0; a < na; a++)
      row[k++] = csv_get(t, r, 1 + a);
    row[k++] = csv_get(t, r, csv_col(t, "status"));
    for (int i = 0; i < 4; i++) {
      fpm_rp_metric_text(metrics[i], csv_num(t, r, metric_col(t, metrics[i])), cell[i],
                         sizeof cell[i]);
      row[k++] = cell[i];
    }
    fpm_doc_row(d, row);
  }
  fpm_doc_table_end(d);
  if (t->nrows > MAXROWS)
    fpm_doc_para(d, "The first %d of %d points are shown; sweep.csv holds all of them.", MAXROWS,
                 t->nrows);
}

/* "link.youngs_modulus [Pa]": the axis with its config key's unit. */
static void axis_label(const char *key, const char *axis, char *buf, size_t size)
{
  char section[64];
  const char *dot = strchr(key, '.');
  int k = -1;
  if (dot && (size_t)(dot - key) < sizeof section) {
    snprintf(section, sizeof section, "%.*s", (int)(dot - key), key);
    k = fpm_key_find(section, dot + 1);
  }
  if (k >= 0 && fpm_keys[k].unit[0])
    snprintf(buf, size, "%s [%s]", axis, fpm_keys[k].unit);
  else
    snprintf(buf, size, "%s", axis);
}

/* Metric against numeric axis A: points not on the axis (the rigid case)
 * become a horizontal line. */
static fpm_status axis_figure(fpm_doc *d, const csv *t, int a, const char *axis, const char *key,
                              const char *metric, int naxes, fpm_error *err)
{
  const double scale = strcmp(metric, "settling_time") == 0 ? 1e3 : 1e6;
  double *x = malloc((size_t)t->nrows * sizeof *x), *y = malloc((size_t)t->nrows * sizeof *y);
  double rigid = NAN, lo = INFINITY, hi = 0.0;
  int n = 0, mc = metric_col(t, metric);
  fpm_figure *f = NULL;
  fpm_status st =
    x && y ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  for (int r = 0; st == FPM_OK && r < t->nrows; r++) {
    double xv = csv_num(t, r, 1 + a), yv = scale * csv_num(t, r, mc);
    if (strcmp(csv_get(t, r, 1 + a), "rigid") == 0) rigid = yv;
    if (!isfinite(xv)) continue;
    x[n] = xv;
    y[n++] = yv;
    lo = fmin(lo, xv);
    hi = fmax(hi, xv);
  }
  char title[256], ylabel[64], name[64], caption[512], xlabel[160];
  snprintf(title, sizeof title, "%s against %s", fpm_rp_metric_label(metric), axis);
  axis_label(key, axis, xlabel, sizeof xlabel);
  snprintf(ylabel, sizeof ylabel, "%s [%s]",
           strcmp(metric, "settling_time") == 0 ? "settling time" : "residual RMS",
           scale == 1e3 ? "ms" : "µm");
  if (st == FPM_OK) st = fpm_figure_create(title, xlabel, ylabel, &f, err);
  if (st == FPM_OK) {
    /* Log only where it is needed: PLplot labels a log axis by decades. */
    fpm_figure_set_log(f, lo > 0 && hi / lo > 30, 0);
    st = fpm_figure_add_line(f, "points", x, y, n, naxes > 1 ? FPM_FIG_POINTS : FPM_FIG_LINE_POINTS,
                             err);
  }
  if (st == FPM_OK && isfinite(rigid)) st = fpm_figure_add_hline(f, rigid, "rigid model", err);
  snprintf(name, sizeof name, "%s_vs_axis%d", metric, a + 1);
  snprintf(caption, sizeof caption,
           "%s of every point against %s%s (a missing point did not settle "
           "or failed).",
           fpm_rp_metric_label(metric), axis,
           isfinite(rigid) ? ", with the rigid model as a dashed line" : "");
  if (st == FPM_OK) st = fpm_doc_figure(d, name, f, caption, err);
  fpm_figure_free(f);
  free(x);
  free(y);
  return st;
}

/* Grouped bars of the plain and (if any) re-optimized metric per label. */
static fpm_status material_figure(fpm_doc *d, const csv *t, const char *metric, fpm_error *err)
{
  const double scale = strcmp(metric, "settling_time") == 0 ? 1e3 : 1e6;
  const char **cat = malloc((size_t)t->nrows * sizeof *cat);
  double *v = malloc((size_t)t->nrows * sizeof *v), *w = malloc((size_t)t->nrows * sizeof *w);
  int plain = csv_col(t, metric), opt = metric_col(t, metric);
  fpm_figure *f = NULL;
  char title[128], name[64], caption[512];
  fpm_status st =
    cat && v && w ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  for (int r = 0; st == FPM_OK && r < t->nrows; r++) {
    cat[r] = csv_get(t, r, 1);
    v[r] = scale * csv_num(t, r, plain);
    w[r] = scale * csv_num(t, r, opt);
  }
  snprintf(title, sizeof title, "%s per material", fpm_rp_metric_label(metric));
  if (st == FPM_OK)
    st = fpm_figure_create(title, "", scale == 1e3 ? "settling time [ms]" : "residual RMS [µm]", &f,
                           err);
  if (st == FPM_OK)
    st = fpm_figure_add_bars(f, opt != plain ? "as given" : "", cat, v, t->nrows, err);
  if (st == FPM_OK && opt != plain)
    st = fpm_figure_add_bars(f, "re-optimized", cat, w, t->nrows, err);
  snprintf(name, sizeof name, "materials_%s", metric);
  snprintf(caption, sizeof caption, "%s for each material%s; n/a: did not settle or failed.",
           fpm_rp_metric_label(metric),
           opt != plain ? ", with the design as given and re-optimized for the material" : "");
  if (st == FPM_OK) st = fpm_doc_figure(d, name, f, caption, err);
  fpm_figure_free(f);
  free(cat);
  free(v);
  free(w);
  return st;
}

/* ---- Fig. 4: a few points simulated again ---------------------------------------- */

static const char *str_or_empty(const cJSON *s)
{
  const char *v = cJSON_GetStringValue(s);
  return v ? v : "";
}

/* Up to 4 points: every point of a small sweep, else the rigid case, the
 * first, middle and last of the others. */
static int pick_points(const cJSON *points, int *pick)
{
  int n = cJSON_GetArraySize(points), m = 0, rigid = -1, first = -1, last = -1;
  if (n <= 4) {
    for (int k = 0; k < n; k++)
      pick[m++] = k;
    return m;
  }
  for (int k = 0; k < n; k++) {
    const cJSON *labels = cJSON_GetObjectItem(cJSON_GetArrayItem(points, k), "labels");
    int is_rigid = strcmp(str_or_empty(cJSON_GetArrayItem(labels, 0)), "rigid") == 0;
    if (is_rigid && rigid < 0) rigid = k;
    if (!is_rigid && first < 0) first = k;
    if (!is_rigid) last = k;
  }
  if (rigid >= 0) pick[m++] = rigid;
  if (first >= 0) pick[m++] = first;
  if (first >= 0 && rigid < 0) pick[m++] = (first + last) / 2;
  if (last > first) pick[m++] = last;
  return m;
}

static fpm_status simulate_point(const char *dir, const cJSON *sj, const cJSON *p, fpm_trace *t,
                                 fpm_params *par, fpm_error *err)
{
  const char *pdir = fpm_rp_str(p, "dir");
  memset(t, 0, sizeof *t);
  if (pdir[0]) { /* re-optimized: the point's optimum, in points/NNNN */
    if (strncmp(pdir, "points/", 7) != 0 || strchr(pdir + 7, '/') || strstr(pdir, ".."))
      return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                           "%s/sweep.json: point %g: \"dir\" is not a folder points/NNNN of "
                           "the sweep: the file is damaged",
                           dir, fpm_rp_num(p, "point"));
    char *path = fpm_path_printf("%s/%s/design.yaml", dir, pdir);
    fpm_status st = path ? fpm_rp_simulate_file(path, NULL, 0, t, par, err)
                         : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
    free(path);
    return st;
  }
  const cJSON *sets = cJSON_GetObjectItem(p, "sets"), *s;
  int n = cJSON_GetArraySize(sets);
  const char **sv = malloc(((size_t)n + 1) * sizeof *sv);
  fpm_status st = sv ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  n = 0;
  cJSON_ArrayForEach (s, sets) {
    if (st == FPM_OK && !(sv[n++] = cJSON_GetStringValue(s)))
      st = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "%s/sweep.json: point %g: \"sets\" item %d is not a string (a --set "
                         "option): the file is damaged",
                         dir, fpm_rp_num(p, "point"), n);
  }
  if (st == FPM_OK) st = fpm_rp_simulate_file(fpm_rp_str(sj, "system"), sv, n, t, par, err);
  free(sv);
  return st;
}

static fpm_status fig4(fpm_doc *d, const char *dir, const cJSON *sj, fpm_error *err)
{
  const cJSON *points = cJSON_GetObjectItem(sj, "points");
  int pick[4], n = pick_points(points, pick), m = 0;
  fpm_trace t[4];
  fpm_run_ref runs[4];
  char label[4][160];
  fpm_params par = {0};
  fpm_status st = FPM_OK;
  for (int i = 0; i < n; i++) {
    const cJSON *p = cJSON_GetArrayItem(points, pick[i]);
    fpm_error e;
    if (simulate_point(dir, sj, p, &t[m], &par, &e) != FPM_OK) {
      fpm_doc_note(d, "Point %d could not be simulated again for the error profiles: %s",
                   pick[i] + 1, e.msg);
      continue;
    }
    const cJSON *labels = cJSON_GetObjectItem(p, "labels"), *l;
    size_t k = 0;
    label[m][0] = '\0';
    cJSON_ArrayForEach (l, labels) {
      const char *ls = str_or_empty(l);
      char *end;
      double v = strtod(ls, &end);
      if (*ls && *end == '\0')
        k += (size_t)snprintf(label[m] + k, k < sizeof label[m] ? sizeof label[m] - k : 0, "%s%.4g",
                              k ? ", " : "", v);
      else
        k += (size_t)snprintf(label[m] + k, k < sizeof label[m] ? sizeof label[m] - k : 0, "%s%s",
                              k ? ", " : "", ls);
    }
    runs[m] = (fpm_run_ref){&t[m], label[m]};
    m++;
  }
  if (m > 0) {
    fpm_doc_para(d,
                 "Error profiles of %d of the points, simulated again from sweep.json (as the "
                 "paper's Fig. 4 compares the rigid model, 73 GPa and 730 GPa links).",
                 m);
    st = fpm_plot_errors(d, runs, m, par.settle_band, err);
  }
  for (int i = 0; i < m; i++)
    fpm_trace_free(&t[i]);
  return st;
}

/* ---- the report -------------------------------------------------------------------- */

static fpm_status figures(fpm_doc *d, const char *dir, const cJSON *sj, const csv *t,
                          fpm_error *err)
{
  const cJSON *axes = cJSON_GetObjectItem(sj, "axes");
  int na = cJSON_GetArraySize(axes);
  fpm_status st = FPM_OK;
  fpm_doc_section(d, "figures", "Figures");
  for (int a = 0; st == FPM_OK && a < na && a < 4; a++) {
    const cJSON *ax = cJSON_GetArrayItem(axes, a);
    if (strcmp(fpm_rp_str(ax, "key"), "link.material") == 0) {
      if (na == 1) st = material_figure(d, t, "settling_time", err);
      if (na == 1 && st == FPM_OK) st = material_figure(d, t, "residual_rms", err);
      continue;
    }
    const char *name = fpm_rp_str(ax, "name"), *key = fpm_rp_str(ax, "key");
    st = axis_figure(d, t, a, name, key, "settling_time", na, err);
    if (st == FPM_OK) st = axis_figure(d, t, a, name, key, "residual_rms", na, err);
  }
  if (st == FPM_OK) st = fpm_report_front(d, dir, sj, t, err);
  if (st == FPM_OK) st = fig4(d, dir, sj, err);
  return st;
}

fpm_status fpm_report_sweep(const char *dir, const char *html, fpm_error *err)
{
  cJSON *sj = NULL;
  csv t = {0};
  fpm_doc *d = NULL;
  char title[512];
  fpm_status st = fpm_rp_read_json(dir, "sweep.json", &sj, err);
  if (st == FPM_OK) st = csv_read(dir, sj, &t, err);
  snprintf(title, sizeof title, "flexpm sweep: %s", fpm_rp_str(sj, "sweep"));
  if (st == FPM_OK) st = fpm_doc_create(title, &d, err);
  if (st == FPM_OK) {
    const cJSON *s = cJSON_GetObjectItem(sj, "status");
    fpm_doc_section(d, "summary", "Summary");
    fpm_doc_para(d, "Sweep %s of system %s: %g points (%s), %g evaluated, %g failed%s%s.",
                 fpm_rp_str(sj, "sweep"), fpm_rp_str(sj, "system"), fpm_rp_num(s, "points"),
                 fpm_rp_str(sj, "design"), fpm_rp_num(s, "evaluated"), fpm_rp_num(s, "failed"),
                 fpm_rp_str(sj, "reoptimize")[0] ? "; the design re-optimized at every point by "
                                                 : "",
                 fpm_rp_str(sj, "reoptimize"));
    if (cJSON_IsTrue(cJSON_GetObjectItem(s, "interrupted")))
      fpm_doc_note(d, "The sweep was interrupted: only the evaluated points are shown.");
    points_table(d, &t, cJSON_GetObjectItem(sj, "axes"));
    st = fpm_report_yield(d, sj, &t, err);
    if (st == FPM_OK) st = figures(d, dir, sj, &t, err);
  }
  if (st == FPM_OK) {
    const char *rows[8 + 2 * FPM_RP_SOLVER_ROWS] = {"sweep design", fpm_rp_str(sj, "design"),
                                                    "system config", fpm_rp_str(sj, "system")};
    char solver[FPM_RP_SOLVER_ROWS][2][128], par[2][256];
    int n = 2;
    if (fpm_rp_str(sj, "start")[0]) { /* how the re-optimizations started */
      rows[2 * n] = "re-optimization starts";
      rows[2 * n++ + 1] = fpm_rp_str(sj, "start");
    }
    if (fpm_rp_parallel_row(dir, "sweep.db", par)) {
      rows[2 * n] = par[0];
      rows[2 * n++ + 1] = par[1];
    }
    fpm_config *sys = NULL;
    fpm_error e;
    /* The system's solver settings, which the points share unless an axis
     * or a --set changes them. */
    if (fpm_config_load(fpm_rp_str(sj, "system"), NULL, 0, &sys, &e) == FPM_OK)
      for (int i = 0, ns = fpm_rp_solver_rows(fpm_config_params(sys), solver); i < ns; i++, n++)
        rows[2 * n] = solver[i][0], rows[2 * n + 1] = solver[i][1];
    fpm_config_free(sys);
    const char *titles[] = {"Sweep, system and study configs (source)"};
    const char *texts[] = {fpm_rp_str(sj, "source")};
    fpm_rp_provenance(d, rows, n, titles, texts, 1);
    st = fpm_doc_write(d, dir, html, err);
  }
  fpm_doc_free(d);
  fpm_csv_free(&t);
  cJSON_Delete(sj);
  return st;
}
