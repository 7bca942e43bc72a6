/* chain.c — the terms of one P-R-R chain's equations of motion.
 *
 * Derived from the energies, not copied from the printed Appendix
 * (docs/model.md §5).  A point at distance x along link i moves with
 *
 *   v = ρ̇ a_i + (x β̇ + ẇ) n_i − w β̇ b_i,
 *
 * so with s = sin(α − β), c = cos(α − β) and, per link, m = ρ_A l,
 * e_j = ∫ψ_j dξ, f_j = ∫ξψ_j dξ, M̂ = ∫ψψᵀ dξ, W1 = eᵀη, W2 = ηᵀM̂η:
 *
 *   Eq. (16) as printed ("paper"), which drops −w β̇ b_i:
 *   T = ½(m_s+m) ρ̇² + ½ ml²/3 β̇² + ½ m η̇ᵀM̂η̇ + ml β̇ fᵀη̇
 *       + s ρ̇ (ml/2 β̇ + m eᵀη̇)
 *   "full" adds ½ m W2 β̇² − c m W1 ρ̇ β̇.
 *
 * Lagrange's equations (18) give M(u) ü + h(u, u̇) + K η = Q + Gᵀλ with
 * h = Ṁu̇ − ∂T/∂u; for "paper" h reproduces Eqs. (19)–(22) (with the typo
 * fixes of docs/model.md §5).  Strain energy V = ½ ηᵀKη, K = (EI/l³)K̂ (Eq. 17
 * with the ½).
 */
#include <math.h>
#include <string.h>

#include "flexpm/kernel.h"

void fpm_chain_gather(const fpm_model *m, int i, const double *q, const double *qd,
                      fpm_chain_state *s)
{
  s->u[0] = q[FPM_Q_RHO(i)];
  s->u[1] = q[FPM_Q_BETA(i)];
  s->ud[0] = qd ? qd[FPM_Q_RHO(i)] : 0.0;
  s->ud[1] = qd ? qd[FPM_Q_BETA(i)] : 0.0;
  for (int j = 0; j < m->r; j++) {
    s->u[2 + j] = q[FPM_Q_ETA(m->r, i, j)];
    s->ud[2 + j] = qd ? qd[FPM_Q_ETA(m->r, i, j)] : 0.0;
  }
}

/* Tip deflection and its rate from a chain state. */
static void chain_tip(const fpm_model *m, const fpm_chain_state *s, double *w, double *wd)
{
  /* ψ_j(1) = 1, so w_i(l) = Σ_j η_ij (Eq. 13). */
  double a = 0.0, b = 0.0;
  for (int j = 0; j < m->r; j++) {
    a += s->u[2 + j];
    b += s->ud[2 + j];
  }
  *w = a;
  *wd = b;
}

/* The trigonometry of chain i from β and the platform angle φ. */
static void chain_trig_of(const fpm_model *m, int i, double beta, double phi, fpm_chain_trig *tr)
{
  double th = m->p.vertex_angle[i] + phi;
  tr->sb = sin(beta);
  tr->cb = cos(beta);
  tr->sth = sin(th);
  tr->cth = cos(th);
}

/* Trigonometry and modal sums of chain i at state s from the pose's
 * trigonometry tr (no trigonometric function). */
static void geometry_trig(const fpm_model *m, int i, const fpm_chain_state *s,
                          const fpm_chain_trig *tr, fpm_chain_geom *g)
{
  const double *eta = s->u + 2, *etad = s->ud + 2;
  const double ca = m->a[i][0], sa = m->a[i][1];
  g->sb = tr->sb;
  g->cb = tr->cb;
  g->sth = tr->sth;
  g->cth = tr->cth;
  g->sn = sa * tr->cb - ca * tr->sb; /* sin(α − β) */
  g->cs = ca * tr->cb + sa * tr->sb; /* cos(α − β) */
  chain_tip(m, s, &g->w, &g->wd);
  g->W1 = g->W2 = g->E1d = g->W2d = 0.0;
  for (int j = 0; j < m->r; j++) {
    double mj = 0.0, mdj = 0.0;
    for (int k = 0; k < m->r; k++) {
      mj += m->mi.Mhat[j][k] * eta[k];
      mdj += m->mi.Mhat[j][k] * etad[k];
    }
    g->Meta[j] = mj;
    g->Metad[j] = mdj;
    g->W1 += m->mi.e[j] * eta[j];
    g->W2 += eta[j] * mj;
    g->E1d += m->mi.e[j] * etad[j];
    g->W2d += mj * etad[j];
  }
}

void fpm_chain_geometry(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                        fpm_chain_geom *g)
{
  fpm_chain_trig tr;
  chain_trig_of(m, i, s->u[1], X[2], &tr);
  geometry_trig(m, i, s, &tr, g);
}

static void chain_mass_g(const fpm_model *m, const fpm_chain_geom *g, double *M)
{
  const int r = m->r, nc = 2 + r;
  double ml = m->m * m->l;
  memset(M, 0, sizeof(double) * nc * nc);
  M[0] = m->ms + m->m;
  M[1] = M[nc] = g->sn * ml / 2.0;
  M[nc + 1] = ml * m->l / 3.0;
  if (m->p.kinetic_energy == FPM_KE_FULL) {
    M[1] = M[nc] = M[1] - g->cs * m->m * g->W1;
    M[nc + 1] += m->m * g->W2;
  }
  for (int j = 0; j < r; j++) {
    M[2 + j] = M[(2 + j) * nc] = g->sn * m->m * m->mi.e[j];
    M[nc + 2 + j] = M[(2 + j) * nc + 1] = ml * m->mi.f[j];
    for (int k = 0; k < r; k++)
      M[(2 + j) * nc + 2 + k] = m->m * m->mi.Mhat[j][k];
  }
}

static void chain_velocity_terms_g(const fpm_model *m, const fpm_chain_state *s,
                                   const fpm_chain_geom *g, double *h)
{
  const int r = m->r;
  double sn = g->sn, cs = g->cs, ml = m->m * m->l, mm = m->m;
  double rd = s->ud[0], bd = s->ud[1];

  /* Eqs. (19), (20), (22): velocity-dependent parts. */
  h[0] = -cs * bd * (ml / 2.0 * bd + mm * g->E1d);
  h[1] = cs * mm * rd * g->E1d;
  for (int j = 0; j < r; j++)
    h[2 + j] = -cs * mm * m->mi.e[j] * rd * bd;

  if (m->p.kinetic_energy == FPM_KE_FULL) {
    /* From ½ m W2 β̇² − c m W1 ρ̇ β̇ (the term −w β̇ b_i). */
    h[0] += -sn * mm * g->W1 * bd * bd - cs * mm * g->E1d * bd;
    h[1] += 2.0 * mm * g->W2d * bd - cs * mm * g->E1d * rd;
    for (int j = 0; j < r; j++)
      h[2 + j] += -mm * g->Meta[j] * bd * bd + cs * mm * m->mi.e[j] * rd * bd;
  }
}

static void chain_constraint_g(const fpm_model *m, int i, const fpm_chain_state *s,
                               const double X[3], const double Xd[3], fpm_chain_terms *ct)
{
  /* Eqs. (23)–(24) with the rail start A_i (docs/model.md §5.9):
   * Γ = A_i + ρ a_i + l b + w n − X − R (cos θ, sin θ), θ = φ_i + φ. */
  const fpm_chain_geom *g = &ct->g;
  const int nc = 2 + m->r;
  double cb = g->cb, sb = g->sb, w = g->w, wd = g->wd;
  double R = m->R, l = m->l, rho = s->u[0], bd = s->ud[1];

  ct->nc = nc;
  ct->w = w;
  ct->wd = wd;
  ct->gam[0] = m->A[i][0] + rho * m->a[i][0] + l * cb - w * sb - X[0] - R * g->cth;
  ct->gam[1] = m->A[i][1] + rho * m->a[i][1] + l * sb + w * cb - X[1] - R * g->sth;

  double *G0 = ct->Gu, *G1 = ct->Gu + nc;
  G0[0] = m->a[i][0];
  G1[0] = m->a[i][1];
  G0[1] = -l * sb - w * cb; /* Eq. (26) */
  G1[1] = l * cb - w * sb;
  for (int j = 0; j < m->r; j++) { /* Eqs. (28)–(30) */
    G0[2 + j] = -sb;
    G1[2 + j] = cb;
  }
  /* Eq. (27) with the sign fix of docs/model.md §5.4. */
  ct->GX[0] = -1.0;
  ct->GX[1] = 0.0;
  ct->GX[2] = R * g->sth;
  ct->GX[3] = 0.0;
  ct->GX[4] = -1.0;
  ct->GX[5] = -R * g->cth;

  /* Ġq̇ = −β̇²(l b + w n) − 2 β̇ ẇ b + φ̇² R (cos θ, sin θ). */
  double pd2 = Xd[2] * Xd[2];
  ct->bias[0] = -bd * bd * (l * cb - w * sb) - 2.0 * bd * wd * cb + pd2 * R * g->cth;
  ct->bias[1] = -bd * bd * (l * sb + w * cb) - 2.0 * bd * wd * sb + pd2 * R * g->sth;
}

void fpm_chain_mass(const fpm_model *m, int i, const fpm_chain_state *s, double *M)
{
  static const double X0[3] = {0, 0, 0}; /* the mass does not depend on the pose */
  fpm_chain_geom g;
  fpm_chain_geometry(m, i, s, X0, &g);
  chain_mass_g(m, &g, M);
}

void fpm_chain_velocity_terms(const fpm_model *m, int i, const fpm_chain_state *s, double *h)
{
  static const double X0[3] = {0, 0, 0};
  fpm_chain_geom g;
  fpm_chain_geometry(m, i, s, X0, &g);
  chain_velocity_terms_g(m, s, &g, h);
}

void fpm_chain_constraint(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                          const double Xd[3], fpm_chain_terms *ct)
{
  fpm_chain_geometry(m, i, s, X, &ct->g);
  chain_constraint_g(m, i, s, X, Xd, ct);
}

double fpm_chain_pzt_voltage_raw(const fpm_model *m, const fpm_chain_state *s)
{
  /* Eq. (32): V = −k_f [ẇ(a2) − ẇ(a1)] = −k_f Σ_j (ψ_j(ξ2) − ψ_j(ξ1)) η̇_j. */
  double v = 0.0;
  for (int j = 0; j < m->r; j++)
    v += m->dpsi[j] * s->ud[2 + j];
  return -m->p.kf * v;
}

/* The terms of chain i from its geometry ct->g. */
static void chain_terms(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                        const double Xd[3], double F, double V, fpm_chain_terms *ct)
{
  const int r = m->r;
  chain_mass_g(m, &ct->g, ct->M);
  chain_velocity_terms_g(m, s, &ct->g, ct->h);
  chain_constraint_g(m, i, s, X, Xd, ct);

  ct->f[0] = F - ct->h[0]; /* Eq. (25) */
  ct->f[1] = -ct->h[1];
  for (int j = 0; j < r; j++) {
    double kj = 0.0;
    for (int k = 0; k < r; k++)
      kj += m->K[j][k] * s->u[2 + k];
    /* Eq. (33): generalized force of the patch on η_j. */
    ct->f[2 + j] = m->c_pzt * V * m->ddpsi[j] - ct->h[2 + j] - kj;
  }
}

void fpm_chain_eval(const fpm_model *m, int i, const fpm_chain_state *s, const double X[3],
                    const double Xd[3], double F, double V, fpm_chain_terms *ct)
{
  fpm_chain_geometry(m, i, s, X, &ct->g);
  chain_terms(m, i, s, X, Xd, F, V, ct);
}

void fpm_chain_eval_trig(const fpm_model *m, int i, const fpm_chain_state *s,
                         const fpm_chain_trig *tr, const double X[3], const double Xd[3], double F,
                         double V, fpm_chain_terms *ct)
{
  geometry_trig(m, i, s, tr, &ct->g);
  chain_terms(m, i, s, X, Xd, F, V, ct);
}

double fpm_chain_solve_dependent(const fpm_model *m, int i, double beta, double w,
                                 const double v[2], double out[2])
{
  /* Columns a_i and ∂Γ/∂β = k × (l b + w n). */
  double a0 = m->a[i][0], a1 = m->a[i][1];
  double g0 = -m->l * sin(beta) - w * cos(beta);
  double g1 = m->l * cos(beta) - w * sin(beta);
  double det = a0 * g1 - a1 * g0;
  out[0] = (g1 * v[0] - g0 * v[1]) / det;
  out[1] = (-a1 * v[0] + a0 * v[1]) / det;
  return det;
}

double fpm_chain_solve_dependent_g(const fpm_model *m, int i, const fpm_chain_geom *g,
                                   const double v[2], double out[2])
{
  double a0 = m->a[i][0], a1 = m->a[i][1];
  double g0 = -m->l * g->sb - g->w * g->cb;
  double g1 = m->l * g->cb - g->w * g->sb;
  double det = a0 * g1 - a1 * g0;
  out[0] = (g1 * v[0] - g0 * v[1]) / det;
  out[1] = (-a1 * v[0] + a0 * v[1]) / det;
  return det;
}

double fpm_chain_solve_dependent_transposed(const fpm_model *m, int i, const fpm_chain_geom *g,
                                            const double v[2], double out[2])
{
  /* Dᵀ x = v with D = [a_i, ∂Γ/∂β]: rows (a0, a1) and (g0, g1). */
  double a0 = m->a[i][0], a1 = m->a[i][1];
  double g0 = -m->l * g->sb - g->w * g->cb;
  double g1 = m->l * g->cb - g->w * g->sb;
  double det = a0 * g1 - a1 * g0;
  out[0] = (g1 * v[0] - a1 * v[1]) / det;
  out[1] = (-g0 * v[0] + a0 * v[1]) / det;
  return det;
}
