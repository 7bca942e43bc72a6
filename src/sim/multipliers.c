/* multipliers.c — the Lagrange-multiplier formulation, Eq. (18).
 *
 * State y = (q, q̇), all 9 + 3r coordinates.  The constraints are imposed at
 * acceleration level (index 1),
 *
 *   M q̈ = f + Gᵀλ,   G q̈ = −Ġq̇ − 2α G q̇ − α² Γ   (α: Baumgarte rate),
 *
 * solved through the Schur complement S = G M⁻¹ Gᵀ, which is cheap because
 * M is block diagonal (one block per chain plus the platform).  Drift is
 * removed by a CVODES projection after every step: (q, q̇) is moved, in the
 * metric of M, back onto Γ(q) = 0 and G q̇ = 0.
 */
#include <math.h>
#include <string.h>

#include "dense.h"
#include "multipliers.h"

/* The mechanical states (q, q̇); the controller states follow them. */
static int mult_nstate(const fpm_model *m)
{
  return 2 * m->n;
}

static fpm_status singular_report(const fpm_model *m, const fpm_schur *w, double t, fpm_error *e)
{
  /* Name the chain whose [a_i, ∂Γ/∂β_i] is closest to singular. */
  int worst = 0;
  double dmin = INFINITY;
  for (int i = 0; i < 3; i++) {
    double v[2] = {0, 0}, out[2];
    double d = fabs(fpm_chain_solve_dependent(m, i, w->s[i].u[1], w->ct[i].w, v, out));
    if (d < dmin) {
      dmin = d;
      worst = i;
    }
  }
  return fpm_error_set(e, FPM_ERR_SINGULAR, t, worst + 1,
                       "chain %d: constraint Jacobian singular at t = %.9g s "
                       "(det[a, dGamma/dbeta] = %.3g m)",
                       worst + 1, t, dmin);
}

/* Factor M and S from ct[i].M, Gu, GX (already evaluated). */
static int schur_factor(const fpm_model *m, fpm_schur *w)
{
  const int nc = 2 + m->r;
  w->mp_inv[0] = w->mp_inv[1] = 1.0 / m->mp;
  w->mp_inv[2] = 1.0 / m->Ip;
  memset(w->S, 0, sizeof w->S);
  for (int i = 0; i < 3; i++) {
    const fpm_chain_terms *ct = &w->ct[i];
    memcpy(w->L[i], ct->M, sizeof(double) * nc * nc);
    if (fpm_chol_factor(nc, w->L[i], 1e-14) != 0) return -1;
    for (int a = 0; a < 2; a++) {
      double *y = w->Y[i] + a * nc;
      memcpy(y, ct->Gu + a * nc, sizeof(double) * nc);
      fpm_chol_solve(nc, w->L[i], y);
    }
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 2; b++) {
        double s = 0.0;
        for (int c = 0; c < nc; c++)
          s += ct->Gu[a * nc + c] * w->Y[i][b * nc + c];
        w->S[(2 * i + a) * 6 + 2 * i + b] += s;
      }
  }
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
          double s = 0.0;
          for (int k = 0; k < 3; k++)
            s += w->ct[i].GX[a * 3 + k] * w->ct[j].GX[b * 3 + k] * w->mp_inv[k];
          w->S[(2 * i + a) * 6 + 2 * j + b] += s;
        }
  return fpm_chol_factor(6, w->S, 1e-12) == 0 ? 0 : -1;
}

/* v ← v − M⁻¹ Gᵀ S⁻¹ c for a vector v in q layout and a constraint value c. */
void fpm_schur_correct(const fpm_model *m, const fpm_schur *w, const double c[6], double *v)
{
  const int nc = 2 + m->r;
  double lam[6];
  memcpy(lam, c, sizeof lam);
  fpm_chol_solve(6, w->S, lam);
  for (int i = 0; i < 3; i++) {
    for (int k = 0; k < nc; k++) {
      v[fpm_chain_col(m, i, k)] -= w->Y[i][k] * lam[2 * i] + w->Y[i][nc + k] * lam[2 * i + 1];
    }
    for (int k = 0; k < 3; k++)
      v[6 + k] -=
        w->mp_inv[k] * (w->ct[i].GX[k] * lam[2 * i] + w->ct[i].GX[3 + k] * lam[2 * i + 1]);
  }
}

/* G v for v in q layout. */
void fpm_schur_apply_G(const fpm_model *m, const fpm_schur *w, const double *v, double c[6])
{
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s;
    fpm_chain_gather(m, i, v, NULL, &s);
    for (int a = 0; a < 2; a++) {
      const fpm_chain_terms *ct = &w->ct[i];
      double sum = 0.0;
      for (int k = 0; k < ct->nc; k++)
        sum += ct->Gu[a * ct->nc + k] * s.u[k];
      for (int k = 0; k < 3; k++)
        sum += ct->GX[a * 3 + k] * v[6 + k];
      c[2 * i + a] = sum;
    }
  }
}

fpm_status fpm_multipliers_primal(const fpm_model *m, double t, const double *y, fpm_mult_work *mw,
                                  fpm_error *e)
{
  const int n = m->n, nc = 2 + m->r;
  const double *q = y, *qd = y + n;
  const double alpha = mw->alpha;
  fpm_schur *w = &mw->sc;
  double *acc = mw->acc;
  fpm_status st = fpm_reference_copy(m, t, mw->ref ? mw->ref : &mw->own, mw->rho_d, mw->rhod_d, e);
  if (st != FPM_OK) return st;
  fpm_servo_eval_clamped(m, mw->rho_d, mw->rhod_d, q, qd, m->sv.nx ? y + 2 * n : NULL, mw->hold,
                         mw->lock, &mw->u, mw->xdot);
  for (int i = 0; i < 3; i++) {
    fpm_chain_gather(m, i, q, qd, &w->s[i]);
    fpm_chain_eval(m, i, &w->s[i], q + 6, qd + 6, fpm_inputs_rail_total(m, &mw->u, i), mw->u.V[i],
                   &w->ct[i]);
  }
  if (schur_factor(m, w) != 0) return singular_report(m, w, t, e);
  /* Unconstrained accelerations M⁻¹ f (no external platform force). */
  memset(acc, 0, sizeof(double) * n);
  for (int i = 0; i < 3; i++) {
    double zc[FPM_NC_MAX];
    memcpy(zc, w->ct[i].f, sizeof(double) * nc);
    fpm_chol_solve(nc, w->L[i], zc);
    for (int k = 0; k < nc; k++)
      acc[fpm_chain_col(m, i, k)] = zc[k];
  }
  /* Constraint defect of M⁻¹f: c = G M⁻¹ f + Ġq̇ + 2α G q̇ + α² Γ; then
   * λ = −S⁻¹ c and q̈ = M⁻¹ (f + Gᵀλ) satisfies the stabilized G q̈ = …. */
  double c[6], gv[6];
  fpm_schur_apply_G(m, w, acc, c);
  fpm_schur_apply_G(m, w, qd, gv);
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 2; a++) {
      int k = 2 * i + a;
      c[k] += w->ct[i].bias[a] + 2.0 * alpha * gv[k] + alpha * alpha * w->ct[i].gam[a];
    }
  memcpy(mw->lambda, c, sizeof c);
  fpm_chol_solve(6, w->S, mw->lambda);
  for (int k = 0; k < 6; k++)
    mw->lambda[k] = -mw->lambda[k];
  fpm_schur_correct(m, w, c, acc);
  return FPM_OK;
}

fpm_status fpm_multipliers_at(fpm_rhs_ctx *ctx, double t, const double *y, fpm_error *e)
{
  fpm_mult_work *mw = ctx->work;
  if (fpm_rhs_cache_hit(ctx, t, y)) return FPM_OK;
  mw->hold = ctx->hold;
  mw->lock = ctx->lock;
  mw->ref = &ctx->ref;
  fpm_status st = fpm_multipliers_primal(ctx->m, t, y, mw, e);
  if (st == FPM_OK) fpm_rhs_cache_set(ctx, t, y);
  return st;
}

static int mult_rhs(sunrealtype t, N_Vector yv, N_Vector ydv, void *ud)
{
  fpm_rhs_ctx *ctx = ud;
  const int n = ctx->m->n;
  const double *y = N_VGetArrayPointer(yv);
  double *yd = N_VGetArrayPointer(ydv);
  fpm_mult_work *mw = ctx->work;
  fpm_error e;
  if (fpm_multipliers_at(ctx, t, y, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  memcpy(yd, y + n, sizeof(double) * n);
  memcpy(yd + n, mw->acc, sizeof(double) * n);
  memcpy(yd + 2 * n, mw->xdot, sizeof(double) * (size_t)(3 * ctx->m->sv.nx));
  return 0;
}

/* Evaluate mass and constraint blocks at q (no forces) and factor. */
static int schur_at(const fpm_model *m, const double *q, fpm_schur *w)
{
  static const double zero3[3] = {0, 0, 0};
  for (int i = 0; i < 3; i++) {
    fpm_chain_gather(m, i, q, NULL, &w->s[i]);
    fpm_chain_mass(m, i, &w->s[i], w->ct[i].M);
    fpm_chain_constraint(m, i, &w->s[i], q + 6, zero3, &w->ct[i]);
  }
  return schur_factor(m, w);
}

/* CVProjFn: project (q, q̇) onto Γ = 0 and G q̇ = 0 in the metric of M,
 * and the error estimate onto the tangent space (CVODES projection). */
static int mult_project(sunrealtype t, N_Vector ycur, N_Vector corr, sunrealtype epsProj,
                        N_Vector errv, void *ud)
{
  fpm_rhs_ctx *ctx = ud;
  const fpm_model *m = ctx->m;
  const int n = m->n;
  const double *y = N_VGetArrayPointer(ycur);
  double *dc = N_VGetArrayPointer(corr);
  double qn[FPM_NQ_MAX], vn[FPM_NQ_MAX], g[6];
  fpm_schur w;
  fpm_error e;
  (void)epsProj;

  memcpy(qn, y, sizeof(double) * n);
  for (int it = 0; it < 6; it++) {
    if (schur_at(m, qn, &w) != 0) {
      singular_report(m, &w, t, &e);
      return fpm_rhs_fail(ctx, t, &e);
    }
    fpm_model_constraints(m, qn, g);
    double gmax = 0.0;
    for (int k = 0; k < 6; k++)
      gmax = fmax(gmax, fabs(g[k]));
    if (gmax < 1e-15 * m->l) break;
    fpm_schur_correct(m, &w, g, qn);
  }
  memcpy(vn, y + n, sizeof(double) * n);
  fpm_schur_apply_G(m, &w, vn, g);
  fpm_schur_correct(m, &w, g, vn);
  for (int k = 0; k < n; k++) {
    dc[k] = qn[k] - y[k];
    dc[n + k] = vn[k] - y[n + k];
  }
  for (int k = 2 * n; k < ctx->ny; k++)
    dc[k] = 0.0; /* the controller states are not constrained */
  if (errv) {
    double *ev = N_VGetArrayPointer(errv);
    fpm_schur_apply_G(m, &w, ev, g);
    fpm_schur_correct(m, &w, g, ev);
    fpm_schur_apply_G(m, &w, ev + n, g);
    fpm_schur_correct(m, &w, g, ev + n);
  }
  return 0;
}

static fpm_status mult_forces(fpm_rhs_ctx *ctx, double t, const double *y, double *lambda,
                              fpm_error *e)
{
  fpm_status st = fpm_multipliers_at(ctx, t, y, e);
  if (st == FPM_OK) memcpy(lambda, ((fpm_mult_work *)ctx->work)->lambda, 6 * sizeof(double));
  return st;
}

static void mult_init_work(const fpm_model *m, void *work)
{
  ((fpm_mult_work *)work)->alpha = m->p.baumgarte;
}

static fpm_status mult_initial(const fpm_model *m, double *y, fpm_error *err)
{
  fpm_status st = fpm_initial_coordinates(m, y, y + m->n, err);
  return st == FPM_OK ? fpm_model_servo_initial(m, y, y + 2 * m->n, err) : st;
}

static fpm_status mult_full_state(const fpm_model *m, const double *y, double *q, double *qd,
                                  fpm_angles angles, fpm_error *err)
{
  (void)angles; /* β is a state here */
  (void)err;
  memcpy(q, y, sizeof(double) * m->n);
  memcpy(qd, y + m->n, sizeof(double) * m->n);
  return FPM_OK;
}

const fpm_formulation_ops fpm_multipliers_ops = {
  .name = "multipliers",
  .nstate = mult_nstate,
  .plat_offset = 6,
  .initial = mult_initial,
  .rhs = mult_rhs,
  .full_state = mult_full_state,
  .project = mult_project,
  .constraint_forces = mult_forces,
  .work_size = sizeof(fpm_mult_work),
  .init_work = mult_init_work,
  .jac = fpm_multipliers_jac,
  .sens_rhs = fpm_multipliers_sens_rhs,
  .sens_prepare = fpm_multipliers_sens_prepare,
  .sample_tangent = fpm_multipliers_sens_sample,
};
