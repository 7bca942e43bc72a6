/* sens_impl.h — internal: the sensitivity right-hand sides of the two
 * formulations (CVSensRhsFn, all parameters at once) and their tangents. */
#ifndef FPM_SENS_IMPL_H
#define FPM_SENS_IMPL_H

#include "sens/design.h"
#include "sim/embedded.h"
#include "sim/multipliers.h"
#include "sim/sim_impl.h"

/* Tangent of the embedded right-hand side at the primal w along the state
 * direction s and constants md: writes ṡ, the full δq, δq̇ and, when
 * dlambda != NULL, the change of the constraint forces δλ (6). */
void fpm_embedded_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *s,
                          const fpm_model_dot *md, double *sdot, double *dq, double *dqd,
                          double *dlambda);

/* δ(q, q̇) of the full coordinates along the independent direction
 * (δz, δż), from the primal w (Eq. 7 and the velocity constraint). */
void fpm_embedded_state_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *dz,
                                const double *dzd, double *dq, double *dqd);

int fpm_embedded_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                          N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2);

/* Tangent of the multiplier right-hand side at (y, primal mw) along s, md. */
void fpm_multipliers_tangent(const fpm_model *m, const double *y, const fpm_mult_work *mw,
                             const double *s, const fpm_model_dot *md, double *sdot,
                             double *dlambda);

int fpm_multipliers_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                             N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2);

#endif
