/* report_front.c — the Pareto front of a sweep over one key of a study's
 * problem, re-optimized at every point (report_impl.h):
 *
 *   - an epsilon-constraint front (axis problem.constraints.KEY): the
 *     optimal objective f* against the limit, each point's price of that
 *     limit (the sum of the "multiplier" of the constraints it sets, in its
 *     optimum.json) drawn as the tangent there;
 *   - a weighted-sum front (axis problem.objective.METRIC.weight): the
 *     settling surrogate S against the residual R of each optimum, with
 *     the tangent of slope dS/dR = −(w_R / s_R) / (w_S / s_S) the weights
 *     give.
 * Points that no other point beats in both coordinates (fewer volts and a
 * lower f*; a lower S and a lower R) are marked as non-dominated.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/csv.h"
#include "flexpm/files.h"
#include "report_impl.h"

/* The optimum.json of sweep point K (sweep.json's "points"), or NULL. */
static cJSON *point_optimum(const char *dir, const cJSON *sj, int k)
{
  const char *pdir = fpm_rp_str(cJSON_GetArrayItem(cJSON_GetObjectItem(sj, "points"), k), "dir");
  if (strncmp(pdir, "points/", 7) != 0 || strstr(pdir, "..")) return NULL;
  char *sub = fpm_path_printf("%s/%s", dir, pdir);
  cJSON *o = NULL;
  fpm_error e;
  if (sub && fpm_rp_read_json(sub, "optimum.json", &o, &e) != FPM_OK) o = NULL;
  free(sub);
  return o;
}

/* The price of problem key KEY ("constraints.voltage_max") at optimum O. */
static double key_price(const cJSON *o, const char *key)
{
  const cJSON *c;
  double p = 0.0;
  int any = 0;
  cJSON_ArrayForEach (c, cJSON_GetObjectItem(o, "constraints"))
    if (!strcmp(fpm_rp_str(c, "key"), key) && isfinite(fpm_rp_num(c, "multiplier"))) {
      p += fpm_rp_num(c, "multiplier");
      any = 1;
    }
  return any ? p : NAN;
}

/* The weight / scale of the objective term of METRIC at optimum O. */
static double term_weight(const cJSON *o, const char *metric)
{
  const cJSON *t;
  cJSON_ArrayForEach (t, cJSON_GetObjectItem(cJSON_GetObjectItem(o, "objective"), "terms"))
    if (!strcmp(fpm_rp_str(t, "metric"), metric))
      return fpm_rp_num(t, "weight") / fpm_rp_num(t, "scale");
  return NAN;
}

/* 1 for the points (x_i, y_i) that no other point beats in both. */
static void non_dominated(const double *x, const double *y, int n, int *nd)
{
  for (int i = 0; i < n; i++) {
    nd[i] = isfinite(x[i]) && isfinite(y[i]);
    for (int j = 0; nd[i] && j < n; j++)
      if (j != i && x[j] <= x[i] && y[j] <= y[i] && (x[j] < x[i] || y[j] < y[i])) nd[i] = 0;
  }
}

/* Points, the non-dominated ones again, and a tangent of slope s[i] at
 * each, H wide. */
static fpm_status draw(fpm_figure *f, const double *x, const double *y, const double *s, int n,
                       double h, const char *tangents, fpm_error *err)
{
  int *nd = malloc((size_t)(n ? n : 1) * sizeof *nd);
  double *xn = malloc((size_t)(n ? n : 1) * sizeof *xn),
         *yn = malloc((size_t)(n ? n : 1) * sizeof *yn);
  fpm_status st =
    nd && xn && yn ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  int m = 0, first = 1;
  if (st == FPM_OK) {
    non_dominated(x, y, n, nd);
    for (int i = 0; i < n; i++)
      if (nd[i]) xn[m] = x[i], yn[m++] = y[i];
    st = fpm_figure_add_line(f, "optima", x, y, n, FPM_FIG_LINE_POINTS, err);
  }
  if (st == FPM_OK && m)
    st = fpm_figure_add_line(f, "non-dominated", xn, yn, m, FPM_FIG_POINTS, err);
  for (int i = 0; st == FPM_OK && i < n; i++) {
    if (!isfinite(s[i]) || !isfinite(x[i]) || !isfinite(y[i])) continue;
    double tx[2] = {x[i] - h, x[i] + h}, ty[2] = {y[i] - s[i] * h, y[i] + s[i] * h};
    st = fpm_figure_add_line(f, first ? tangents : "", tx, ty, 2, FPM_FIG_DASHED, err);
    first = 0;
  }
  free(nd);
  free(xn);
  free(yn);
  return st;
}

/* Half the spread of X over its count, for the tangents' length. */
static double half_step(const double *x, int n)
{
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < n; i++)
    if (isfinite(x[i])) lo = fmin(lo, x[i]), hi = fmax(hi, x[i]);
  return n > 1 && hi > lo ? 0.3 * (hi - lo) / (n - 1) : 0.0;
}

/* The point of sweep.csv row R (its "point" column, 1-based) as an index. */
static int row_point(const fpm_csv *t, int r)
{
  return (int)strtol(fpm_csv_cell(t, r + 1, 0), NULL, 10) - 1;
}

static double cell_num(const fpm_csv *t, int r, int col)
{
  const char *v = fpm_csv_cell(t, r + 1, col);
  return v[0] ? strtod(v, NULL) : NAN;
}

/* Epsilon-constraint: x the limit, y f*, slope the price of KEY. */
static void constraint_data(const char *dir, const cJSON *sj, const fpm_csv *t, const char *key,
                            fpm_front *fr)
{
  int cf = fpm_csv_col(t, "objective");
  for (int r = 0; r < fr->n; r++) {
    fr->x[r] = strtod(fpm_csv_cell(t, r + 1, 1), NULL);
    fr->y[r] = cell_num(t, r, cf);
    cJSON *o = point_optimum(dir, sj, row_point(t, r));
    fr->slope[r] = o ? key_price(o, key) : NAN;
    cJSON_Delete(o);
  }
}

/* Weighted sum: x the residual [µm], y the settling surrogate [ms], slope
 * dS/dR = −(w_R/s_R)/(w_S/s_S) [s/m], in ms per µm. */
static void weight_data(const char *dir, const cJSON *sj, const fpm_csv *t, fpm_front *fr)
{
  int cs = fpm_csv_col(t, "opt.settling_surrogate"), cr = fpm_csv_col(t, "opt.residual_rms");
  for (int r = 0; r < fr->n; r++) {
    fr->x[r] = 1e6 * cell_num(t, r, cr);
    fr->y[r] = 1e3 * cell_num(t, r, cs);
    cJSON *o = point_optimum(dir, sj, row_point(t, r));
    fr->slope[r] =
      o ? -1e-3 * term_weight(o, "residual_rms") / term_weight(o, "settling_surrogate") : NAN;
    cJSON_Delete(o);
  }
}

void fpm_front_free(fpm_front *fr)
{
  free(fr->x);
  free(fr->y);
  free(fr->slope);
  memset(fr, 0, sizeof *fr);
}

fpm_status fpm_front_data(const char *dir, const cJSON *sj, const fpm_csv *t, fpm_front *fr,
                          fpm_error *err)
{
  const cJSON *axes = cJSON_GetObjectItem(sj, "axes");
  const char *key = fpm_rp_str(cJSON_GetArrayItem(axes, 0), "key");
  size_t len = strlen(key);
  memset(fr, 0, sizeof *fr);
  if (cJSON_GetArraySize(axes) != 1 || !fpm_rp_str(sj, "reoptimize")[0]) return FPM_OK;
  if (!strncmp(key, "problem.constraints.", 20))
    fr->kind = FPM_FRONT_CONSTRAINT;
  else if (!strncmp(key, "problem.objective.", 18) && len > 7 && !strcmp(key + len - 7, ".weight"))
    fr->kind = FPM_FRONT_WEIGHTS;
  else
    return FPM_OK;
  fr->key = key + strlen("problem.");
  fr->n = t->nrows;
  fr->x = calloc((size_t)fr->n + 1, sizeof *fr->x);
  fr->y = calloc((size_t)fr->n + 1, sizeof *fr->y);
  fr->slope = calloc((size_t)fr->n + 1, sizeof *fr->slope);
  if (!fr->x || !fr->y || !fr->slope) {
    fpm_front_free(fr);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
  }
  if (fr->kind == FPM_FRONT_CONSTRAINT)
    constraint_data(dir, sj, t, fr->key, fr);
  else
    weight_data(dir, sj, t, fr);
  return FPM_OK;
}

static fpm_status constraint_front(fpm_doc *d, const fpm_front *fr, fpm_error *err)
{
  fpm_figure *f = NULL;
  char title[256], caption[640];
  snprintf(title, sizeof title, "Front: the optimal objective against %s", fr->key);
  fpm_status st = fpm_figure_create(title, fr->key, "optimal objective f*", &f, err);
  if (st == FPM_OK)
    st = draw(f, fr->x, fr->y, fr->slope, fr->n, half_step(fr->x, fr->n),
              "price (slope of the front)", err);
  snprintf(caption, sizeof caption,
           "An epsilon-constraint front: the study re-optimized at every value of %s. The dashed "
           "tangent at each optimum has the slope of its price, the Lagrange multiplier of the "
           "limit (optimum.json): d(f*)/d(limit). Where the limit is not active the price is 0.",
           fr->key);
  if (st == FPM_OK) st = fpm_doc_figure(d, "front", f, caption, err);
  fpm_figure_free(f);
  return st;
}

static fpm_status weight_front(fpm_doc *d, const fpm_front *fr, fpm_error *err)
{
  fpm_figure *f = NULL;
  fpm_status st = fpm_figure_create("Front: settling against residual vibration",
                                    "residual RMS [µm]", "settling surrogate [ms]", &f, err);
  if (st == FPM_OK)
    st = draw(f, fr->x, fr->y, fr->slope, fr->n, half_step(fr->x, fr->n), "slope the weights give",
              err);
  if (st == FPM_OK)
    st = fpm_doc_figure(d, "front", f,
                        "A weighted-sum front: the study re-optimized for every weight of the "
                        "residual term. Each optimum trades settling against residual at the slope "
                        "the weights give (dashed); the non-dominated points are marked.",
                        err);
  fpm_figure_free(f);
  return st;
}

fpm_status fpm_report_front(fpm_doc *d, const char *dir, const cJSON *sj, const fpm_csv *t,
                            fpm_error *err)
{
  fpm_front fr;
  fpm_status st = fpm_front_data(dir, sj, t, &fr, err);
  if (st == FPM_OK && fr.kind == FPM_FRONT_CONSTRAINT) st = constraint_front(d, &fr, err);
  if (st == FPM_OK && fr.kind == FPM_FRONT_WEIGHTS) st = weight_front(d, &fr, err);
  fpm_front_free(&fr);
  return st;
}
