/* embedded.c — the independent-coordinate formulation.
 *
 * State y = (z, ż) with z = (x_p, y_p, φ, η11 … η3r).  At every evaluation
 * ρ and β come from the closed form of Eq. (7) and (ρ̇, β̇) from the
 * velocity constraint, so q̇ = T ż and q̈ = T z̈ + ζ with, per chain,
 *
 *   D (ρ̇, β̇)ᵀ = −G_X Ẋ − n ẇ,   D (ρ̈, β̈)ᵀ = −G_X Ẍ − n ẅ − Ġq̇,
 *
 * D = [a_i, k × (l b + w n)].  Premultiplying Eq. (18) by Tᵀ removes the
 * multipliers (Tᵀ Gᵀ = 0):  Tᵀ M T z̈ = Tᵀ (Q − h − ∂V/∂q − M ζ).
 */
#include <string.h>

#include "dense.h"
#include "embedded.h"

#define NZ_MAX FPM_NZ_MAX
#define NL_MAX FPM_NL_MAX

/* The mechanical states (z, ż); the controller states follow them. */
static int embedded_nstate(const fpm_model *m)
{
  return 2 * (3 + 3 * m->r);
}

/* Velocity transformation of chain i: T (nc × nl, local columns X_p, η_i)
 * and the acceleration offset ζ (rows ρ, β only). */
static void chain_transform(const fpm_model *m, int i, const fpm_chain_terms *ct, double *T,
                            double zeta[2])
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  double v[2], out[2];
  memset(T, 0, sizeof(double) * nc * nl);
  for (int k = 0; k < 3; k++) {
    v[0] = -ct->GX[k];
    v[1] = -ct->GX[3 + k];
    fpm_chain_solve_dependent_g(m, i, &ct->g, v, out);
    T[k] = out[0];
    T[nl + k] = out[1];
  }
  if (r > 0) {
    v[0] = -ct->Gu[2]; /* ∂Γ/∂η_j = n for every j */
    v[1] = -ct->Gu[nc + 2];
    fpm_chain_solve_dependent_g(m, i, &ct->g, v, out);
    for (int j = 0; j < r; j++) {
      T[3 + j] = out[0];
      T[nl + 3 + j] = out[1];
      T[(2 + j) * nl + 3 + j] = 1.0;
    }
  }
  v[0] = -ct->bias[0];
  v[1] = -ct->bias[1];
  fpm_chain_solve_dependent_g(m, i, &ct->g, v, zeta);
}

/* Add chain i's Tᵀ M T and Tᵀ g, g = f − M ζ, to the reduced system.  T is
 * [U; 0 I]: its ρ and β rows U (2 × nl) and the identity on η_i, so
 * P = M T = M_{:,ρβ} U + [0, M_{:,η}] and Tᵀ P = Uᵀ P_{ρβ,:} + [0; P_{η,:}];
 * only the lower triangle of the symmetric Tᵀ M T is formed (the Cholesky
 * factorization reads no more). */
static void chain_reduce(const fpm_model *m, int i, const fpm_chain_terms *ct, const double *T,
                         const double zeta[2], double *g, double *Mr, double *fr)
{
  const int r = m->r, nc = 2 + r, nl = 3 + r, nz = 3 + 3 * r;
  const double *U0 = T, *U1 = T + nl, *M = ct->M;
  double P[FPM_NC_MAX * NL_MAX];
  for (int a = 0; a < nc; a++) {
    const double *Ma = M + a * nc;
    double *Pa = P + a * nl;
    g[a] = ct->f[a] - Ma[0] * zeta[0] - Ma[1] * zeta[1];
    for (int c = 0; c < nl; c++)
      Pa[c] = Ma[0] * U0[c] + Ma[1] * U1[c];
    for (int j = 0; j < r; j++)
      Pa[3 + j] += Ma[2 + j];
  }
  for (int c = 0; c < nl; c++) {
    const int ic = fpm_embedded_index(r, i, c);
    const double *Pe = c < 3 ? NULL : P + (c - 1) * nl; /* row η_{c−3} of P */
    fr[ic] += U0[c] * g[0] + U1[c] * g[1] + (Pe ? g[c - 1] : 0.0);
    for (int d = 0; d <= c; d++) {
      double s = U0[c] * P[d] + U1[c] * P[nl + d] + (Pe ? Pe[d] : 0.0);
      Mr[ic * nz + fpm_embedded_index(r, i, d)] += s;
    }
  }
}

/* Chain i's accelerations ü = T z̈ + ζ and, from its ρ and β rows,
 * M ü − f = Gᵀλ = Dᵀλ, the force λ of the platform on the link tip. */
static void chain_multipliers(const fpm_model *m, int i, fpm_embedded_work *w)
{
  const int r = m->r, nc = 2 + r, nl = 3 + r;
  const fpm_chain_terms *ct = &w->ct[i];
  double *udd = w->udd[i], *rr = w->res[i];
  for (int a = 0; a < 2; a++) {
    double s = w->zeta[i][a];
    for (int c = 0; c < nl; c++)
      s += w->T[i][a * nl + c] * w->zdd[fpm_embedded_index(r, i, c)];
    udd[a] = s;
  }
  for (int j = 0; j < r; j++)
    udd[2 + j] = w->zdd[3 + i * r + j];
  for (int a = 0; a < 2; a++) {
    double s = -ct->f[a];
    for (int b = 0; b < nc; b++)
      s += ct->M[a * nc + b] * udd[b];
    rr[a] = s;
  }
  fpm_chain_solve_dependent_transposed(m, i, &ct->g, rr, w->lambda + 2 * i);
}

/* The chains' accelerations and constraint forces of the primal in w, once. */
static void embedded_multipliers(const fpm_model *m, fpm_embedded_work *w)
{
  if (w->multipliers) return;
  for (int i = 0; i < 3; i++)
    chain_multipliers(m, i, w);
  w->multipliers = 1;
}

/* The primal without the multipliers (z̈ and what it needs). */
static fpm_status embedded_reduced(const fpm_model *m, double t, const double *y,
                                   fpm_embedded_work *w, fpm_error *e)
{
  const int nz = 3 + 3 * m->r;
  w->multipliers = 0; /* those in w are of another primal from here on */
  fpm_status st =
    fpm_model_complete_state_trig(m, y, y + nz, w->q, w->qd, w->tr, FPM_WITHOUT_ANGLES, e);
  if (st == FPM_OK)
    st = fpm_reference_copy(m, t, w->ref ? w->ref : &w->own, w->rho_d, w->rhod_d, e);
  if (st != FPM_OK) return st;
  const int nxs = 3 * m->sv.nx;
  memcpy(w->x, y + 2 * nz, sizeof(double) * (size_t)nxs);
  fpm_servo_eval_clamped(m, w->rho_d, w->rhod_d, w->q, w->qd, nxs ? w->x : NULL, w->hold, w->lock,
                         &w->u, w->xdot);

  double *Mr = w->L, *fr = w->zdd;
  memset(Mr, 0, sizeof(double) * nz * nz);
  memset(fr, 0, sizeof(double) * nz);
  Mr[0] = Mr[nz + 1] = m->mp; /* Eq. (21) */
  Mr[2 * nz + 2] = m->Ip;
  for (int i = 0; i < 3; i++) {
    fpm_chain_gather(m, i, w->q, w->qd, &w->s[i]);
    fpm_chain_eval_trig(m, i, &w->s[i], &w->tr[i], w->q + 6, w->qd + 6,
                        fpm_inputs_rail_total(m, &w->u, i), w->u.V[i], &w->ct[i]);
    chain_transform(m, i, &w->ct[i], w->T[i], w->zeta[i]);
    chain_reduce(m, i, &w->ct[i], w->T[i], w->zeta[i], w->g[i], Mr, fr);
  }
  if (fpm_chol_factor(nz, Mr, 1e-14) != 0)
    return fpm_error_set(e, FPM_ERR_SINGULAR, t, 0,
                         "the reduced mass matrix T^T M T is singular at t = %.9g s", t);
  fpm_chol_solve(nz, Mr, fr);
  return FPM_OK;
}

fpm_status fpm_embedded_primal(const fpm_model *m, double t, const double *y, fpm_embedded_work *w,
                               fpm_error *e)
{
  fpm_status st = embedded_reduced(m, t, y, w, e);
  if (st == FPM_OK) embedded_multipliers(m, w);
  return st;
}

/* The reduced primal at (t, y) in ctx->work, from the cache or evaluated. */
static fpm_status reduced_at(fpm_rhs_ctx *ctx, double t, const double *y, fpm_error *e)
{
  fpm_embedded_work *w = ctx->work;
  if (fpm_rhs_cache_hit(ctx, t, y)) return FPM_OK;
  w->hold = ctx->hold;
  w->lock = ctx->lock;
  w->ref = &ctx->ref;
  fpm_status st = embedded_reduced(ctx->m, t, y, w, e);
  if (st == FPM_OK) fpm_rhs_cache_set(ctx, t, y);
  return st;
}

fpm_status fpm_embedded_at(fpm_rhs_ctx *ctx, double t, const double *y, fpm_error *e)
{
  fpm_status st = reduced_at(ctx, t, y, e);
  if (st == FPM_OK) embedded_multipliers(ctx->m, ctx->work);
  return st;
}

static int embedded_rhs(sunrealtype t, N_Vector yv, N_Vector ydv, void *ud)
{
  fpm_rhs_ctx *ctx = ud;
  const int nz = 3 + 3 * ctx->m->r;
  const double *y = N_VGetArrayPointer(yv);
  double *yd = N_VGetArrayPointer(ydv);
  fpm_embedded_work *w = ctx->work;
  fpm_error e;
  if (reduced_at(ctx, t, y, &e) != FPM_OK) return fpm_rhs_fail(ctx, t, &e);
  memcpy(yd, y + nz, sizeof(double) * nz);
  memcpy(yd + nz, w->zdd, sizeof(double) * nz);
  memcpy(yd + 2 * nz, w->xdot, sizeof(double) * (size_t)(3 * ctx->m->sv.nx));
  return 0;
}

static fpm_status embedded_initial(const fpm_model *m, double *y, fpm_error *err)
{
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX];
  const int nz = 3 + 3 * m->r;
  fpm_status st = fpm_initial_coordinates(m, q, qd, err);
  if (st != FPM_OK) return st;
  memcpy(y, q + 6, sizeof(double) * nz);
  memcpy(y + nz, qd + 6, sizeof(double) * nz);
  return fpm_model_servo_initial(m, q, y + 2 * nz, err);
}

static fpm_status embedded_full_state(const fpm_model *m, const double *y, double *q, double *qd,
                                      fpm_angles angles, fpm_error *err)
{
  return fpm_model_complete_state_trig(m, y, y + 3 + 3 * m->r, q, qd, NULL, angles, err);
}

static fpm_status embedded_forces(fpm_rhs_ctx *ctx, double t, const double *y, double *lambda,
                                  fpm_error *e)
{
  fpm_status st = fpm_embedded_at(ctx, t, y, e);
  if (st == FPM_OK) memcpy(lambda, ((fpm_embedded_work *)ctx->work)->lambda, 6 * sizeof(double));
  return st;
}

const fpm_formulation_ops fpm_embedded_ops = {
  .name = "embedded",
  .nstate = embedded_nstate,
  .plat_offset = 0,
  .initial = embedded_initial,
  .rhs = embedded_rhs,
  .full_state = embedded_full_state,
  .project = NULL,
  .constraint_forces = embedded_forces,
  .work_size = sizeof(fpm_embedded_work),
  .jac = fpm_embedded_jac,
  .sens_rhs = fpm_embedded_sens_rhs,
  .sample_tangent = fpm_embedded_sens_sample,
};
