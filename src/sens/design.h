/* design.h — internal: derivatives of the model's constants per design
 * parameter (design.c). */
#ifndef FPM_SENS_DESIGN_H
#define FPM_SENS_DESIGN_H

#include "flexpm/sens.h"
#include "model/model_impl.h"

void fpm_design_model_dot(const fpm_model *m, fpm_design_id id, fpm_model_dot *d);

#endif
