/* flexpm/gradcheck.h — analytic metric gradients against central finite
 * differences (like OpenMDAO's check_totals).
 *
 * The analytic side is one run with forward sensitivities.  The finite
 * differences re-run the plain simulation at p ± h, p ± 2h, p ± 3h for the
 * central stencils of order 2, 4 or 6, h = step · |p| (or at p ± k h for a
 * least-squares fit, see points below).  Higher order lets
 * h be larger, which keeps the integration noise (∝ rtol/h) small.  Both use the tolerances of the
 * given params, unless fd_rtol is set: finite differences need tight ones
 * (the integration error of each run divides by h), and the analytic
 * gradients do not; fd_rtol > 0 runs the finite differences alone at
 * rtol = fd_rtol, atol = fd_atol (or fd_rtol times the params' atol/rtol
 * when fd_atol is 0).
 */
#ifndef FLEXPM_GRADCHECK_H
#define FLEXPM_GRADCHECK_H

#include "flexpm/params.h"
#include "flexpm/metrics.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double step;             /* relative step h/|p| (default 1e-3) */
  int order;               /* 2, 4 or 6 (default 6) */
  double tol;              /* pass threshold of the relative error (default 1e-4) */
  double fd_rtol, fd_atol; /* tolerances of the finite-difference runs (0: the params') */
  /* Least squares instead of a stencil (points > 0): runs at p ± k h,
   * k = 1 … points, and the slope of the odd polynomial of the given odd
   * degree fitted to the half differences (f(p + kh) − f(p − kh))/2.  With
   * degree = 2 points − 1 that is the stencil of order 2 points; more
   * points than coefficients average the integration noise out, over a
   * span (points · h) whose truncation the degree keeps small. */
  int points, degree;
} fpm_gradcheck_opts;

void fpm_gradcheck_opts_default(fpm_gradcheck_opts *o);

typedef struct {
  double analytic, fd, step; /* step: absolute h */
  double abs_err, rel_err;   /* rel_err = |a − fd| / max(|a|, |fd|, floor) */
  double floor;              /* 1e-8 · |f| / |p|: gradients below are "zero" */
  int checked;               /* 0 when the metric is not differentiable there */
  int pass;
  char note[256];
} fpm_gradcheck_entry;

typedef struct {
  int np, nm;
  int params[FPM_NDESIGN];
  int metrics[FPM_NMETRICS];
  double values[FPM_NMETRICS];
  int defined[FPM_NMETRICS]; /* 0: the metric has no value (e.g. never settled) */
  fpm_gradcheck_entry e[FPM_NMETRICS][FPM_NDESIGN];
  int failures; /* entries checked and not passing */
  double worst_rel;
} fpm_gradcheck_result;

/* Check the metrics[nm] against the design parameters params[np] at p. */
fpm_status fpm_gradcheck(const fpm_params *p, const int *params, int np, const int *metrics, int nm,
                         const fpm_gradcheck_opts *o, fpm_gradcheck_result *res, fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
