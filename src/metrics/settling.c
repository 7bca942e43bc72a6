/* settling.c — settling-time bookkeeping over band crossings (settling.h). */
#include <math.h>

#include "flexpm/settling.h"

static int any_outside(const fpm_settling *s)
{
  return s->outside[0] || s->outside[1] || s->outside[2];
}

void fpm_settling_init(fpm_settling *s, double band)
{
  s->band = band;
  s->outside[0] = s->outside[1] = s->outside[2] = 0;
  s->t_entry = 0.0;
  s->resyncs = 0;
}

void fpm_settling_event(fpm_settling *s, double t, const int dir[3])
{
  int was_outside = any_outside(s);
  for (int k = 0; k < 3; k++) {
    if (dir[k] > 0)
      s->outside[k] = 0;
    else if (dir[k] < 0)
      s->outside[k] = 1;
  }
  if (was_outside && !any_outside(s)) s->t_entry = t;
}

void fpm_settling_check(fpm_settling *s, double t, double ex, double ey, double ephi_r)
{
  const double e[3] = {fabs(ex), fabs(ey), fabs(ephi_r)};
  int was_outside = any_outside(s), changed = 0;
  for (int k = 0; k < 3; k++) {
    /* Exactly on the band a root is being reported: trust the events. */
    int out = e[k] > s->band * (1.0 + 1e-9);
    int in = e[k] < s->band * (1.0 - 1e-9);
    if ((out && !s->outside[k]) || (in && s->outside[k])) {
      s->outside[k] = out;
      changed = 1;
    }
  }
  if (changed) {
    s->resyncs++;
    if (was_outside && !any_outside(s)) s->t_entry = t;
  }
}

int fpm_settling_result(const fpm_settling *s, double *ts)
{
  if (any_outside(s)) return 0;
  *ts = s->t_entry;
  return 1;
}
