/* simtest.h — helpers shared by the physics tests: run a simulation from
 * params and read columns of its output table. */
#ifndef FPM_SIMTEST_H
#define FPM_SIMTEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "flexpm/sim.h"

typedef struct {
  fpm_model *m;
  fpm_sim *s;
} simrun;

/* Run p to the horizon; fails the test on any error. */
static inline simrun sim_run(const fpm_params *p)
{
  simrun r = {NULL, NULL};
  fpm_error e;
  if (fpm_model_create(p, &r.m, &e) != FPM_OK) fail_msg("model: %s", e.msg);
  if (fpm_sim_create(r.m, &r.s, &e) != FPM_OK) fail_msg("sim: %s", e.msg);
  if (fpm_sim_run(r.s, &e) != FPM_OK) fail_msg("run: %s", e.msg);
  return r;
}

static inline void sim_done(simrun *r)
{
  fpm_sim_free(r->s);
  fpm_model_free(r->m);
}

static inline int sim_col(const simrun *r, const char *name)
{
  int c = fpm_sim_col(r->s, name);
  if (c < 0) fail_msg("no column %s", name);
  return c;
}

/* max_k |col(k)| */
static inline double sim_colmax(const simrun *r, const char *name)
{
  int c = sim_col(r, name);
  double m = 0.0;
  for (int k = 0; k < fpm_sim_nrows(r->s); k++)
    m = fmax(m, fabs(fpm_sim_row(r->s, k)[c]));
  return m;
}

/* max_k |a.col(k) − b.col(k)| over rows sampled at the same times. */
static inline double sim_coldiff(const simrun *a, const simrun *b, const char *name)
{
  int ca = sim_col(a, name), cb = sim_col(b, name);
  int n = fpm_sim_nrows(a->s);
  assert_int_equal(n, fpm_sim_nrows(b->s));
  double m = 0.0;
  for (int k = 0; k < n; k++) {
    assert_true(fabs(fpm_sim_row(a->s, k)[0] - fpm_sim_row(b->s, k)[0]) < 1e-15);
    m = fmax(m, fabs(fpm_sim_row(a->s, k)[ca] - fpm_sim_row(b->s, k)[cb]));
  }
  return m;
}

/* The platform error in length units: max over x, y and R·φ. */
static inline double sim_pose_diff(const simrun *a, const simrun *b)
{
  double R = fpm_model_circumradius(a->m);
  return fmax(fmax(sim_coldiff(a, b, "ex"), sim_coldiff(a, b, "ey")),
              R * sim_coldiff(a, b, "ephi"));
}

/* Inputs off: no servo, no PZT; a given initial deflection. */
static inline void params_free_vibration(fpm_params *p)
{
  fpm_params_default(p);
  p->kp = p->kd = 0.0;
  p->pzt_enabled = 0;
  p->eta0[0][0] = 1e-3;
  p->eta0[1][1] = -2e-4;
  p->eta0[2][0] = 5e-4;
  p->eta0[2][2] = 1e-4;
}

/* The patch near the tip, r = 2, 30 ms, the controller sampled at 2 kHz
 * behind 250 µs: a run that restarts at every sample. */
static inline void params_sampled_2khz(fpm_params *p)
{
  fpm_params_default(p);
  p->a1 = 0.145;
  p->a2 = 0.195;
  p->modes = 2;
  p->horizon = 0.03;
  p->sample_rate = 2000.0;
  p->loop_delay = 2.5e-4;
}

#endif
