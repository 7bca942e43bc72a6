/* cases_json.c — a robust study's cases in its results (cases_json.h):
 * each evaluation case by case for study.db, and optimum.json's
 * `scenarios` (every case with the --set options that make it and its
 * metrics at the optimum, the baseline and the start) and `robust` (the
 * aggregate, and the worst and the mean case of baseline, start and
 * optimum: what robustness costs and what it buys).
 */
#include "cases_json.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "flexpm/json.h"
#include "flexpm/numbers.h"

cJSON *fpm_metric_set_json(const fpm_metric *const *m)
{
  cJSON *j = cJSON_CreateObject();
  for (int id = 0; id < FPM_NMETRICS; id++)
    if (m[id]->defined)
      cJSON_AddNumberToObject(j, fpm_metric_name(id), m[id]->value);
    else
      cJSON_AddNullToObject(j, fpm_metric_name(id));
  return j;
}

static cJSON *case_metrics(const fpm_study_eval *ev, int s)
{
  const fpm_metric *m[FPM_NMETRICS];
  for (int id = 0; id < FPM_NMETRICS; id++)
    m[id] = fpm_study_eval_case_metric(ev, s, id);
  return fpm_metric_set_json(m);
}

cJSON *fpm_cases_snapshot(const fpm_study_eval *ev)
{
  cJSON *a = cJSON_CreateArray();
  for (int s = 0; s < fpm_study_eval_ncases(ev); s++) {
    cJSON *v = cJSON_CreateObject();
    int ok = fpm_study_eval_case_status(ev, s) == 0;
    cJSON_AddStringToObject(v, "name", fpm_study_eval_case_name(ev, s));
    cJSON_AddBoolToObject(v, "ok", ok);
    if (ok) {
      cJSON_AddNumberToObject(v, "objective", fpm_study_eval_case_f(ev, s));
      cJSON_AddNumberToObject(v, "weight", fpm_study_eval_case_weight(ev, s));
      cJSON_AddItemToObject(v, "metrics", case_metrics(ev, s));
    }
    cJSON_AddItemToArray(a, v);
  }
  return a;
}

/* The --set options that make case s of ST with the design X. */
static cJSON *case_sets(const fpm_study *st, const fpm_study_eval *ev, int s, const double *x)
{
  const fpm_study_case *c = fpm_study_case_at(st, s);
  cJSON *a = cJSON_CreateArray();
  for (int i = 0; i < c->nsets; i++)
    cJSON_AddItemToArray(a, cJSON_CreateString(c->sets[i]));
  for (int i = 0; i < c->nscatter; i++) {
    char num[FPM_NUM_LEN], set[160];
    int id = c->scatter_design[i];
    double v = fpm_design_get(&c->params, (fpm_design_id)id);
    for (int k = 0; k < fpm_study_problem(st)->nvars; k++)
      if (fpm_study_eval_var(ev, k) == id) v = c->factor[k] * x[k];
    snprintf(set, sizeof set, "%s=%s", fpm_design_info_of((fpm_design_id)id)->name,
             fpm_num_text(v, num, sizeof num));
    cJSON_AddItemToArray(a, cJSON_CreateString(set));
  }
  return a;
}

/* Item s of a snapshot as {objective, metrics} (or {error}). */
static cJSON *at(const cJSON *snap, int s)
{
  const cJSON *v = cJSON_GetArrayItem(snap, s);
  cJSON *o = cJSON_CreateObject();
  const cJSON *f = cJSON_GetObjectItem(v, "objective");
  if (cJSON_IsNumber(f)) {
    cJSON_AddNumberToObject(o, "objective", f->valuedouble);
    cJSON_AddItemToObject(o, "metrics", cJSON_Duplicate(cJSON_GetObjectItem(v, "metrics"), 1));
  } else {
    cJSON_AddNullToObject(o, "objective");
  }
  return o;
}

/* {case, objective} of the worst case of a snapshot and the mean objective. */
static void summary(const cJSON *snap, cJSON *worst, cJSON *mean, const char *which)
{
  const cJSON *v, *w = NULL;
  double sum = 0.0;
  int n = 0, failed = 0;
  cJSON_ArrayForEach (v, snap) {
    const cJSON *f = cJSON_GetObjectItem(v, "objective");
    if (!cJSON_IsNumber(f)) {
      failed = 1;
      continue;
    }
    sum += f->valuedouble;
    n++;
    if (!w || f->valuedouble > cJSON_GetObjectItem(w, "objective")->valuedouble) w = v;
  }
  cJSON *o = cJSON_AddObjectToObject(worst, which);
  if (w && !failed) {
    cJSON_AddStringToObject(o, "case", cJSON_GetStringValue(cJSON_GetObjectItem(w, "name")));
    cJSON_AddNumberToObject(o, "objective", cJSON_GetObjectItem(w, "objective")->valuedouble);
    cJSON_AddNumberToObject(mean, which, sum / n);
  } else {
    cJSON_AddStringToObject(o, "error", "a case could not be evaluated");
    cJSON_AddNullToObject(mean, which);
  }
}

void fpm_cases_json(const fpm_study *st, const fpm_study_eval *ev, const double *x,
                    const cJSON *base, const cJSON *start, const cJSON *opt, cJSON *j)
{
  int S = fpm_study_eval_ncases(ev);
  cJSON *r = cJSON_AddObjectToObject(j, "robust");
  cJSON_AddNumberToObject(r, "cases", S);
  cJSON_AddStringToObject(r, "aggregate", fpm_aggregate_name(fpm_study_aggregate(st)));
  if (fpm_study_aggregate(st) == FPM_AGG_WORST) {
    cJSON_AddNumberToObject(r, "ks_rho", fpm_study_ks_rho(st));
    cJSON_AddNumberToObject(r, "ks_bias_bound", log((double)S) / fpm_study_ks_rho(st));
  }
  cJSON *worst = cJSON_AddObjectToObject(r, "worst"), *mean = cJSON_AddObjectToObject(r, "mean");
  summary(base, worst, mean, "baseline");
  summary(start, worst, mean, "start");
  summary(opt, worst, mean, "optimum");
  cJSON *a = cJSON_AddArrayToObject(j, "scenarios");
  for (int s = 0; s < S; s++) {
    cJSON *v = at(opt, s);
    cJSON_AddStringToObject(v, "name", fpm_study_eval_case_name(ev, s));
    cJSON_AddItemToObject(v, "set", case_sets(st, ev, s, x));
    const cJSON *w = cJSON_GetObjectItem(cJSON_GetArrayItem(opt, s), "weight");
    if (cJSON_IsNumber(w)) cJSON_AddNumberToObject(v, "weight", w->valuedouble);
    cJSON_AddItemToObject(v, "baseline", at(base, s));
    cJSON_AddItemToObject(v, "start", at(start, s));
    cJSON_AddItemToArray(a, v);
  }
}
