/* tangent.c — forward-mode derivatives (tangents) of the chain terms.
 *
 * For a direction (δu, δu̇, δX, δẊ) in the state and δ(constants) in the
 * design parameters (fpm_model_dot), each function here returns the exact
 * first-order change of the corresponding primal term in chain.c and
 * model.c, reusing the primal trigonometry (fpm_chain_geom).  They are the
 * building blocks of the sensitivity right-hand sides (the *_sens.c files of src/sim), and
 * each is checked against central differences of its primal in
 * tests/sens/test_tangents.c.  The product rule is written out term by
 * term, in the order of the primal code.
 */
#include <math.h>
#include <string.h>

#include "flexpm/kernel.h"

/* δ of the trigonometry and modal sums. */
static void geom_tangent(const fpm_model *m, const fpm_chain_state *s, const fpm_chain_geom *g,
                         const fpm_chain_state *ds, double dphi, fpm_chain_geom *dg)
{
  const int r = m->r;
  double db = ds->u[1];
  dg->sn = -g->cs * db; /* sn = sin(α − β) */
  dg->cs = g->sn * db;
  dg->sb = g->cb * db;
  dg->cb = -g->sb * db;
  dg->sth = g->cth * dphi;
  dg->cth = -g->sth * dphi;
  dg->w = dg->wd = dg->W1 = dg->W2 = dg->E1d = dg->W2d = 0.0;
  for (int j = 0; j < r; j++) {
    double de = ds->u[2 + j], ded = ds->ud[2 + j], mj = 0.0, mdj = 0.0;
    for (int k = 0; k < r; k++) {
      mj += m->mi.Mhat[j][k] * ds->u[2 + k];
      mdj += m->mi.Mhat[j][k] * ds->ud[2 + k];
    }
    dg->Meta[j] = mj;
    dg->Metad[j] = mdj;
    dg->w += de;
    dg->wd += ded;
    dg->W1 += m->mi.e[j] * de;
    dg->W2 += 2.0 * g->Meta[j] * de;
    dg->E1d += m->mi.e[j] * ded;
    dg->W2d += g->Metad[j] * de + g->Meta[j] * ded;
  }
  (void)s;
}

static void mass_tangent(const fpm_model *m, const fpm_chain_geom *g, const fpm_chain_geom *dg,
                         const fpm_model_dot *md, double *dM)
{
  const int r = m->r, nc = 2 + r;
  double l = m->l, mm = m->m, dm = md->m, ml = mm * l, dml = dm * l;
  memset(dM, 0, sizeof(double) * nc * nc);
  dM[0] = md->ms + dm;
  dM[1] = dg->sn * ml / 2.0 + g->sn * dml / 2.0;
  dM[nc + 1] = dml * l / 3.0;
  if (m->p.kinetic_energy == FPM_KE_FULL) {
    dM[1] -= dg->cs * mm * g->W1 + g->cs * dm * g->W1 + g->cs * mm * dg->W1;
    dM[nc + 1] += dm * g->W2 + mm * dg->W2;
  }
  dM[nc] = dM[1];
  for (int j = 0; j < r; j++) {
    dM[2 + j] = dM[(2 + j) * nc] = (dg->sn * mm + g->sn * dm) * m->mi.e[j];
    dM[nc + 2 + j] = dM[(2 + j) * nc + 1] = dml * m->mi.f[j];
    for (int k = 0; k < r; k++)
      dM[(2 + j) * nc + 2 + k] = dm * m->mi.Mhat[j][k];
  }
}

static void velocity_terms_tangent(const fpm_model *m, const fpm_chain_state *s,
                                   const fpm_chain_geom *g, const fpm_chain_state *ds,
                                   const fpm_chain_geom *dg, const fpm_model_dot *md, double *dh)
{
  const int r = m->r;
  double l = m->l, mm = m->m, dm = md->m, ml = mm * l, dml = dm * l;
  double sn = g->sn, cs = g->cs, dsn = dg->sn, dcs = dg->cs;
  double rd = s->ud[0], bd = s->ud[1], drd = ds->ud[0], dbd = ds->ud[1];

  /* h0 = −cs β̇ A, A = ml/2 β̇ + m E1d */
  double A = ml / 2.0 * bd + mm * g->E1d;
  double dA = dml / 2.0 * bd + ml / 2.0 * dbd + dm * g->E1d + mm * dg->E1d;
  dh[0] = -(dcs * bd * A + cs * dbd * A + cs * bd * dA);
  /* h1 = cs m ρ̇ E1d */
  dh[1] = dcs * mm * rd * g->E1d + cs * dm * rd * g->E1d + cs * mm * drd * g->E1d +
    cs * mm * rd * dg->E1d;
  /* h_j = −cs m e_j ρ̇ β̇ */
  double dP = dcs * mm * rd * bd + cs * dm * rd * bd + cs * mm * drd * bd + cs * mm * rd * dbd;
  for (int j = 0; j < r; j++)
    dh[2 + j] = -m->mi.e[j] * dP;

  if (m->p.kinetic_energy != FPM_KE_FULL) return;
  /* h0 += −sn m W1 β̇² − cs m E1d β̇ */
  dh[0] -= dsn * mm * g->W1 * bd * bd + sn * dm * g->W1 * bd * bd + sn * mm * dg->W1 * bd * bd +
    2.0 * sn * mm * g->W1 * bd * dbd;
  dh[0] -= dcs * mm * g->E1d * bd + cs * dm * g->E1d * bd + cs * mm * dg->E1d * bd +
    cs * mm * g->E1d * dbd;
  /* h1 += 2 m W2d β̇ − cs m E1d ρ̇ */
  dh[1] += 2.0 * (dm * g->W2d * bd + mm * dg->W2d * bd + mm * g->W2d * dbd);
  dh[1] -= dcs * mm * g->E1d * rd + cs * dm * g->E1d * rd + cs * mm * dg->E1d * rd +
    cs * mm * g->E1d * drd;
  /* h_j += −m (M̂η)_j β̇² + cs m e_j ρ̇ β̇ */
  for (int j = 0; j < r; j++)
    dh[2 + j] +=
      -(dm * g->Meta[j] * bd * bd + mm * dg->Meta[j] * bd * bd + 2.0 * mm * g->Meta[j] * bd * dbd) +
      m->mi.e[j] * dP;
}

static void constraint_tangent(const fpm_model *m, int i, const fpm_chain_state *s,
                               const double Xd[3], const fpm_chain_geom *g,
                               const fpm_chain_state *ds, const double dX[3], const double dXd[3],
                               const fpm_chain_geom *dg, fpm_chain_dterms *dt)
{
  const int nc = 2 + m->r;
  double l = m->l, R = m->R, w = g->w, wd = g->wd, sb = g->sb, cb = g->cb;
  double dw = dg->w, dwd = dg->wd, dsb = dg->sb, dcb = dg->cb;
  double bd = s->ud[1], dbd = ds->ud[1], pd = Xd[2], dpd = dXd[2];

  dt->dgam[0] = ds->u[0] * m->a[i][0] + l * dcb - dw * sb - w * dsb - dX[0] - R * dg->cth;
  dt->dgam[1] = ds->u[0] * m->a[i][1] + l * dsb + dw * cb + w * dcb - dX[1] - R * dg->sth;

  double *G0 = dt->dGu, *G1 = dt->dGu + nc;
  G0[0] = G1[0] = 0.0;
  G0[1] = -l * dsb - dw * cb - w * dcb;
  G1[1] = l * dcb - dw * sb - w * dsb;
  for (int j = 0; j < m->r; j++) {
    G0[2 + j] = -dsb;
    G1[2 + j] = dcb;
  }
  memset(dt->dGX, 0, sizeof dt->dGX);
  dt->dGX[2] = R * dg->sth;
  dt->dGX[5] = -R * dg->cth;

  double bx = l * cb - w * sb, by = l * sb + w * cb;
  double dbx = l * dcb - dw * sb - w * dsb, dby = l * dsb + dw * cb + w * dcb;
  dt->dbias[0] = -2.0 * bd * dbd * bx - bd * bd * dbx -
    2.0 * (dbd * wd * cb + bd * dwd * cb + bd * wd * dcb) + 2.0 * pd * dpd * R * g->cth +
    pd * pd * R * dg->cth;
  dt->dbias[1] = -2.0 * bd * dbd * by - bd * bd * dby -
    2.0 * (dbd * wd * sb + bd * dwd * sb + bd * wd * dsb) + 2.0 * pd * dpd * R * g->sth +
    pd * pd * R * dg->sth;
}

void fpm_chain_tangent(const fpm_model *m, int i, const fpm_chain_state *s,
                       const fpm_chain_terms *ct, const fpm_chain_state *ds, const double dX[3],
                       const double Xd[3], const double dXd[3], double V, double dF, double dV,
                       const fpm_model_dot *md, fpm_chain_dterms *dt)
{
  const int r = m->r;
  double dh[FPM_NC_MAX];
  geom_tangent(m, s, &ct->g, ds, dX[2], &dt->dg);
  mass_tangent(m, &ct->g, &dt->dg, md, dt->dM);
  velocity_terms_tangent(m, s, &ct->g, ds, &dt->dg, md, dh);
  constraint_tangent(m, i, s, Xd, &ct->g, ds, dX, dXd, &dt->dg, dt);

  dt->df[0] = dF - dh[0];
  dt->df[1] = -dh[1];
  for (int j = 0; j < r; j++) {
    double dk = 0.0;
    for (int k = 0; k < r; k++)
      dk += m->K[j][k] * (md->EI_rel * s->u[2 + k] + ds->u[2 + k]);
    dt->df[2 + j] = md->c_pzt * V * m->ddpsi[j] + m->c_pzt * dV * m->ddpsi[j] +
      m->c_pzt * V * md->ddpsi[j] - dh[2 + j] - dk;
  }
}

void fpm_chain_ik_tangent(const fpm_model *m, int i, const fpm_chain_geom *g, const double dX[3],
                          double dw, double *drho, double *dbeta)
{
  /* Differentiates fpm_model_inverse_kinematics (Eq. 7) for one chain, with
   * (qx, qy) = l b + w n = d − ρ a, so S = qᵀ(sa, −ca) and √(l² + w² − S²)
   * is the determinant of D = [a, k × q]. */
  double ca = m->a[i][0], sa = m->a[i][1], w = g->w;
  double qx = m->l * g->cb - w * g->sb, qy = m->l * g->sb + w * g->cb;
  double S = qx * sa - qy * ca, sq = ca * qx + sa * qy;
  double ddx = dX[0] - m->R * g->sth * dX[2], ddy = dX[1] + m->R * g->cth * dX[2];
  double dM = ddx * ca + ddy * sa, dS = ddx * sa - ddy * ca;
  double dsq = (w * dw - S * dS) / sq;
  *drho = dM - dsq;
  double dqx = ddx - *drho * ca, dqy = ddy - *drho * sa;
  *dbeta = (qx * dqy - qy * dqx) / (qx * qx + qy * qy) - m->l * dw / (m->l * m->l + w * w);
}

void fpm_chain_rates_tangent(const fpm_model *m, int i, const fpm_chain_geom *g, double bd,
                             const double Xd[3], const double dX[3], const double dXd[3],
                             double dbeta, double dw, double dwd, double out[2])
{
  /* Differentiates D (ρ̇, β̇) = v_C − ẇ n (fpm_model_complete_state). */
  double R = m->R, sb = g->sb, cb = g->cb, w = g->w, wd = g->wd, dth = dX[2];
  double dvc0 = dXd[0] - dXd[2] * R * g->sth - Xd[2] * R * g->cth * dth;
  double dvc1 = dXd[1] + dXd[2] * R * g->cth - Xd[2] * R * g->sth * dth;
  double dn0 = -cb * dbeta, dn1 = -sb * dbeta;
  double dg0 = -m->l * cb * dbeta - dw * cb + w * sb * dbeta;
  double dg1 = -m->l * sb * dbeta - dw * sb - w * cb * dbeta;
  double v[2] = {dvc0 - dwd * (-sb) - wd * dn0 - dg0 * bd, dvc1 - dwd * cb - wd * dn1 - dg1 * bd};
  fpm_chain_solve_dependent_g(m, i, g, v, out);
}

void fpm_inputs_tangent(const fpm_model *m, const double rho_d[3], const double rhod_d[3],
                        const fpm_inputs *u, const double *q, const double *qd, const double *dq,
                        const double *dqd, const fpm_model_dot *md, double dF[3], double dV[3])
{
  const int r = m->r;
  for (int i = 0; i < 3; i++) {
    double e = rho_d[i] - q[FPM_Q_RHO(i)], ed = rhod_d[i] - qd[FPM_Q_RHO(i)];
    dF[i] = md->kp * e - m->p.kp * dq[FPM_Q_RHO(i)] + md->kd * ed - m->p.kd * dqd[FPM_Q_RHO(i)];
    dV[i] = 0.0;
    if (!m->p.pzt_enabled || u->saturated[i]) continue; /* a clamped voltage does not move */
    double v = 0.0, dv = 0.0;
    for (int j = 0; j < r; j++) {
      v += m->dpsi[j] * qd[FPM_Q_ETA(r, i, j)];
      dv += md->dpsi[j] * qd[FPM_Q_ETA(r, i, j)] + m->dpsi[j] * dqd[FPM_Q_ETA(r, i, j)];
    }
    dV[i] = -md->kf * v - m->p.kf * dv;
  }
}

void fpm_voltage_command_tangent(const fpm_model *m, const double *qd, const double *dqd,
                                 const fpm_model_dot *md, double dVc[3])
{
  const int r = m->r;
  for (int i = 0; i < 3; i++) {
    double v = 0.0, dv = 0.0;
    for (int j = 0; m->p.pzt_enabled && j < r; j++) {
      v += m->dpsi[j] * qd[FPM_Q_ETA(r, i, j)];
      dv += md->dpsi[j] * qd[FPM_Q_ETA(r, i, j)] + m->dpsi[j] * dqd[FPM_Q_ETA(r, i, j)];
    }
    dVc[i] = m->p.pzt_enabled ? -md->kf * v - m->p.kf * dv : 0.0;
  }
}
