/* test_tangents.c — every tangent of src/model/tangent.c and every
 * derivative of the design table (src/model/design.c) against central
 * differences of the primal code.
 *
 * Each check differentiates a primal function along a random direction
 * with step h and compares with the tangent: the truncation error is
 * O(h² f''') and the rounding error O(eps f / h); with h = 1e-6 relative to
 * the variable's scale both stay below ~1e-8 of the terms' size, so a
 * tolerance of 1e-6 relative to the largest term catches any missing or
 * wrong term (which shows at O(1)).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "flexpm/kernel.h"
#include "flexpm/kernel.h"

static double urand(uint64_t *s)
{
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return ((*s >> 11) * (1.0 / 9007199254740992.0)) * 2.0 - 1.0;
}

static fpm_model *make(int r, fpm_kinetic_energy ke, const fpm_params *base)
{
  fpm_params p;
  if (base)
    p = *base;
  else
    fpm_params_default(&p);
  p.modes = r;
  p.kinetic_energy = ke;
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  return m;
}

/* Random chain state, platform angle and rates near the home pose. */
static void random_state(const fpm_model *m, uint64_t *g, fpm_chain_state *s, double X[3],
                         double Xd[3])
{
  s->u[0] = 0.15 + 0.01 * urand(g);
  s->u[1] = 0.3 + 0.5 * urand(g);
  s->ud[0] = 0.3 * urand(g);
  s->ud[1] = 5.0 * urand(g);
  for (int j = 0; j < m->r; j++) {
    s->u[2 + j] = 1e-3 * urand(g) / (j + 1);
    s->ud[2 + j] = 0.5 * urand(g) / (j + 1);
  }
  for (int k = 0; k < 3; k++) {
    X[k] = (k == 2 ? 0.17 : 0.0) + 0.01 * urand(g);
    Xd[k] = 0.3 * urand(g);
  }
}

/* Flatten the chain terms into one vector: M, f, Gu, GX, bias, gam. */
static int flatten(const fpm_model *m, const fpm_chain_terms *ct, double *v)
{
  const int nc = 2 + m->r;
  int n = 0;
  for (int k = 0; k < nc * nc; k++)
    v[n++] = ct->M[k];
  for (int k = 0; k < nc; k++)
    v[n++] = ct->f[k];
  for (int k = 0; k < 2 * nc; k++)
    v[n++] = ct->Gu[k];
  for (int k = 0; k < 6; k++)
    v[n++] = ct->GX[k];
  for (int k = 0; k < 2; k++)
    v[n++] = ct->bias[k];
  for (int k = 0; k < 2; k++)
    v[n++] = ct->gam[k];
  return n;
}

static int flatten_d(const fpm_model *m, const fpm_chain_dterms *dt, double *v)
{
  const int nc = 2 + m->r;
  int n = 0;
  for (int k = 0; k < nc * nc; k++)
    v[n++] = dt->dM[k];
  for (int k = 0; k < nc; k++)
    v[n++] = dt->df[k];
  for (int k = 0; k < 2 * nc; k++)
    v[n++] = dt->dGu[k];
  for (int k = 0; k < 6; k++)
    v[n++] = dt->dGX[k];
  for (int k = 0; k < 2; k++)
    v[n++] = dt->dbias[k];
  for (int k = 0; k < 2; k++)
    v[n++] = dt->dgam[k];
  return n;
}

#define NV 512

/* Compare a tangent vector with a central difference, term by term, with a
 * tolerance relative to the largest primal term of the same block. */
static double compare(const double *fd, const double *an, const double *prim, int n)
{
  double scale = 0.0, worst = 0.0;
  for (int k = 0; k < n; k++)
    scale = fmax(scale, fmax(fabs(prim[k]), fabs(an[k])));
  for (int k = 0; k < n; k++)
    worst = fmax(worst, fabs(fd[k] - an[k]) / scale);
  return worst;
}

/* Chain tangent along a state direction (md = 0). */
static void chain_state_direction(void **st)
{
  (void)st;
  uint64_t g = 12345;
  const int rs[] = {0, 1, 3, 8};
  double worst = 0.0;
  for (int ke = 0; ke < 2; ke++)
    for (size_t ri = 0; ri < 4; ri++) {
      fpm_model *m = make(rs[ri], (fpm_kinetic_energy)ke, NULL);
      for (int trial = 0; trial < 20; trial++) {
        int i = trial % 3;
        fpm_chain_state s, ds, sp, sm;
        double X[3], Xd[3], dX[3], dXd[3], Xp[3], Xm[3], Xdp[3], Xdm[3];
        random_state(m, &g, &s, X, Xd);
        random_state(m, &g, &ds, dX, dXd);
        double V = 50.0 * urand(&g), F = 10.0 * urand(&g), dF = urand(&g), dV = urand(&g);
        fpm_model_dot md;
        memset(&md, 0, sizeof md);
        const double h = 1e-6;
        for (int k = 0; k < FPM_NC_MAX; k++) {
          sp.u[k] = s.u[k] + h * ds.u[k];
          sm.u[k] = s.u[k] - h * ds.u[k];
          sp.ud[k] = s.ud[k] + h * ds.ud[k];
          sm.ud[k] = s.ud[k] - h * ds.ud[k];
        }
        for (int k = 0; k < 3; k++) {
          Xp[k] = X[k] + h * dX[k];
          Xm[k] = X[k] - h * dX[k];
          Xdp[k] = Xd[k] + h * dXd[k];
          Xdm[k] = Xd[k] - h * dXd[k];
        }
        fpm_chain_terms c0, cp, cm;
        fpm_chain_dterms dt;
        fpm_chain_eval(m, i, &s, X, Xd, F, V, &c0);
        fpm_chain_eval(m, i, &sp, Xp, Xdp, F + h * dF, V + h * dV, &cp);
        fpm_chain_eval(m, i, &sm, Xm, Xdm, F - h * dF, V - h * dV, &cm);
        fpm_chain_tangent(m, i, &s, &c0, &ds, dX, Xd, dXd, V, dF, dV, &md, &dt);
        double v0[NV], vp[NV], vm[NV], vd[NV], fd[NV];
        int n = flatten(m, &c0, v0);
        flatten(m, &cp, vp);
        flatten(m, &cm, vm);
        flatten_d(m, &dt, vd);
        for (int k = 0; k < n; k++)
          fd[k] = (vp[k] - vm[k]) / (2 * h);
        worst = fmax(worst, compare(fd, vd, v0, n));
      }
      fpm_model_free(m);
    }
  print_message("chain tangent, state directions: worst relative error %.3e\n", worst);
  assert_true(worst < 1e-6);
}

/* Chain tangent along each design parameter, with the constants' changes
 * from the design table, against models built at p ± h. */
static void chain_parameter_direction(void **st)
{
  (void)st;
  uint64_t g = 777;
  double worst = 0.0;
  for (int ke = 0; ke < 2; ke++)
    for (int id = 0; id < FPM_NDESIGN; id++) {
      fpm_params p;
      fpm_params_default(&p);
      p.kinetic_energy = (fpm_kinetic_energy)ke;
      if (!fpm_design_active(&p, (fpm_design_id)id))
        continue; /* a servo term that is off: no state, nothing to compare (h = 0) */
      fpm_model *m = make(3, (fpm_kinetic_energy)ke, &p);
      double v = fpm_design_get(&p, (fpm_design_id)id), h = 1e-6 * fabs(v);
      fpm_params pp = p, pm = p;
      fpm_design_set(&pp, (fpm_design_id)id, v + h);
      fpm_design_set(&pm, (fpm_design_id)id, v - h);
      fpm_model *mp = make(3, (fpm_kinetic_energy)ke, &pp),
                *mm = make(3, (fpm_kinetic_energy)ke, &pm);
      fpm_model_dot md;
      fpm_design_model_dot(m, (fpm_design_id)id, &md);
      for (int trial = 0; trial < 6; trial++) {
        int i = trial % 3;
        fpm_chain_state s, ds;
        double X[3], Xd[3], dX[3] = {0, 0, 0}, dXd[3] = {0, 0, 0};
        random_state(m, &g, &s, X, Xd);
        memset(&ds, 0, sizeof ds);
        double V = 50.0 * urand(&g), F = 10.0 * urand(&g);
        fpm_chain_terms c0, cp, cm;
        fpm_chain_dterms dt;
        fpm_chain_eval(m, i, &s, X, Xd, F, V, &c0);
        fpm_chain_eval(mp, i, &s, X, Xd, F, V, &cp);
        fpm_chain_eval(mm, i, &s, X, Xd, F, V, &cm);
        fpm_chain_tangent(m, i, &s, &c0, &ds, dX, Xd, dXd, V, 0.0, 0.0, &md, &dt);
        double v0[NV], vp[NV], vm[NV], vd[NV], fd[NV];
        int n = flatten(m, &c0, v0);
        flatten(mp, &cp, vp);
        flatten(mm, &cm, vm);
        flatten_d(m, &dt, vd);
        for (int k = 0; k < n; k++) {
          fd[k] = (vp[k] - vm[k]) / (2 * h);
          vd[k] *= 1.0; /* tangent per unit of the parameter */
        }
        /* Compare per unit parameter, relative to the largest term × 1/v. */
        double scale = 0.0, err = 0.0;
        for (int k = 0; k < n; k++)
          scale = fmax(scale, fmax(fabs(v0[k]) / fabs(v), fabs(vd[k])));
        for (int k = 0; k < n; k++)
          err = fmax(err, fabs(fd[k] - vd[k]) / scale);
        worst = fmax(worst, err);
        if (err >= 1e-6)
          print_message("parameter %s: relative error %.3e\n", fpm_design_info_of(id)->name, err);
      }
      fpm_model_free(m);
      fpm_model_free(mp);
      fpm_model_free(mm);
    }
  print_message("chain tangent, parameter directions: worst relative error %.3e\n", worst);
  assert_true(worst < 1e-6);
}

/* IK and velocity-constraint tangents against differences of
 * fpm_model_complete_state. */
static void kinematics_tangents(void **st)
{
  (void)st;
  uint64_t g = 99;
  double worst = 0.0;
  for (int r = 1; r <= 8; r += 7) {
    fpm_model *m = make(r, FPM_KE_PAPER, NULL);
    const int nz = 3 + 3 * r, n = 9 + 3 * r;
    for (int trial = 0; trial < 20; trial++) {
      double z[33], zd[33], dz[33], dzd[33], zp[33], zm[33], zdp[33], zdm[33];
      double q[33], qd[33], qp[33], qdp[33], qm[33], qdm[33];
      z[0] = 0.005 * urand(&g);
      z[1] = 0.005 * urand(&g);
      z[2] = 0.17 + 0.05 * urand(&g);
      for (int k = 0; k < 3; k++) {
        zd[k] = 0.3 * urand(&g);
        dz[k] = urand(&g);
        dzd[k] = urand(&g);
      }
      dz[2] *= 0.2;
      for (int k = 3; k < nz; k++) {
        z[k] = 1e-3 * urand(&g);
        zd[k] = 0.5 * urand(&g);
        dz[k] = 0.1 * urand(&g);
        dzd[k] = urand(&g);
      }
      const double h = 1e-7;
      for (int k = 0; k < nz; k++) {
        zp[k] = z[k] + h * dz[k];
        zm[k] = z[k] - h * dz[k];
        zdp[k] = zd[k] + h * dzd[k];
        zdm[k] = zd[k] - h * dzd[k];
      }
      fpm_error e;
      assert_int_equal(fpm_model_complete_state(m, z, zd, q, qd, &e), FPM_OK);
      assert_int_equal(fpm_model_complete_state(m, zp, zdp, qp, qdp, &e), FPM_OK);
      assert_int_equal(fpm_model_complete_state(m, zm, zdm, qm, qdm, &e), FPM_OK);
      for (int i = 0; i < 3; i++) {
        double dw = 0, dwd = 0;
        for (int j = 0; j < r; j++) {
          dw += dz[3 + i * r + j];
          dwd += dzd[3 + i * r + j];
        }
        double drho, dbeta, drates[2];
        fpm_chain_state s;
        fpm_chain_geom gm;
        fpm_chain_gather(m, i, q, qd, &s);
        fpm_chain_geometry(m, i, &s, z, &gm);
        fpm_chain_ik_tangent(m, i, &gm, dz, dw, &drho, &dbeta);
        fpm_chain_rates_tangent(m, i, &gm, qd[FPM_Q_BETA(i)], zd, dz, dzd, dbeta, dw, dwd, drates);
        double fd[4] = {(qp[FPM_Q_RHO(i)] - qm[FPM_Q_RHO(i)]) / (2 * h),
                        (qp[FPM_Q_BETA(i)] - qm[FPM_Q_BETA(i)]) / (2 * h),
                        (qdp[FPM_Q_RHO(i)] - qdm[FPM_Q_RHO(i)]) / (2 * h),
                        (qdp[FPM_Q_BETA(i)] - qdm[FPM_Q_BETA(i)]) / (2 * h)};
        double an[4] = {drho, dbeta, drates[0], drates[1]};
        for (int k = 0; k < 4; k++)
          worst = fmax(worst, fabs(fd[k] - an[k]) / fmax(1.0, fabs(an[k])));
      }
      (void)n;
    }
    fpm_model_free(m);
  }
  print_message("IK and rate tangents: worst error %.3e\n", worst);
  assert_true(worst < 1e-6);
}

/* Input tangents against differences of fpm_inputs_eval. */
static void input_tangents(void **st)
{
  (void)st;
  uint64_t g = 5;
  double worst = 0.0;
  for (int id = 0; id < FPM_NDESIGN; id++) {
    fpm_params p;
    fpm_params_default(&p);
    p.v_max = 1e9; /* unsaturated here; saturation is checked below */
    if (!fpm_design_active(&p, (fpm_design_id)id))
      continue; /* a servo term that is off: no state, nothing to compare (h = 0) */
    fpm_model *m = make(3, FPM_KE_PAPER, &p);
    double v = fpm_design_get(&p, (fpm_design_id)id), h = 1e-6 * fabs(v);
    fpm_params pp = p, pm = p;
    fpm_design_set(&pp, (fpm_design_id)id, v + h);
    fpm_design_set(&pm, (fpm_design_id)id, v - h);
    fpm_model *mp = make(3, FPM_KE_PAPER, &pp), *mm = make(3, FPM_KE_PAPER, &pm);
    fpm_model_dot md;
    fpm_design_model_dot(m, (fpm_design_id)id, &md);
    double q[18], qd[18], dq[18], dqd[18], rd[3], rdd[3];
    for (int k = 0; k < 18; k++) {
      q[k] = 0.1 * urand(&g);
      qd[k] = urand(&g);
      dq[k] = dqd[k] = 0.0;
    }
    for (int i = 0; i < 3; i++) {
      rd[i] = 0.15 + 0.01 * urand(&g);
      rdd[i] = 0.1 * urand(&g);
    }
    fpm_inputs u, up, um;
    double dF[3], dV[3];
    fpm_inputs_eval(m, rd, rdd, q, qd, &u);
    fpm_inputs_eval(mp, rd, rdd, q, qd, &up);
    fpm_inputs_eval(mm, rd, rdd, q, qd, &um);
    fpm_inputs_tangent(m, rd, rdd, &u, q, qd, dq, dqd, &md, dF, dV);
    for (int i = 0; i < 3; i++) {
      worst =
        fmax(worst, fabs((up.F[i] - um.F[i]) / (2 * h) - dF[i]) / fmax(1.0, fabs(u.F[i] / v)));
      worst =
        fmax(worst, fabs((up.V[i] - um.V[i]) / (2 * h) - dV[i]) / fmax(1.0, fabs(u.V[i] / v)));
    }
    fpm_model_free(m);
    fpm_model_free(mp);
    fpm_model_free(mm);
  }
  /* State directions, and saturation freezes the voltage. */
  fpm_params p;
  fpm_params_default(&p);
  fpm_model *m = make(3, FPM_KE_PAPER, &p);
  fpm_model_dot md;
  memset(&md, 0, sizeof md);
  double q[18], qd[18], dq[18], dqd[18], rd[3] = {0.16, 0.14, 0.14}, rdd[3] = {0, 0, 0};
  for (int k = 0; k < 18; k++) {
    q[k] = 0.1 * urand(&g);
    qd[k] = 1e-3 * urand(&g);
    dq[k] = urand(&g);
    dqd[k] = urand(&g);
  }
  const double h = 1e-7;
  double qp[18], qm[18], qdp[18], qdm[18], dF[3], dV[3];
  for (int k = 0; k < 18; k++) {
    qp[k] = q[k] + h * dq[k];
    qm[k] = q[k] - h * dq[k];
    qdp[k] = qd[k] + h * dqd[k];
    qdm[k] = qd[k] - h * dqd[k];
  }
  fpm_inputs u, up, um;
  fpm_inputs_eval(m, rd, rdd, q, qd, &u);
  fpm_inputs_eval(m, rd, rdd, qp, qdp, &up);
  fpm_inputs_eval(m, rd, rdd, qm, qdm, &um);
  fpm_inputs_tangent(m, rd, rdd, &u, q, qd, dq, dqd, &md, dF, dV);
  for (int i = 0; i < 3; i++) {
    worst = fmax(worst, fabs((up.F[i] - um.F[i]) / (2 * h) - dF[i]) / fmax(1.0, fabs(dF[i])));
    worst = fmax(worst, fabs((up.V[i] - um.V[i]) / (2 * h) - dV[i]) / fmax(1.0, fabs(dV[i])));
  }
  for (int k = 0; k < 18; k++)
    qd[k] = 10.0; /* |V| far above 200 V: clamped */
  fpm_inputs_eval(m, rd, rdd, q, qd, &u);
  fpm_inputs_tangent(m, rd, rdd, &u, q, qd, dq, dqd, &md, dF, dV);
  for (int i = 0; i < 3; i++) {
    assert_true(u.saturated[i]);
    assert_true(dV[i] == 0.0);
  }
  fpm_model_free(m);
  print_message("input tangents: worst error %.3e\n", worst);
  assert_true(worst < 1e-6);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(chain_state_direction),
    cmocka_unit_test(chain_parameter_direction),
    cmocka_unit_test(kinematics_tangents),
    cmocka_unit_test(input_tangents),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
