/* embedded_sens.c — forward sensitivities of the embedded formulation.
 *
 * CVODES integrates ṡ_k = ∂f/∂y s_k + ∂f/∂p_k for each design parameter
 * p_k.  Here that right-hand side is the exact tangent of
 * fpm_embedded_primal along (s_k, p_k): the kinematic tangents give
 * (δρ, δβ, δρ̇, δβ̇), the chain tangents δM, δf, δG, δĠq̇, and then
 *
 *   δT = D⁻¹ ([−δG_X | −δn] − δD T),  δζ = D⁻¹ (−δĠq̇ − δD ζ),
 *   δM_r = Σ δTᵀ M T + Tᵀ δM T + Tᵀ M δT,  δf_r = Σ δTᵀ g + Tᵀ (δf − δM ζ − M δζ),
 *   δz̈ = M_r⁻¹ (δf_r − δM_r z̈).
 *
 * The primal intermediates come from the right-hand side just evaluated
 * at the same (t, y) (fpm_rhs_ctx cache), or are recomputed.
 */
#include <string.h>

#include "dense.h"
#include "embedded.h"

void fpm_embedded_state_tangent(const fpm_model *m, const fpm_embedded_work *w,
                               const double *dz, const double *dzd, double *dq, double *dqd)
{
  const int r = m->r, nz = 3 + 3 * r;
  memcpy(dq + 6, dz, sizeof(double) * nz);
  memcpy(dqd + 6, dzd, sizeof(double) * nz);
  for (int i = 0; i < 3; i++) {
    double dw = 0.0, dwd = 0.0, drho, dbeta, drates[2];
    for (int j = 0; j < r; j++) {
      dw += dz[3 + i * r + j];
      dwd += dzd[3 + i * r + j];
    }
    fpm_chain_ik_tangent(m, i, w->q + 6, w->ct[i].g.w, w->q[FPM_Q_BETA(i)], dz, dw, &drho,
                         &dbeta);
    fpm_chain_rates_tangent(m, i, &w->ct[i].g, w->qd[FPM_Q_BETA(i)], w->qd + 6, dz, dzd, dbeta,
                            dw, dwd, drates);
    dq[FPM_Q_RHO(i)] = drho;
    dq[FPM_Q_BETA(i)] = dbeta;
    dqd[FPM_Q_RHO(i)] = drates[0];
    dqd[FPM_Q_BETA(i)] = drates[1];
  }
}

/* δT and δζ of chain i (dependent rows only; the η rows of T are fixed). */
static void transform_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                              const fpm_chain_dterms *dt, double *dT, double dzeta[2])
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const double *T = w->T[i];
  const fpm_chain_geom *g = &w->ct[i].g;
  double dg0 = dt->dGu[1], dg1 = dt->dGu[nc + 1];   /* δ of D's second column */
  double v[2], out[2];
  memset(dT, 0, sizeof(double) * nc * nl);
  for (int c = 0; c < nl; c++) {
    double tb = T[nl + c];
    if (c < 3) {
      v[0] = -dt->dGX[c];
      v[1] = -dt->dGX[3 + c];
    } else {
      v[0] = -dt->dGu[2];   /* δn = δ(∂Γ/∂η_j) */
      v[1] = -dt->dGu[nc + 2];
    }
    v[0] -= dg0 * tb;
    v[1] -= dg1 * tb;
    fpm_chain_solve_dependent_g(m, i, g, v, out);
    dT[c] = out[0];
    dT[nl + c] = out[1];
  }
  v[0] = -dt->dbias[0] - dg0 * w->zeta[i][1];
  v[1] = -dt->dbias[1] - dg1 * w->zeta[i][1];
  fpm_chain_solve_dependent_g(m, i, g, v, dzeta);
}

/* Add chain i's δ(Tᵀ M T) and δ(Tᵀ g) to dMr, dfr. */
static void reduce_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                           const fpm_chain_dterms *dt, const double *dT, const double dzeta[2],
                           double *dMr, double *dfr)
{
  const int r = m->r, nc = 2 + r, nl = 3 + r, nz = 3 + 3 * r;
  const double *T = w->T[i], *M = w->ct[i].M, *zeta = w->zeta[i];
  double MT[FPM_NC_MAX * FPM_NL_MAX], MdT[FPM_NC_MAX * FPM_NL_MAX], dMT[FPM_NC_MAX * FPM_NL_MAX];
  double dg[FPM_NC_MAX];
  for (int a = 0; a < nc; a++) {
    /* δg = δf − δM ζ − M δζ  (ζ has ρ, β rows only) */
    dg[a] = dt->df[a] - dt->dM[a * nc] * zeta[0] - dt->dM[a * nc + 1] * zeta[1] -
            M[a * nc] * dzeta[0] - M[a * nc + 1] * dzeta[1];
    for (int c = 0; c < nl; c++) {
      double s1 = 0.0, s2 = 0.0, s3 = 0.0;
      for (int b = 0; b < nc; b++) {
        s1 += M[a * nc + b] * T[b * nl + c];
        s2 += M[a * nc + b] * dT[b * nl + c];
        s3 += dt->dM[a * nc + b] * T[b * nl + c];
      }
      MT[a * nl + c] = s1;
      MdT[a * nl + c] = s2;
      dMT[a * nl + c] = s3;
    }
  }
  for (int c = 0; c < nl; c++) {
    int ic = fpm_embedded_index(r, i, c);
    double fs = 0.0;
    for (int a = 0; a < nc; a++)
      fs += dT[a * nl + c] * w->g[i][a] + T[a * nl + c] * dg[a];
    dfr[ic] += fs;
    for (int d = 0; d < nl; d++) {
      double sum = 0.0;
      for (int a = 0; a < nc; a++)
        sum += dT[a * nl + c] * MT[a * nl + d] + T[a * nl + c] * (dMT[a * nl + d] + MdT[a * nl + d]);
      dMr[ic * nz + fpm_embedded_index(r, i, d)] += sum;
    }
  }
}

/* δλ of chain i: with δü = δT z̈ + T δz̈ + δζ and Dᵀλ = (M ü − f)_{ρ,β},
 * Dᵀ δλ = (δM ü + M δü − δf)_{ρ,β} − δDᵀ λ, δD = [0, δg]. */
static void multiplier_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                               const fpm_chain_dterms *dt, const double *dT,
                               const double dzeta[2], const double *dzdd, double dlam[2])
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const double *T = w->T[i], *M = w->ct[i].M, *udd = w->udd[i], *lam = w->lambda + 2 * i;
  double dudd[FPM_NC_MAX], rr[2];
  for (int a = 0; a < 2; a++) {
    double s = dzeta[a];
    for (int c = 0; c < nl; c++) {
      int ic = fpm_embedded_index(r, i, c);
      s += dT[a * nl + c] * w->zdd[ic] + T[a * nl + c] * dzdd[ic];
    }
    dudd[a] = s;
  }
  for (int j = 0; j < r; j++)
    dudd[2 + j] = dzdd[3 + i * r + j];
  for (int a = 0; a < 2; a++) {
    double s = -dt->df[a];
    for (int b = 0; b < nc; b++)
      s += dt->dM[a * nc + b] * udd[b] + M[a * nc + b] * dudd[b];
    rr[a] = s;
  }
  rr[1] -= dt->dGu[1] * lam[0] + dt->dGu[nc + 1] * lam[1];
  fpm_chain_solve_dependent_transposed(m, i, &w->ct[i].g, rr, dlam);
}

void fpm_embedded_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *s,
                          const fpm_model_dot *md, double *sdot, double *dq, double *dqd,
                          double *dlambda)
{
  const int r = m->r, nz = 3 + 3 * r;
  const double *dz = s, *dzd = s + nz;
  double dMr[FPM_NZ_MAX * FPM_NZ_MAX], dfr[FPM_NZ_MAX];
  fpm_chain_dterms dts[3];
  double dTs[3][FPM_NC_MAX * FPM_NL_MAX], dzetas[3][2];
  fpm_inputs_dot du;
  fpm_embedded_state_tangent(m, w, dz, dzd, dq, dqd);
  fpm_servo_tangent(m, w->rho_d, w->rhod_d, &w->u, w->q, w->qd, w->x, dq, dqd, s + 2 * nz, md,
                    &du, sdot + 2 * nz);

  memset(dMr, 0, sizeof(double) * nz * nz);
  memset(dfr, 0, sizeof(double) * nz);
  dMr[0] = dMr[nz + 1] = md->mp;
  dMr[2 * nz + 2] = md->Ip;
  for (int i = 0; i < 3; i++) {
    fpm_chain_state ds;
    fpm_chain_gather(m, i, dq, dqd, &ds);
    double dF = m->sv.friction ? du.F[i] + du.F_rail[i] : du.F[i];
    fpm_chain_tangent(m, i, &w->s[i], &w->ct[i], &ds, dz, w->qd + 6, dzd, w->u.V[i], dF,
                      du.V[i], md, &dts[i]);
    transform_tangent(m, i, w, &dts[i], dTs[i], dzetas[i]);
    reduce_tangent(m, i, w, &dts[i], dTs[i], dzetas[i], dMr, dfr);
  }
  /* δz̈ = M_r⁻¹ (δf_r − δM_r z̈) */
  for (int a = 0; a < nz; a++) {
    double sum = 0.0;
    for (int b = 0; b < nz; b++)
      sum += dMr[a * nz + b] * w->zdd[b];
    dfr[a] -= sum;
  }
  fpm_chol_solve(nz, w->L, dfr);
  memcpy(sdot, dzd, sizeof(double) * nz);
  memcpy(sdot + nz, dfr, sizeof(double) * nz);
  if (dlambda)
    for (int i = 0; i < 3; i++)
      multiplier_tangent(m, i, w, &dts[i], dTs[i], dzetas[i], dfr, dlambda + 2 * i);
}

int fpm_embedded_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                          N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2)
{
  fpm_rhs_ctx *ctx = ud;
  const fpm_model *m = ctx->m;
  fpm_embedded_work *w = ctx->work;
  const double *yv = N_VGetArrayPointer(y);
  double dq[FPM_NQ_MAX], dqd[FPM_NQ_MAX];
  (void)ydot;
  (void)tmp1;
  (void)tmp2;
  if (!fpm_rhs_cache_hit(ctx, t, yv)) {
    fpm_error e;
    w->hold = ctx->hold;
    if (fpm_embedded_primal(m, t, yv, w, &e) != FPM_OK)
      return fpm_rhs_fail(ctx, t, &e);
    fpm_rhs_cache_set(ctx, t, yv);
  }
  for (int k = 0; k < Ns; k++)
    fpm_embedded_tangent(m, w, N_VGetArrayPointer(yS[k]), &ctx->md[k],
                         N_VGetArrayPointer(ySdot[k]), dq, dqd, NULL);
  return 0;
}

/* ---- the ops table's entries ---------------------------------------------- */

fpm_status fpm_embedded_sens_state(const fpm_model *m, const double *y, void *kin, int kin_fresh,
                                   const double *sk, double *dq, double *dqd, fpm_error *e)
{
  fpm_embedded_work *w = kin;
  if (kin_fresh) {
    /* The kinematics alone (Eq. 7, the velocity constraint). */
    fpm_status st = fpm_embedded_kinematics(m, y, w, e);
    if (st != FPM_OK)
      return st;
  }
  fpm_embedded_state_tangent(m, w, sk, sk + 3 + 3 * m->r, dq, dqd);
  return FPM_OK;
}

void fpm_embedded_sens_sample(const fpm_model *m, const double *y, const void *work,
                              const double *sk, const fpm_model_dot *md, double *dq, double *dqd,
                              double *dlambda)
{
  double sdot[FPM_NY_MAX];
  (void)y;
  fpm_embedded_tangent(m, work, sk, md, sdot, dq, dqd, dlambda);
}
