/* sweep_spec.c — the spec of a Monte Carlo sweep and its yield
 * (sweep_spec.h).
 *
 * The spec keys are not listed anywhere: a key is a row of the metric
 * table (flexpm/metrics.h) joined to a row of the bound table below, so a
 * new metric can be spec'd as soon as it exists.  The yield's interval is
 * the Wilson score interval, which stays inside [0, 1] and keeps its
 * coverage near the ends (a yield of 48/48 still has a lower bound below
 * 1), where the normal approximation p ± z √(p(1−p)/n) collapses.
 */
#include "sweep_spec.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The bounds a spec key may give: its suffix and whether it is an upper
 * bound. */
static const struct {
  const char *suffix;
  int upper;
} bounds[] = {{"_max", 1}, {"_min", 0}};
enum { NBOUNDS = sizeof bounds / sizeof bounds[0] };

/* z of a two-sided 95 % interval: the 0.975 quantile of the normal law. */
static const double Z95 = 1.959963984540054;

/* "settling_time_max" for item IT. */
static const char *spec_key(const fpm_spec_item *it, char *buf, size_t size)
{
  snprintf(buf, size, "%s%s", fpm_metric_name((fpm_metric_id)it->metric),
           bounds[it->upper ? 0 : 1].suffix);
  return buf;
}

/* 1 if V (NaN: undefined) meets item IT. */
static int spec_meets(const fpm_spec_item *it, double v)
{
  return isfinite(v) && (it->upper ? v <= it->limit : v >= it->limit);
}

/* The Wilson score interval [*lo, *hi] of K successes in N trials at the
 * two-sided normal quantile Z (1.96 for 95 %); N > 0. */
static void wilson_interval(int k, int n, double z, double *lo, double *hi)
{
  double p = (double)k / n, z2n = z * z / n;
  double centre = (p + 0.5 * z2n) / (1.0 + z2n);
  double half = z / (1.0 + z2n) * sqrt(p * (1.0 - p) / n + 0.25 * z2n / n);
  /* At k = 0 (k = n) the bound is 0 (1) exactly, not a rounding of it. */
  *lo = k == 0 ? 0.0 : fmax(0.0, centre - half);
  *hi = k == n ? 1.0 : fmin(1.0, centre + half);
}

/* ---- parsing ---------------------------------------------------------------- */

/* The metric id and bound of key K (a scalar) among the first NMETRICS
 * metrics, or −1. */
static int key_of(const fpm_ynode *k, int nmetrics, int *upper)
{
  for (int id = 0; id < nmetrics; id++) {
    const char *name = fpm_metric_name((fpm_metric_id)id);
    size_t n = strlen(name);
    for (int b = 0; b < NBOUNDS; b++)
      if (k->len == n + strlen(bounds[b].suffix) && strncmp(k->text, name, n) == 0 &&
          strcmp(k->text + n, bounds[b].suffix) == 0) {
        *upper = bounds[b].upper;
        return id;
      }
  }
  return -1;
}

/* "settling_time, residual_rms, …" for the unknown-key message. */
static void metric_list(int nmetrics, char *buf, size_t size)
{
  size_t used = 0;
  buf[0] = '\0';
  for (int id = 0; id < nmetrics && used < size; id++)
    used += (size_t)snprintf(buf + used, size - used, "%s%s", id ? ", " : "",
                             fpm_metric_name((fpm_metric_id)id));
}

static fpm_status unknown_key(const fpm_sctx *c, const fpm_ynode *k, int nmetrics)
{
  char list[FPM_ERRMSG_LEN], got[FPM_YESC_LEN];
  metric_list(nmetrics, list, sizeof list);
  if (k->kind != FPM_YSCALAR)
    return fpm_sc_error(c, k, "spec: expected a key METRIC_max or METRIC_min, got %s",
                        fpm_ydescribe(k, got, sizeof got));
  return fpm_sc_error(c, k,
                      "spec.%s: unknown key (a spec key is METRIC_max or METRIC_min with "
                      "METRIC one of %s)",
                      fpm_yescape(k->text, k->len, FPM_YVALUE_MAX, got, sizeof got), list);
}

/* The slot of (metric, upper) in S, or −1. */
static int find_item(const fpm_sweep_spec *s, int metric, int upper)
{
  for (int i = 0; i < s->n; i++)
    if (s->item[i].metric == metric && s->item[i].upper == upper) return i;
  return -1;
}

/* A _min above the _max of the same metric: no point can meet it. */
static fpm_status check_pairs(const fpm_sctx *c, const fpm_ynode *map, const fpm_sweep_spec *s)
{
  for (int i = 0; i < s->n; i++) {
    int j = s->item[i].upper ? find_item(s, s->item[i].metric, 0) : -1;
    if (j >= 0 && s->item[j].limit > s->item[i].limit) {
      char a[64], b[64];
      return fpm_sc_error(c, map, "spec: %s (%g) is above %s (%g): no point can meet the spec",
                          spec_key(&s->item[j], a, sizeof a), s->item[j].limit,
                          spec_key(&s->item[i], b, sizeof b), s->item[i].limit);
    }
  }
  return FPM_OK;
}

fpm_status fpm_sweep_spec_parse(const fpm_sctx *c, const fpm_ynode *map, int lhs, int nmetrics,
                                fpm_sweep_spec *s)
{
  fpm_bound none = {FPM_BD_NONE, 0};
  const fpm_ynode *seen[FPM_SPEC_MAX] = {0};
  memset(s, 0, sizeof *s);
  if (map->kind == FPM_YMAP && map->n == 0)
    return fpm_sc_error(c, map,
                        "spec: empty: give at least one METRIC_max or METRIC_min, e.g. "
                        "{settling_time_max: 0.012}");
  if (map->kind != FPM_YMAP)
    return fpm_sc_expected(c, map, "spec",
                           "a mapping of METRIC_max or METRIC_min to a number, "
                           "e.g. {settling_time_max: 0.012}");
  if (!lhs)
    return fpm_sc_error(c, map,
                        "spec: only for design: latin_hypercube (a yield is the "
                        "fraction of a random sample that meets the spec)");
  for (size_t i = 0; i + 1 < map->n; i += 2) {
    const fpm_ynode *k = map->item[i];
    int upper = 0, id = k->kind == FPM_YSCALAR ? key_of(k, nmetrics, &upper) : -1;
    if (id < 0) return unknown_key(c, k, nmetrics);
    int slot = 2 * id + !upper;
    if (seen[slot])
      return fpm_sc_error(c, k, "spec.%s: duplicate key (first at line %d, column %d)", k->text,
                          seen[slot]->line, seen[slot]->col);
    seen[slot] = k;
    char path[FPM_SPATH_LEN];
    fpm_spec_item *it = &s->item[s->n];
    snprintf(path, sizeof path, "spec.%s", k->text);
    it->metric = id;
    it->upper = upper;
    fpm_status st = fpm_sc_number(c, map->item[i + 1], path, none, none,
                                  fpm_metric_unit((fpm_metric_id)id), &it->limit);
    if (st) return st;
    s->n++;
  }
  return check_pairs(c, map, s);
}

/* ---- the yield ------------------------------------------------------------------ */

/* The column the spec of METRIC reads: opt.METRIC if the sweep has it. */
static int spec_column(const fpm_sweep_columns_t *c, int metric)
{
  char opt[96];
  const char *name = fpm_metric_name((fpm_metric_id)metric);
  snprintf(opt, sizeof opt, "opt.%s", name);
  int plain = -1;
  for (int i = 0; i < c->n; i++) {
    if (!strcmp(c->name[i], opt)) return i;
    if (!strcmp(c->name[i], name) && plain < 0) plain = i;
  }
  return plain;
}

/* One point against the spec: "meets_spec" and the keys it fails into P;
 * each failed key counted in FAILS.  Returns 1 if it meets the spec. */
static int point_json(const fpm_sweep_spec *s, const int *col, const fpm_sweep_row *row, int *fails,
                      cJSON *p)
{
  cJSON *out = cJSON_CreateArray();
  int ok = 1;
  for (int i = 0; i < s->n; i++) {
    char key[64];
    if (spec_meets(&s->item[i], col[i] >= 0 ? row->v[col[i]] : NAN)) continue;
    ok = 0;
    fails[i]++;
    cJSON_AddItemToArray(out, cJSON_CreateString(spec_key(&s->item[i], key, sizeof key)));
  }
  cJSON_AddBoolToObject(p, "meets_spec", ok);
  cJSON_AddItemToObject(p, "out_of_spec", out);
  return ok;
}

static void yield_json(const fpm_sweep_spec *s, int points, int pass, const int *fails,
                       int reoptimized, cJSON *j)
{
  cJSON *y = cJSON_AddObjectToObject(j, "yield");
  cJSON *by = cJSON_CreateObject();
  char key[64];
  int most = -1;
  cJSON_AddStringToObject(y, "of",
                          reoptimized ? "the re-optimized design of each point (opt.*)"
                                      : "each point as sampled");
  cJSON_AddNumberToObject(y, "points", points);
  cJSON_AddNumberToObject(y, "meeting_spec", pass);
  if (points > 0) {
    double lo, hi;
    wilson_interval(pass, points, Z95, &lo, &hi);
    cJSON_AddNumberToObject(y, "yield", (double)pass / points);
    cJSON_AddStringToObject(y, "interval", "Wilson score, 95 %");
    cJSON_AddNumberToObject(y, "low", lo);
    cJSON_AddNumberToObject(y, "high", hi);
  } else {
    cJSON_AddNullToObject(y, "yield");
  }
  for (int i = 0; i < s->n; i++) {
    cJSON_AddNumberToObject(by, spec_key(&s->item[i], key, sizeof key), fails[i]);
    if (fails[i] > 0 && (most < 0 || fails[i] > fails[most])) most = i;
  }
  cJSON_AddItemToObject(y, "out_of_spec", by);
  if (most >= 0)
    cJSON_AddStringToObject(y, "most_failed", spec_key(&s->item[most], key, sizeof key));
  else
    cJSON_AddNullToObject(y, "most_failed");
}

/* One spec item as sweep.json keeps it: its key, metric, bound, limit and
 * unit, and the column of sweep.csv it reads. */
static cJSON *item_json(const fpm_spec_item *it, const char *column)
{
  cJSON *o = cJSON_CreateObject();
  char key[64];
  cJSON_AddStringToObject(o, "key", spec_key(it, key, sizeof key));
  cJSON_AddStringToObject(o, "metric", fpm_metric_name((fpm_metric_id)it->metric));
  cJSON_AddStringToObject(o, "bound", it->upper ? "max" : "min");
  cJSON_AddNumberToObject(o, "limit", it->limit);
  cJSON_AddStringToObject(o, "unit", fpm_metric_unit((fpm_metric_id)it->metric));
  cJSON_AddStringToObject(o, "column", column);
  return o;
}

void fpm_sweep_spec_json(const fpm_sweep_spec *s, const fpm_sweep_columns_t *c,
                         const fpm_sweep_row *rows, int n, cJSON *j)
{
  if (s->n == 0) return;
  int col[FPM_SPEC_MAX], fails[FPM_SPEC_MAX] = {0}, points = 0, pass = 0, reopt = 0;
  cJSON *limits = cJSON_AddArrayToObject(j, "spec");
  for (int i = 0; i < s->n; i++) {
    col[i] = spec_column(c, s->item[i].metric);
    reopt |= col[i] >= c->nplain;
    cJSON_AddItemToArray(limits, item_json(&s->item[i], col[i] >= 0 ? c->name[col[i]] : ""));
  }
  /* Point k is item k of "points" (walked, not indexed: a list). */
  cJSON *p = cJSON_GetObjectItem(j, "points") ? cJSON_GetObjectItem(j, "points")->child : NULL;
  for (int k = 0; k < n && p; k++, p = p->next) {
    if (!rows[k].done) continue;
    points++;
    pass += point_json(s, col, &rows[k], fails, p);
  }
  yield_json(s, points, pass, fails, reopt, j);
}
