/* sampled.c — the position loop as a digital controller computes it
 * (docs/servo.md §4): at t_k = k/f_s, from e(t_k) and the measured ė(t_k),
 *
 *   D_k = a D_{k−1} + (1 − a) ė(t_k),  a = e^(−1/(f_s τ_f)),  D_{−1} = 0
 *         (D_k = ė(t_k) when τ_f = 0),
 *   u_k = k_p e(t_k) + k_d D_k + k_i I_k,   I_{k+1} = I_k + e(t_k)/f_s,
 *
 * and u_k, clamped by the drive (src/model/servo.c), is held from t_k + T
 * to t_{k+1} + T.  The commands on their way to the drive wait in a queue
 * (T may exceed a sample period).  Between events the driver integrates
 * the continuous parts (mechanics, current loop, amplifier) with CVODES and
 * restarts it at every change of the hold, where the right-hand side jumps.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sampled.h"

struct fpm_sampler {
  double fs, delay, a; /* f_s, T, filter pole (0: ideal derivative) */
  double kp, kd, ki;
  long k; /* index of the next sample */
  double D[3], I[3];
  double hold[3];
  int cap, head, n; /* queue of commands on their way to the drive */
  double *qt, *qu;  /* application times, commands (3 each) */
};

fpm_status fpm_sampler_create(const fpm_model *m, fpm_sampler **out, fpm_error *err)
{
  const fpm_params *p = fpm_model_params(m);
  fpm_sampler *sp = calloc(1, sizeof *sp);
  *out = NULL;
  if (!sp) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  sp->fs = p->sample_rate;
  sp->delay = p->loop_delay;
  sp->a = p->tau_f > 0.0 ? exp(-1.0 / (p->sample_rate * p->tau_f)) : 0.0;
  sp->kp = p->kp;
  sp->kd = p->kd;
  sp->ki = p->ki;
  sp->cap = (int)ceil(p->loop_delay * p->sample_rate) + 2;
  sp->qt = malloc(sizeof(double) * (size_t)sp->cap);
  sp->qu = malloc(sizeof(double) * 3 * (size_t)sp->cap);
  if (!sp->qt || !sp->qu) {
    fpm_sampler_free(sp);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  fpm_sampler_reset(sp);
  *out = sp;
  return FPM_OK;
}

void fpm_sampler_free(fpm_sampler *sp)
{
  if (!sp) return;
  free(sp->qt);
  free(sp->qu);
  free(sp);
}

void fpm_sampler_reset(fpm_sampler *sp)
{
  sp->k = 0;
  sp->head = sp->n = 0;
  memset(sp->D, 0, sizeof sp->D);
  memset(sp->I, 0, sizeof sp->I);
  memset(sp->hold, 0, sizeof sp->hold);
}

const double *fpm_sampler_hold(const fpm_sampler *sp)
{
  return sp->hold;
}

static double sample_time(const fpm_sampler *sp, long k)
{
  return (double)k / sp->fs;
}

double fpm_sampler_next(const fpm_sampler *sp)
{
  double ts = sample_time(sp, sp->k);
  return sp->n > 0 ? fmin(ts, sp->qt[sp->head]) : ts;
}

/* Events closer than this are one event (t_k + T may fall a few ulps off a
 * later t_j when T is a multiple of the period). */
double fpm_sampler_same_instant(const fpm_sampler *sp)
{
  return 1e-9 / sp->fs;
}

static fpm_status take_sample(fpm_sampler *sp, const fpm_model *m, const fpm_formulation_ops *ops,
                              double t, const double *y, fpm_error *err)
{
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX], rd[3], rdd[3];
  fpm_status st = ops->full_state(m, y, q, qd, FPM_WITHOUT_ANGLES, err);
  if (st == FPM_OK) st = fpm_model_desired_sliders(m, t, rd, rdd, err);
  if (st != FPM_OK) return st;
  int slot = (sp->head + sp->n) % sp->cap;
  for (int i = 0; i < 3; i++) {
    double e = rd[i] - q[FPM_Q_RHO(i)], ed = rdd[i] - qd[FPM_Q_RHO(i)];
    sp->D[i] = sp->a > 0.0 ? sp->a * sp->D[i] + (1.0 - sp->a) * ed : ed;
    sp->qu[3 * slot + i] = sp->kp * e + sp->kd * sp->D[i] + sp->ki * sp->I[i];
    sp->I[i] += e / sp->fs; /* rectangle rule */
  }
  sp->qt[slot] = sample_time(sp, sp->k) + sp->delay;
  sp->n++;
  sp->k++;
  return FPM_OK;
}

fpm_status fpm_sampler_events(fpm_sampler *sp, const fpm_model *m, const fpm_formulation_ops *ops,
                              double t, const double *y, int *changed, fpm_error *err)
{
  const double eps = fpm_sampler_same_instant(sp);
  *changed = 0;
  if (sample_time(sp, sp->k) <= t + eps) {
    if (sp->n == sp->cap)
      return fpm_error_set(err, FPM_ERR_NUMERIC, t, 0, "sampled controller: queue overflow");
    fpm_status st = take_sample(sp, m, ops, t, y, err);
    if (st != FPM_OK) return st;
  }
  while (sp->n > 0 && sp->qt[sp->head] <= t + eps) {
    memcpy(sp->hold, sp->qu + 3 * sp->head, sizeof sp->hold);
    sp->head = (sp->head + 1) % sp->cap;
    sp->n--;
    *changed = 1;
  }
  return FPM_OK;
}
