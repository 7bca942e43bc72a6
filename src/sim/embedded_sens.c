/* embedded_sens.c — forward sensitivities and the analytic Jacobian of the
 * embedded formulation.
 *
 * CVODES integrates ṡ_k = ∂f/∂y s_k + ∂f/∂p_k for each design parameter
 * p_k.  Here that right-hand side is the exact tangent of
 * fpm_embedded_primal along (s_k, p_k): the kinematic tangents give
 * (δρ, δβ, δρ̇, δβ̇), the chain tangents δM, δf, δG, δĠq̇, and then, with
 * T = [U; 0 I] per chain (embedded.c),
 *
 *   δU = D⁻¹ ([−δG_X | −δn] − δD U),  δζ = D⁻¹ (−δĠq̇ − δD ζ),
 *   M_r δz̈ = Σ_i δUᵀ (f − M ü)_{ρβ} + Tᵀ [δf − δM ü − M_{:,ρβ} (δζ + δU z̈)],
 *
 * the differential of M_r z̈ = f_r chain by chain, without forming δM_r.
 * The Jacobian ∂f/∂y is the same tangent along each unit vector with the
 * design constants fixed (CVodeSetJacFn; chains that do not move along a
 * column are skipped).  The primal intermediates come from the right-hand
 * side just evaluated at the same (t, y) (fpm_rhs_ctx cache), or are
 * recomputed.
 */
#include <string.h>

#include <sunmatrix/sunmatrix_dense.h>

#include "dense.h"
#include "embedded.h"

/* δ(q, q̇) of the full coordinates along the independent direction
 * (δz, δż), from the primal w (Eq. 7 and the velocity constraint). */
static void state_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *dz,
                          const double *dzd, double *dq, double *dqd)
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
    fpm_chain_ik_tangent(m, i, &w->ct[i].g, dz, dw, &drho, &dbeta);
    fpm_chain_rates_tangent(m, i, &w->ct[i].g, w->qd[FPM_Q_BETA(i)], w->qd + 6, dz, dzd, dbeta, dw,
                            dwd, drates);
    dq[FPM_Q_RHO(i)] = drho;
    dq[FPM_Q_BETA(i)] = dbeta;
    dqd[FPM_Q_RHO(i)] = drates[0];
    dqd[FPM_Q_BETA(i)] = drates[1];
  }
}

/* δU and δζ of chain i: the ρ, β rows of δT (its η rows are fixed) and δζ,
 * from D δ(U, ζ) = −[δG_X, δn] − δD (U, ζ), δD = [0, δg].  The η columns of
 * T are equal (∂Γ/∂η_j = n for every j), and so are theirs. */
static void transform_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                              const fpm_chain_dterms *dt, double *dU, double dzeta[2])
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const double *U1 = w->T[i] + nl;
  const fpm_chain_geom *g = &w->ct[i].g;
  double dg0 = dt->dGu[1], dg1 = dt->dGu[nc + 1]; /* δ of D's second column */
  double v[2], out[2];
  for (int c = 0; c < nl && c < 4; c++) {
    if (c < 3) {
      v[0] = -dt->dGX[c];
      v[1] = -dt->dGX[3 + c];
    } else {
      v[0] = -dt->dGu[2]; /* δn = δ(∂Γ/∂η_j) */
      v[1] = -dt->dGu[nc + 2];
    }
    v[0] -= dg0 * U1[c];
    v[1] -= dg1 * U1[c];
    fpm_chain_solve_dependent_g(m, i, g, v, out);
    dU[c] = out[0];
    dU[nl + c] = out[1];
  }
  for (int c = 4; c < nl; c++) {
    dU[c] = dU[3];
    dU[nl + c] = dU[nl + 3];
  }
  v[0] = -dt->dbias[0] - dg0 * w->zeta[i][1];
  v[1] = -dt->dbias[1] - dg1 * w->zeta[i][1];
  fpm_chain_solve_dependent_g(m, i, g, v, dzeta);
}

/* Add chain i's part of δf_r − δM_r z̈, the right-hand side of M_r δz̈.
 * With M_r z̈ = f_r per chain, Tᵀ (M ü − f) = 0, that part is
 *   δUᵀ (f − M ü)_{ρβ} + Tᵀ [δf − δM ü − M_{:,ρβ} a],   a = δζ + δU z̈_i,
 * a being the part of δü_{ρβ} = a + U δz̈_i that does not wait for δz̈. */
static void reduce_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                           const fpm_chain_dterms *dt, const double *dU, const double dzeta[2],
                           double a[2], double *rhs)
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const double *U0 = w->T[i], *U1 = U0 + nl, *M = w->ct[i].M, *udd = w->udd[i];
  const double *res = w->res[i];
  double y[FPM_NC_MAX];
  a[0] = dzeta[0];
  a[1] = dzeta[1];
  for (int c = 0; c < nl; c++) {
    double zc = w->zdd[fpm_embedded_index(r, i, c)];
    a[0] += dU[c] * zc;
    a[1] += dU[nl + c] * zc;
  }
  for (int b = 0; b < nc; b++) {
    double s = dt->df[b] - M[b * nc] * a[0] - M[b * nc + 1] * a[1];
    for (int e = 0; e < nc; e++)
      s -= dt->dM[b * nc + e] * udd[e];
    y[b] = s;
  }
  for (int c = 0; c < nl; c++)
    rhs[fpm_embedded_index(r, i, c)] +=
      U0[c] * y[0] + U1[c] * y[1] + (c < 3 ? 0.0 : y[c - 1]) - dU[c] * res[0] - dU[nl + c] * res[1];
}

/* δλ of chain i: with δü = (a + U δz̈_i, δz̈_η) and Dᵀλ = (M ü − f)_{ρ,β},
 * Dᵀ δλ = (δM ü + M δü − δf)_{ρ,β} − δDᵀ λ, δD = [0, δg]. */
static void multiplier_tangent(const fpm_model *m, int i, const fpm_embedded_work *w,
                               const fpm_chain_dterms *dt, const double a[2], const double *dzdd,
                               double dlam[2])
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const double *T = w->T[i], *M = w->ct[i].M, *udd = w->udd[i], *lam = w->lambda + 2 * i;
  double dudd[FPM_NC_MAX], rr[2];
  for (int k = 0; k < 2; k++) {
    double s = a[k];
    for (int c = 0; c < nl; c++)
      s += T[k * nl + c] * dzdd[fpm_embedded_index(r, i, c)];
    dudd[k] = s;
  }
  for (int j = 0; j < r; j++)
    dudd[2 + j] = dzdd[3 + i * r + j];
  for (int k = 0; k < 2; k++) {
    double s = -dt->df[k];
    for (int b = 0; b < nc; b++)
      s += dt->dM[k * nc + b] * udd[b] + M[k * nc + b] * dudd[b];
    rr[k] = s;
  }
  rr[1] -= dt->dGu[1] * lam[0] + dt->dGu[nc + 1] * lam[1];
  fpm_chain_solve_dependent_transposed(m, i, &w->ct[i].g, rr, dlam);
}

/* 1 if nothing of chain i moves along the direction: its coordinates and
 * rates, the platform's, and its inputs (the design constants fixed). */
static int chain_still(const fpm_model *m, const fpm_chain_state *ds, const double *dz,
                       const double *dzd, double dF, double dV)
{
  const int nc = 2 + m->r;
  if (dF != 0.0 || dV != 0.0) return 0;
  for (int k = 0; k < 3; k++)
    if (dz[k] != 0.0 || dzd[k] != 0.0) return 0;
  for (int k = 0; k < nc; k++)
    if (ds->u[k] != 0.0 || ds->ud[k] != 0.0) return 0;
  return 1;
}

/* The tangent along (s, md) up to its reduced system: sdot's ż and
 * controller parts, and in rhs the right-hand side of M_r δz̈ = rhs; the
 * chain tangents into dts and a for the multipliers' tangent. */
static void reduced_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *s,
                            const fpm_model_dot *md, int forces, double *sdot, double *dq,
                            double *dqd, double *rhs, fpm_chain_dterms dts[3], double a[3][2])
{
  static const fpm_model_dot fixed;
  const int r = m->r, nz = 3 + 3 * r;
  const double *dz = s, *dzd = s + nz;
  const fpm_model_dot *mdv = md ? md : &fixed;
  fpm_inputs_dot du;
  state_tangent(m, w, dz, dzd, dq, dqd);
  fpm_servo_tangent(m, w->rho_d, w->rhod_d, &w->u, w->q, w->qd, w->x, dq, dqd, s + 2 * nz, mdv, &du,
                    sdot + 2 * nz);

  /* δM_r z̈ of the platform block, diag(δm_p, δm_p, δI_p) */
  memset(rhs, 0, sizeof(double) * nz);
  rhs[0] = -mdv->mp * w->zdd[0];
  rhs[1] = -mdv->mp * w->zdd[1];
  rhs[2] = -mdv->Ip * w->zdd[2];
  for (int i = 0; i < 3; i++) {
    fpm_chain_state ds;
    double dU[2 * FPM_NL_MAX], dzeta[2];
    fpm_chain_gather(m, i, dq, dqd, &ds);
    double dF = m->sv.friction ? du.F[i] + du.F_rail[i] : du.F[i];
    if (!md && !forces && chain_still(m, &ds, dz, dzd, dF, du.V[i])) continue;
    fpm_chain_tangent(m, i, &w->s[i], &w->ct[i], &ds, dz, w->qd + 6, dzd, w->u.V[i], dF, du.V[i],
                      mdv, &dts[i]);
    transform_tangent(m, i, w, &dts[i], dU, dzeta);
    reduce_tangent(m, i, w, &dts[i], dU, dzeta, a[i], rhs);
  }
  memcpy(sdot, dzd, sizeof(double) * nz);
}

void fpm_embedded_tangent(const fpm_model *m, const fpm_embedded_work *w, const double *s,
                          const fpm_model_dot *md, double *sdot, double *dq, double *dqd,
                          double *dlambda)
{
  const int nz = 3 + 3 * m->r;
  double rhs[FPM_NZ_MAX], a[3][2];
  fpm_chain_dterms dts[3];
  reduced_tangent(m, w, s, md, dlambda != NULL, sdot, dq, dqd, rhs, dts, a);
  fpm_chol_solve(nz, w->L, rhs); /* δz̈ */
  memcpy(sdot + nz, rhs, sizeof(double) * nz);
  if (dlambda)
    for (int i = 0; i < 3; i++)
      multiplier_tangent(m, i, w, &dts[i], a[i], rhs, dlambda + 2 * i);
}

/* fpm_embedded_tangent for n directions at once, without the multipliers:
 * their reduced systems solved together (fpm_chol_solve_multi, the same
 * bits), which is what the sensitivities and the Jacobian ask for. */
static void tangents(const fpm_model *m, const fpm_embedded_work *w, int n, const double *const *s,
                     const fpm_model_dot *md, double *const *sdot)
{
  enum { NB = FPM_NY_MAX };
  const int nz = 3 + 3 * m->r;
  double B[FPM_NZ_MAX * NB], rhs[FPM_NZ_MAX], a[3][2], dq[FPM_NQ_MAX], dqd[FPM_NQ_MAX];
  fpm_chain_dterms dts[3];
  for (int k0 = 0; k0 < n; k0 += NB) {
    const int nb = n - k0 < NB ? n - k0 : NB;
    for (int c = 0; c < nb; c++) {
      reduced_tangent(m, w, s[k0 + c], md ? &md[k0 + c] : NULL, 0, sdot[k0 + c], dq, dqd, rhs, dts,
                      a);
      for (int i = 0; i < nz; i++)
        B[i * nb + c] = rhs[i];
    }
    fpm_chol_solve_multi(nz, w->L, B, nb); /* δz̈ of each */
    for (int c = 0; c < nb; c++)
      for (int i = 0; i < nz; i++)
        sdot[k0 + c][nz + i] = B[i * nb + c];
  }
}

int fpm_embedded_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector tmp1,
                     N_Vector tmp2, N_Vector tmp3)
{
  fpm_rhs_ctx *ctx = ud;
  const double *yv = N_VGetArrayPointer(y);
  fpm_error e;
  (void)fy;
  (void)tmp1;
  (void)tmp2;
  (void)tmp3;
  if (fpm_embedded_at(ctx, t, yv, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  /* Unit vector j is unit + FPM_NY_MAX − j: zeros around a single 1. */
  static const double unit[2 * FPM_NY_MAX] = {[FPM_NY_MAX] = 1.0};
  const double *dirs[FPM_NY_MAX];
  double *cols[FPM_NY_MAX];
  for (int j = 0; j < ctx->ny; j++) {
    dirs[j] = unit + FPM_NY_MAX - j;
    cols[j] = SUNDenseMatrix_Column(J, j);
  }
  tangents(ctx->m, ctx->work, ctx->ny, dirs, NULL, cols);
  return 0;
}

int fpm_embedded_sens_rhs(int Ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector *yS,
                          N_Vector *ySdot, void *ud, N_Vector tmp1, N_Vector tmp2)
{
  fpm_rhs_ctx *ctx = ud;
  const double *yv = N_VGetArrayPointer(y);
  fpm_error e;
  (void)ydot;
  (void)tmp1;
  (void)tmp2;
  if (fpm_embedded_at(ctx, t, yv, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  const double *dirs[FPM_NDESIGN];
  double *out[FPM_NDESIGN];
  for (int k = 0; k < Ns; k++) {
    dirs[k] = N_VGetArrayPointer(yS[k]);
    out[k] = N_VGetArrayPointer(ySdot[k]);
  }
  tangents(ctx->m, ctx->work, Ns, dirs, ctx->md, out);
  return 0;
}

/* ---- the ops table's entries ---------------------------------------------- */

void fpm_embedded_sens_sample(const fpm_model *m, const double *y, const void *work,
                              const double *sk, const fpm_model_dot *md, double *dq, double *dqd,
                              double *dlambda)
{
  double sdot[FPM_NY_MAX];
  (void)y;
  fpm_embedded_tangent(m, work, sk, md, sdot, dq, dqd, dlambda);
}
