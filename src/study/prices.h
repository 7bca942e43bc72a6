/* prices.h — internal to the study layer: what each active limit of an
 * optimum costs (prices.c), for optimum.json. */
#ifndef FPM_STUDY_PRICES_H
#define FPM_STUDY_PRICES_H

#include <cjson/cJSON.h>

#include "flexpm/study_eval.h"

/* The KKT multipliers of the optimum r of p (ev evaluated at r->x with
 * gradients GRAD, CJAC just before), and from them, added to optimum.json
 * J: for each constraint in J's "constraints" and each variable at a
 * bound in "variables" the field "multiplier" (∂f_opt per unit of the
 * problem key that sets the limit or bound) and "price" (the settling
 * time and residual per unit, from the optimum's own gradients), and in
 * "status" the KKT residual and where the multipliers come from. */
fpm_status fpm_study_prices(const fpm_study_eval *ev, const fpm_opt_problem *p,
                            const fpm_opt_result *r, const double *grad, const double *cjac,
                            cJSON *j, fpm_error *err);

#endif
