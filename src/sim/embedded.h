/* embedded.h — internal: the primal intermediates of the embedded
 * formulation (embedded.c), kept so that its tangents and sensitivity
 * right-hand side (embedded_sens.c) can differentiate them without
 * recomputing. */
#ifndef FPM_EMBEDDED_H
#define FPM_EMBEDDED_H

#include "sim_impl.h"

#define FPM_NZ_MAX (3 + 3 * FPM_MAX_MODES)
#define FPM_NL_MAX (3 + FPM_MAX_MODES) /* chain-local independent coordinates */

typedef struct {
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX]; /* full coordinates and rates */
  fpm_chain_trig tr[3];                 /* trigonometry of each chain's pose */
  double rho_d[3], rhod_d[3];           /* slider references */
  fpm_reference *ref;                   /* their cache: the run's, or NULL: own */
  fpm_reference own;
  fpm_inputs u;
  fpm_chain_state s[3];
  fpm_chain_terms ct[3];
  double T[3][FPM_NC_MAX * FPM_NL_MAX]; /* velocity transformation per chain */
  double zeta[3][2];                    /* acceleration offset (ρ̈, β̈ rows) */
  double g[3][FPM_NC_MAX];              /* f − M ζ */
  double L[FPM_NZ_MAX * FPM_NZ_MAX];    /* Cholesky factor of Tᵀ M T */
  double zdd[FPM_NZ_MAX];               /* z̈ */
  double udd[3][FPM_NC_MAX];            /* ü of each chain */
  double res[3][2];                     /* (M ü − f)_{ρ,β} = Dᵀλ of each chain */
  double lambda[6];                     /* constraint forces on the link tips, Eq. (18) */
  int multipliers;                      /* udd, res and lambda are those of this primal */
  /* the controller (docs/servo.md) */
  const double *hold;                       /* sampled commands, NULL: continuous */
  const fpm_clamps *lock;                   /* the clamps' pattern, NULL: from the values */
  double x[FPM_NXS_MAX], xdot[FPM_NXS_MAX]; /* controller states and their rates */
} fpm_embedded_work;

/* Evaluate the right-hand side at (t, y) and keep every intermediate
 * (the held commands of a sampled controller come from w->hold), the
 * chains' accelerations and the constraint forces with them. */
fpm_status fpm_embedded_primal(const fpm_model *m, double t, const double *y, fpm_embedded_work *w,
                               fpm_error *e);

/* The primal at (t, y) in ctx->work, with the chains' accelerations and
 * the constraint forces: kept from the last evaluation at the same (t, y),
 * or evaluated (fpm_rhs_ctx cache).  (The right-hand side itself needs
 * neither and leaves them for the first caller that does.) */
fpm_status fpm_embedded_at(fpm_rhs_ctx *ctx, double t, const double *y, fpm_error *e);

/* ---- tangents (embedded_sens.c) ---- */

/* Tangent of the embedded right-hand side at the primal w along the state
 * direction s and constants md: writes ṡ, the full δq, δq̇ and, when
 * dlambda != NULL, the change of the constraint forces δλ (6).  With
 * md == NULL the design constants are fixed (the Jacobian's columns), and
 * without dlambda the chains that do not move are then skipped. */
void fpm_embedded_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *s,
                          const fpm_model_dot *md, double *sdot, double *dq, double *dqd,
                          double *dlambda);

/* CVLsJacFn: the analytic Jacobian ∂f/∂y, column by column from the
 * tangent; its first rows are [0 I 0] exactly (newton.h). */
int fpm_embedded_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector tmp1,
                     N_Vector tmp2, N_Vector tmp3);

int fpm_embedded_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                          N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2);

/* The ops table's sensitivity entries (sim_impl.h). */
void fpm_embedded_sens_sample(const fpm_model *m, const double *y, const void *work,
                              const double *sk, const fpm_model_dot *md, double *dq, double *dqd,
                              double *dlambda);

/* Scatter index of chain-local independent coordinate c (X_p, then η_i). */
static inline int fpm_embedded_index(int r, int i, int c)
{
  return c < 3 ? c : 3 + i * r + (c - 3);
}

#endif
