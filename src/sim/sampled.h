/* sampled.h — internal: the sampled position loop of docs/servo.md §4,
 * which the CVODES driver runs between the sample instants (sampled.c). */
#ifndef FPM_SAMPLED_H
#define FPM_SAMPLED_H

#include "sim_impl.h"

typedef struct fpm_sampler fpm_sampler;

/* A sampler for model m (m->p.sample_rate > 0). */
fpm_status fpm_sampler_create(const fpm_model *m, fpm_sampler **out, fpm_error *err);
void fpm_sampler_free(fpm_sampler *sp);

/* Back to t = 0: no sample taken, nothing held (the drive commands 0). */
void fpm_sampler_reset(fpm_sampler *sp);

/* Time of the next event: a sample instant k/f_s or the instant a command
 * computed earlier reaches the drive (its sample instant + T). */
double fpm_sampler_next(const fpm_sampler *sp);

/* Events at t with the state y: a sample computes the next command from
 * e(t_k), ė(t_k); an application moves a command into the hold.  *changed
 * is set when the held commands changed (the right-hand side jumps). */
fpm_status fpm_sampler_events(fpm_sampler *sp, const fpm_model *m, const fpm_formulation_ops *ops,
                              double t, const double *y, int *changed, fpm_error *err);

/* Events closer than this [s] are one event (t_k + T may fall a few ulps
 * off a later t_j when T is a multiple of the period). */
double fpm_sampler_same_instant(const fpm_sampler *sp);

/* The held commands (3), before the force clamp. */
const double *fpm_sampler_hold(const fpm_sampler *sp);

#endif
