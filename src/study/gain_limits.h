/* gain_limits.h — internal: what holds each design variable at an optimum
 * (gain_limits.c), for optimum.json. */
#ifndef FPM_STUDY_GAIN_LIMITS_H
#define FPM_STUDY_GAIN_LIMITS_H

#include <cjson/cJSON.h>

#include "flexpm/study_eval.h"

/* One evaluation with gradients at x, and the KKT balance of every
 * variable: {"method", "multipliers", "variables": [{variable, optimum,
 * limited_by, shares, ...}]}, or JSON null if x cannot be evaluated. */
cJSON *fpm_limits_json(fpm_study_eval *ev, const fpm_opt_problem *p, const double *x);

#endif
