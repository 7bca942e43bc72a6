/* multipliers_sens.c — forward sensitivities and the analytic Jacobian of
 * the multiplier formulation.
 *
 * Differentiating M q̈ = f + Gᵀλ and G q̈ = γ (γ = −Ġq̇ − 2αGq̇ − α²Γ)
 * along (δq, δq̇, δp) gives the same saddle-point system for (δq̈, δλ):
 *
 *   M δq̈ − Gᵀ δλ = δf − δM q̈ + δGᵀ λ =: ρ,
 *   G δq̈         = δγ − δG q̈           =: c,
 *
 * solved with the primal's factors: δq̈ = M⁻¹ρ − M⁻¹Gᵀ S⁻¹ (G M⁻¹ρ − c).
 * The CVODES projection is a correction after each step, not part of f, so
 * sensitivity runs of this formulation rely on the Baumgarte terms instead.
 * The Jacobian ∂f/∂y is the same tangent along each unit vector with the
 * design constants fixed (CVodeSetJacFn; chains that do not move along a
 * column are skipped).
 */
#include <math.h>
#include <string.h>

#include <sunmatrix/sunmatrix_dense.h>

#include "dense.h"
#include "multipliers.h"

/* 1 if nothing of chain i moves along the direction: its coordinates and
 * rates, the platform's, and its inputs (the design constants fixed). */
static int chain_still(const fpm_model *m, const fpm_chain_state *ds, const double *dX,
                       const double *dXd, double dF, double dV)
{
  const int nc = 2 + m->r;
  if (dF != 0.0 || dV != 0.0) return 0;
  for (int k = 0; k < 3; k++)
    if (dX[k] != 0.0 || dXd[k] != 0.0) return 0;
  for (int k = 0; k < nc; k++)
    if (ds->u[k] != 0.0 || ds->ud[k] != 0.0) return 0;
  return 1;
}

/* Chain i's rows of ρ = δf − δM q̈ + δGᵀλ (its coordinates, and its part of
 * the platform rows) and of c = δγ − δG q̈. */
static void chain_rows(const fpm_model *m, int i, const double *y, const fpm_mult_work *mw,
                       const double *s, const fpm_chain_state *ds, double dF, double dV,
                       const fpm_model_dot *md, double *rho, double c[2])
{
  const int n = m->n, nc = 2 + m->r;
  const double *qd = y + n, *dq = s, *dqd = s + n, *acc = mw->acc;
  const double alpha = mw->alpha;
  const fpm_chain_terms *ct = &mw->sc.ct[i];
  const double *lam = mw->lambda + 2 * i;
  fpm_chain_dterms dt;
  fpm_chain_tangent(m, i, &mw->sc.s[i], ct, ds, dq + 6, qd + 6, dqd + 6, mw->u.V[i], dF, dV, md,
                    &dt);
  for (int a = 0; a < nc; a++) {
    double sum = dt.df[a] + dt.dGu[a] * lam[0] + dt.dGu[nc + a] * lam[1];
    for (int b = 0; b < nc; b++)
      sum -= dt.dM[a * nc + b] * acc[fpm_chain_col(m, i, b)];
    rho[fpm_chain_col(m, i, a)] = sum;
  }
  for (int k = 0; k < 3; k++)
    rho[6 + k] += dt.dGX[k] * lam[0] + dt.dGX[3 + k] * lam[1];
  for (int a = 0; a < 2; a++) {
    /* δγ − δG q̈, with δΓ = dt.dgam and δ(G q̇) = δG q̇ + G δq̇ */
    double dGqd = 0.0, Gdqd = 0.0, dGacc = 0.0;
    for (int k = 0; k < nc; k++) {
      int col = fpm_chain_col(m, i, k);
      dGqd += dt.dGu[a * nc + k] * qd[col];
      Gdqd += ct->Gu[a * nc + k] * dqd[col];
      dGacc += dt.dGu[a * nc + k] * acc[col];
    }
    for (int k = 0; k < 3; k++) {
      dGqd += dt.dGX[a * 3 + k] * qd[6 + k];
      Gdqd += ct->GX[a * 3 + k] * dqd[6 + k];
      dGacc += dt.dGX[a * 3 + k] * acc[6 + k];
    }
    c[a] = -dt.dbias[a] - 2.0 * alpha * (dGqd + Gdqd) - alpha * alpha * dt.dgam[a] - dGacc;
  }
}

void fpm_multipliers_tangent(const fpm_model *m, const double *y, const fpm_mult_work *mw,
                             const double *s, const fpm_model_dot *md, double *sdot,
                             double *dlambda)
{
  static const fpm_model_dot fixed;
  const int n = m->n, nc = 2 + m->r;
  const double *q = y, *qd = y + n, *dq = s, *dqd = s + n, *acc = mw->acc;
  const fpm_model_dot *mdv = md ? md : &fixed;
  const fpm_schur *w = &mw->sc;
  double rho[FPM_NQ_MAX], c[6];
  fpm_inputs_dot du;
  fpm_servo_tangent(m, mw->rho_d, mw->rhod_d, &mw->u, q, qd, y + 2 * n, dq, dqd, s + 2 * n, mdv,
                    &du, sdot + 2 * n);

  /* Platform rows: δf = 0, δM = diag(δm_p, δm_p, δI_p). */
  rho[6] = -mdv->mp * acc[6];
  rho[7] = -mdv->mp * acc[7];
  rho[8] = -mdv->Ip * acc[8];
  for (int i = 0; i < 3; i++) {
    fpm_chain_state ds;
    fpm_chain_gather(m, i, dq, dqd, &ds);
    double dF = m->sv.friction ? du.F[i] + du.F_rail[i] : du.F[i];
    if (!md && chain_still(m, &ds, dq + 6, dqd + 6, dF, du.V[i])) {
      for (int a = 0; a < nc; a++)
        rho[fpm_chain_col(m, i, a)] = 0.0;
      c[2 * i] = c[2 * i + 1] = 0.0;
      continue;
    }
    chain_rows(m, i, y, mw, s, &ds, dF, du.V[i], mdv, rho, c + 2 * i);
  }
  /* M⁻¹ ρ, then the constraint correction with G M⁻¹ ρ − c. */
  double *v = sdot + n, gm[6];
  for (int i = 0; i < 3; i++) {
    double zc[FPM_NC_MAX];
    for (int k = 0; k < nc; k++)
      zc[k] = rho[fpm_chain_col(m, i, k)];
    fpm_chol_solve(nc, w->L[i], zc);
    for (int k = 0; k < nc; k++)
      v[fpm_chain_col(m, i, k)] = zc[k];
  }
  for (int k = 0; k < 3; k++)
    v[6 + k] = rho[6 + k] * w->mp_inv[k];
  fpm_schur_apply_G(m, w, v, gm);
  for (int k = 0; k < 6; k++)
    gm[k] -= c[k];
  if (dlambda) {
    /* δλ = S⁻¹ (c − G M⁻¹ρ) */
    for (int k = 0; k < 6; k++)
      dlambda[k] = -gm[k];
    fpm_chol_solve(6, w->S, dlambda);
  }
  fpm_schur_correct(m, w, gm, v);
  memcpy(sdot, dqd, sizeof(double) * n);
}

int fpm_multipliers_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud,
                        N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
  fpm_rhs_ctx *ctx = ud;
  const double *yv = N_VGetArrayPointer(y);
  double s[FPM_NY_MAX] = {0};
  fpm_error e;
  (void)fy;
  (void)tmp1;
  (void)tmp2;
  (void)tmp3;
  if (fpm_multipliers_at(ctx, t, yv, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  for (int j = 0; j < ctx->ny; j++) {
    s[j] = 1.0;
    fpm_multipliers_tangent(ctx->m, yv, ctx->work, s, NULL, SUNDenseMatrix_Column(J, j), NULL);
    s[j] = 0.0;
  }
  return 0;
}

int fpm_multipliers_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                             N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2)
{
  fpm_rhs_ctx *ctx = ud;
  const double *yv = N_VGetArrayPointer(y);
  fpm_error e;
  (void)ydot;
  (void)tmp1;
  (void)tmp2;
  if (fpm_multipliers_at(ctx, t, yv, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  for (int k = 0; k < Ns; k++)
    fpm_multipliers_tangent(ctx->m, yv, ctx->work, N_VGetArrayPointer(yS[k]), &ctx->md[k],
                            N_VGetArrayPointer(ySdot[k]), NULL);
  return 0;
}

/* ---- the ops table's entries ---------------------------------------------- */

void fpm_multipliers_sens_prepare(fpm_rhs_ctx *ctx, void *cvode_mem)
{
  /* The projection corrects the state only, not its sensitivities: use
   * the Baumgarte terms, which are part of the right-hand side. */
  CVodeSetProjFrequency(cvode_mem, 0);
  ((fpm_mult_work *)ctx->work)->alpha = fmax(ctx->m->p.baumgarte, FPM_SENS_BAUMGARTE);
}

void fpm_multipliers_sens_sample(const fpm_model *m, const double *y, const void *work,
                                 const double *sk, const fpm_model_dot *md, double *dq, double *dqd,
                                 double *dlambda)
{
  double sdot[FPM_NY_MAX];
  memcpy(dq, sk, sizeof(double) * m->n);
  memcpy(dqd, sk + m->n, sizeof(double) * m->n);
  fpm_multipliers_tangent(m, y, work, sk, md, sdot, dlambda);
}
