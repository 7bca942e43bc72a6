/* sensitivity.h — internal: the hooks through which the CVODES driver runs
 * forward sensitivities (sensitivity.c).  Each is called only when the sim
 * has sensitivities (s->sens != NULL), except fpm_sens_free. */
#ifndef FPM_SIM_SENSITIVITY_H
#define FPM_SIM_SENSITIVITY_H

#include "flexpm/sim.h"
#include "flexpm/kernel.h"
#include "sim_impl.h"

struct fpm_sim;

/* Back to zero sensitivities at t = 0. */
fpm_status fpm_sens_restart(struct fpm_sim *s, fpm_error *err);
/* CVODES restarts at the current time (reinit_here in driver.c): the
 * sensitivities and their quadratures carry over.  save takes them at the
 * current time, before CVodeReInit; reinit restarts them after it. */
void fpm_sens_save(struct fpm_sim *s);
fpm_status fpm_sens_reinit(struct fpm_sim *s, fpm_error *err);
/* The state sensitivities at the current output time or root t (zero at
 * t = 0), parameter after parameter, each s->ny long, into yS. */
void fpm_sens_get(struct fpm_sim *s, double t, double *yS);
/* A root (band crossing or error extremum) at t, with the state y and its
 * sensitivities yS there (fpm_sens_get), after the settling bookkeeping
 * took the crossing. */
void fpm_sens_on_root(struct fpm_sim *s, double t, const double *y, const double *yS,
                      const int *dir);
/* An output sample (y, its sensitivities yS) with ctx's primal at (t, y):
 * peak aggregates with their gradients, and the sensitivity trajectory.
 * fpm_sens_get, on_root and on_sample touch only what the samples own
 * (samples.c), so the last two can run on the sample thread. */
fpm_status fpm_sens_on_sample(struct fpm_sim *s, fpm_rhs_ctx *ctx, double t, const double *y,
                              const double *yS, const double *q, const double *qd,
                              const fpm_inputs *u, const double *lambda, fpm_error *err);
/* At the end of the move, for the residual-vibration integral. */
void fpm_sens_at_tf(struct fpm_sim *s);
/* Assemble every metric's gradient into s->metrics. */
fpm_status fpm_sens_finish(struct fpm_sim *s, fpm_error *err);
void fpm_sens_free(struct fpm_sim *s);

#endif
