/* sensitivity.h — internal: the hooks through which the CVODES driver runs
 * forward sensitivities (sensitivity.c).  Each is called only when the sim
 * has sensitivities (s->sens != NULL), except fpm_sens_free. */
#ifndef FPM_SIM_SENSITIVITY_H
#define FPM_SIM_SENSITIVITY_H

#include "flexpm/sim.h"
#include "flexpm/kernel.h"

struct fpm_sim;

/* Back to zero sensitivities at t = 0. */
fpm_status fpm_sens_restart(struct fpm_sim *s, fpm_error *err);
/* CVODES restarts at the current time (reinit_here in driver.c): the
 * sensitivities and their quadratures carry over.  save takes them at the
 * current time, before CVodeReInit; reinit restarts them after it. */
void fpm_sens_save(struct fpm_sim *s);
fpm_status fpm_sens_reinit(struct fpm_sim *s, fpm_error *err);
/* A root (band crossing or error extremum) at t. */
void fpm_sens_on_root(struct fpm_sim *s, double t, const int *dir);
/* An output sample: peak aggregates with their gradients, and the
 * sensitivity trajectory. */
fpm_status fpm_sens_on_sample(struct fpm_sim *s, double t, const double *y, const double *q,
                              const double *qd, const fpm_inputs *u, const double *lambda,
                              fpm_error *err);
/* At the end of the move, for the residual-vibration integral. */
void fpm_sens_at_tf(struct fpm_sim *s);
/* Assemble every metric's gradient into s->metrics. */
fpm_status fpm_sens_finish(struct fpm_sim *s, fpm_error *err);
void fpm_sens_free(struct fpm_sim *s);

#endif
