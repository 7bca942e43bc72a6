/* multipliers.h — internal: the block Schur complement and the primal
 * intermediates of the multiplier formulation (multipliers.c), shared
 * with its tangents and sensitivity right-hand side (multipliers_sens.c). */
#ifndef FPM_MULTIPLIERS_H
#define FPM_MULTIPLIERS_H

#include "sim_impl.h"

/* Factored mass blocks and Schur complement S = G M⁻¹ Gᵀ at one q. */
typedef struct {
  fpm_chain_state s[3];
  fpm_chain_terms ct[3];
  double L[3][FPM_NC_MAX * FPM_NC_MAX]; /* Cholesky factors of the chain blocks */
  double Y[3][FPM_NC_MAX * 2];          /* M_i⁻¹ G_uᵀ, column-major (2 columns) */
  double mp_inv[3];
  double S[36]; /* Cholesky factor of G M⁻¹ Gᵀ */
} fpm_schur;

typedef struct {
  double alpha;               /* Baumgarte rate in use [1/s] */
  double rho_d[3], rhod_d[3]; /* slider references */
  fpm_reference *ref;         /* their cache: the run's, or NULL: own */
  fpm_reference own;
  fpm_inputs u;
  fpm_schur sc;
  double lambda[6];       /* multipliers of Eq. (18) */
  double acc[FPM_NQ_MAX]; /* q̈ */
  /* the controller (docs/servo.md) */
  const double *hold;       /* sampled commands, NULL: continuous */
  const fpm_clamps *lock;   /* the clamps' pattern, NULL: from the values */
  double xdot[FPM_NXS_MAX]; /* rates of the controller states (y + 2n) */
} fpm_mult_work;

/* v ← v − M⁻¹ Gᵀ S⁻¹ c for v in q layout. */
void fpm_schur_correct(const fpm_model *m, const fpm_schur *w, const double c[6], double *v);
/* c = G v for v in q layout. */
void fpm_schur_apply_G(const fpm_model *m, const fpm_schur *w, const double *v, double c[6]);

/* Right-hand side at (t, y), keeping every intermediate. */
fpm_status fpm_multipliers_primal(const fpm_model *m, double t, const double *y, fpm_mult_work *mw,
                                  fpm_error *e);

/* The primal at (t, y) in ctx->work: kept from the last evaluation at the
 * same (t, y), or evaluated (fpm_rhs_ctx cache). */
fpm_status fpm_multipliers_at(fpm_rhs_ctx *ctx, double t, const double *y, fpm_error *e);

/* ---- tangents (multipliers_sens.c) ---- */

/* Tangent of the multiplier right-hand side at (y, primal mw) along s, md;
 * with md == NULL the design constants are fixed (the Jacobian's columns)
 * and the chains that do not move are skipped. */
void fpm_multipliers_tangent(const fpm_model *m, const double *y, const fpm_mult_work *mw,
                             const double *s, const fpm_model_dot *md, double *sdot,
                             double *dlambda);

/* CVLsJacFn: the analytic Jacobian ∂f/∂y, column by column from the
 * tangent; its first rows are [0 I 0] exactly (newton.h). */
int fpm_multipliers_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                        N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);

int fpm_multipliers_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                             N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2);

/* The ops table's sensitivity entries (sim_impl.h). */
void fpm_multipliers_sens_prepare(fpm_rhs_ctx *ctx, void *cvode_mem);
void fpm_multipliers_sens_sample(const fpm_model *m, const double *y, const void *work,
                                 const double *sk, const fpm_model_dot *md, double *dq, double *dqd,
                                 double *dlambda);

#endif
