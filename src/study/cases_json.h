/* cases_json.h — internal to the study layer: a robust study's cases in
 * study.db and optimum.json (cases_json.c). */
#ifndef FLEXPM_STUDY_CASES_JSON_H
#define FLEXPM_STUDY_CASES_JSON_H

#include <cjson/cJSON.h>

#include "flexpm/study_eval.h"

/* {metric: value or null} of the FPM_NMETRICS metrics m[id]. */
cJSON *fpm_metric_set_json(const fpm_metric *const *m);

/* The last evaluation case by case: [{name, ok, objective, weight, metrics}]. */
cJSON *fpm_cases_snapshot(const fpm_study_eval *ev);

/* optimum.json's `robust` and `scenarios` into J, from the snapshots of
 * the baseline, the start and the optimum X. */
void fpm_cases_json(const fpm_study *st, const fpm_study_eval *ev, const double *x,
                    const cJSON *base, const cJSON *start, const cJSON *opt, cJSON *j);

#endif
