/* settling.h — settling time from the band crossings found by CVODES.
 *
 * The settling time is the earliest t after which |e_x|, |e_y| and R|e_φ|
 * all stay within the band until the horizon (docs/model.md §4).  The driver
 * asks CVODES for the roots of band² − e_k² and feeds every crossing here;
 * the settling time is then the time of the last entry into the band, found
 * to the integrator's root tolerance instead of rounded to output samples.
 */
#ifndef FPM_SETTLING_H
#define FPM_SETTLING_H

typedef struct {
  double band;
  int outside[3]; /* component k currently outside the band */
  double t_entry; /* last time all components became inside */
  int resyncs;    /* samples that contradicted the root events */
} fpm_settling;

void fpm_settling_init(fpm_settling *s, double band);

/* A root at t; dir[k] = +1 when band² − e_k² increases through zero (the
 * error enters the band), −1 when it leaves, 0 for no crossing. */
void fpm_settling_event(fpm_settling *s, double t, const int dir[3]);

/* At an output sample, check the tracked state against the actual errors
 * (a double crossing inside one step escapes root finding). */
void fpm_settling_check(fpm_settling *s, double t, double ex, double ey, double ephi_r);

/* 1 and *ts if the errors are inside the band at the end, else 0. */
int fpm_settling_result(const fpm_settling *s, double *ts);

#endif
