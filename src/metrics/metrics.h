/* metrics.h — internal: the metrics that depend on the design alone (no
 * simulation): moving mass and the Eq. (34) margins, with gradients. */
#ifndef FPM_METRICS_H
#define FPM_METRICS_H

#include "flexpm/sens.h"
#include "model/model_impl.h"

/* Fill out->value and, for the np parameters ids[], out->grad. */
void fpm_metric_moving_mass(const fpm_model *m, const int *ids, int np, fpm_metric *out);
void fpm_metric_eq34(const fpm_model *m, int mode, const int *ids, int np, fpm_metric *out);

#endif
