/* test_dynamics.c — the terms of Lagrange's equations (18): constraint
 * Jacobian G and bias Ġq̇, mass matrix M (against the kinetic energy of
 * Eq. (16) integrated here over each link), velocity terms h = Ṁq̇ − ∂T/∂q,
 * elastic forces ∂V/∂q and the strain energy ½∫EI(w'')²dx.
 *
 * Every model is exercised with r = 0, 1, 3, 8 modes and, where it
 * matters, both kinetic energies (paper, full) and both γ kinds, at random
 * consistent states near home with nonzero η, η̇ and platform rates.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>

#include "model_test_util.h"

static const int RS[] = {0, 1, 3, 8};
#define NRS ((int)(sizeof RS / sizeof RS[0]))
#define STATES 4

/* Step of a directional difference along v: the largest coordinate moves
 * by 1e-5 of its typical size (eps^{1/3} ≈ 6e-6 balances truncation h² and
 * rounding eps/h). */
static double dir_step(int n, const double *v)
{
  double vmax = 0.0;
  for (int k = 0; k < n; k++)
    vmax = fmax(vmax, fabs(v[k]) / coord_scale(k));
  return 1e-5 / vmax;
}

typedef struct {
  const fpm_model *m;
  const double *q, *qd;
  int k; /* coordinate, or −1 for the direction qd */
} q_ctx;

static void shifted(const q_ctx *c, double s, double *qs)
{
  const int n = fpm_model_ncoords(c->m);
  memcpy(qs, c->q, sizeof(double) * n);
  if (c->k >= 0)
    qs[c->k] += s;
  else
    for (int j = 0; j < n; j++)
      qs[j] += s * c->qd[j];
}

/* ---- G and Ġq̇ ------------------------------------------------------------ */

static void gamma_fun(void *ctx, double s, double *out)
{
  double qs[NQ_MAX];
  shifted(ctx, s, qs);
  fpm_model_constraints(((q_ctx *)ctx)->m, qs, out);
}

static void gqd_fun(void *ctx, double s, double *out)
{
  const q_ctx *c = ctx;
  const int n = fpm_model_ncoords(c->m);
  double qs[NQ_MAX], G[6 * NQ_MAX];
  shifted(c, s, qs);
  fpm_model_constraint_jacobian(c->m, qs, G);
  for (int r = 0; r < 6; r++) {
    out[r] = 0.0;
    for (int j = 0; j < n; j++)
      out[r] += G[r * n + j] * c->qd[j];
  }
}

static void test_constraint_jacobian_bias(void **state)
{
  (void)state;
  worst wg = {"G vs central differences of Gamma", 0, 0};
  worst wb = {"Gdot qdot vs d/de [G(q + e qdot) qdot]", 0, 0};
  rng g = {0xb7e151628aed2a6bULL};
  for (int ri = 0; ri < NRS; ri++) {
    fpm_model *m = make_model(RS[ri], FPM_KE_PAPER, FPM_GAMMA_PAPER);
    const int n = fpm_model_ncoords(m);
    for (int st = 0; st < STATES; st++) {
      double q[NQ_MAX], qd[NQ_MAX], G[6 * NQ_MAX], d1[6], tol[6], b[6];
      random_state(m, &g, q, qd, NULL, NULL);
      fpm_model_constraint_jacobian(m, q, G);
      /* Γ sums terms of at most D + ρ + l + |w| + |X| + R < 1 m. */
      const double fs1[6] = {1, 1, 1, 1, 1, 1};
      for (int k = 0; k < n; k++) {
        q_ctx c = {m, q, qd, k};
        fd_derivative(gamma_fun, &c, 6, coord_step(k), fs1, d1, tol);
        for (int r = 0; r < 6; r++)
          CHECK_CLOSE(&wg, G[r * n + k], d1[r], tol[r]);
      }
      /* Ġq̇ = d/dε [G(q + εq̇) q̇] at ε = 0; G q̇ sums |G_rj q̇_j|. */
      double fs[6];
      for (int r = 0; r < 6; r++) {
        fs[r] = 0.0;
        for (int j = 0; j < n; j++)
          fs[r] += fabs(G[r * n + j] * qd[j]);
      }
      q_ctx c = {m, q, qd, -1};
      fd_derivative(gqd_fun, &c, 6, dir_step(n, qd), fs, d1, tol);
      fpm_model_constraint_bias(m, q, qd, b);
      for (int r = 0; r < 6; r++)
        CHECK_CLOSE(&wb, b[r], d1[r], tol[r]);
    }
    fpm_model_free(m);
  }
  worst_print(&wg);
  worst_print(&wb);
}

/* ---- kinetic energy by quadrature over the links ----------------------- */

/* T of Eq. (16): sliders, platform (I_p = m_p s²/12) and ½∫ρ_A|v|²dx over
 * each link with v the velocity of the point at x along link i,
 *   paper: |v|² = ρ̇² + (xβ̇ + ẇ)² + 2ρ̇(xβ̇ + ẇ) sin(α − β)   (as printed)
 *   full:  v = ρ̇ a + (xβ̇ + ẇ) n − w β̇ b,
 * w(x) = Σ η_j ψ_j(x/l) with ψ from Eq. (14).  *Tabs gets the same sum
 * with every velocity term in absolute value (the rounding scale). */
static double own_kinetic_energy(const fpm_model *m, const quad_rule *qr, const double *q,
                                 const double *qd, double *Tabs)
{
  const fpm_params *p = fpm_model_params(m);
  const int r = fpm_model_modes(m);
  const int full = p->kinetic_energy == FPM_KE_FULL;
  const double l = p->link_length, rhoA = p->density * p->width * p->thickness;
  const double Ip = p->platform_mass * p->platform_side * p->platform_side / 12.0;
  double T = 0.5 * p->platform_mass * (qd[6] * qd[6] + qd[7] * qd[7]) + 0.5 * Ip * qd[8] * qd[8];
  double Ta = T;
  double gam[FPM_MAX_MODES];
  for (int j = 0; j < r; j++)
    gam[j] = fpm_gamma(p->gamma, j + 1);
  for (int i = 0; i < 3; i++) {
    double al = p->rail_angle[i], be = q[FPM_Q_BETA(i)];
    double rd = qd[FPM_Q_RHO(i)], bd = qd[FPM_Q_BETA(i)];
    double a[2] = {cos(al), sin(al)}, b[2] = {cos(be), sin(be)}, nn[2] = {-sin(be), cos(be)};
    double link = 0.0, linka = 0.0;
    for (int k = 0; k < qr->n; k++) {
      double xi = qr->x[k], x = xi * l, w = 0.0, wd = 0.0, wa = 0.0, wda = 0.0;
      for (int j = 0; j < r; j++) {
        double d[4];
        ref_shape(gam[j], xi, d);
        w += q[FPM_Q_ETA(r, i, j)] * d[0];
        wd += qd[FPM_Q_ETA(r, i, j)] * d[0];
        wa += fabs(q[FPM_Q_ETA(r, i, j)] * d[0]);
        wda += fabs(qd[FPM_Q_ETA(r, i, j)] * d[0]);
      }
      double t = x * bd + wd, v2;
      if (full) {
        double v0 = rd * a[0] + t * nn[0] - w * bd * b[0];
        double v1 = rd * a[1] + t * nn[1] - w * bd * b[1];
        v2 = v0 * v0 + v1 * v1;
      } else {
        v2 = rd * rd + t * t + 2.0 * rd * t * sin(al - be);
      }
      double va = fabs(rd) + fabs(x * bd) + wda + wa * fabs(bd);
      link += qr->w[k] * v2;
      linka += qr->w[k] * va * va;
    }
    T += 0.5 * p->slider_mass * rd * rd + 0.5 * rhoA * l * link;
    Ta += 0.5 * p->slider_mass * rd * rd + 0.5 * rhoA * l * linka;
  }
  *Tabs = Ta;
  return T;
}

static double quad_form(int n, const double *M, const double *v, double *abs_out)
{
  double s = 0.0, sa = 0.0;
  for (int a = 0; a < n; a++)
    for (int b = 0; b < n; b++) {
      s += v[a] * M[a * n + b] * v[b];
      sa += fabs(v[a] * M[a * n + b] * v[b]);
    }
  if (abs_out) *abs_out = 0.5 * sa;
  return 0.5 * s;
}

static void test_mass_matrix(void **state)
{
  (void)state;
  static quad_rule qr;
  quad_default(&qr);
  worst wsym = {"M symmetry [/ max|M|]", 0, 0};
  worst wke = {"1/2 qd'Mqd vs own link quadrature of |v|^2 [/ Tabs]", 0, 0};
  worst wkf = {"fpm_model_kinetic_energy vs 1/2 qd'Mqd [/ Tabs]", 0, 0};
  worst wpl = {"platform block vs m_p, m_p s^2/12", 0, 0};
  double mincond = INFINITY;
  rng g = {0x3c6ef372fe94f82bULL};
  for (int gk = 0; gk < 2; gk++)
    for (int ke = 0; ke < 2; ke++)
      for (int ri = 0; ri < NRS; ri++) {
        fpm_params p;
        fpm_params_default(&p);
        p.modes = RS[ri];
        p.kinetic_energy = ke ? FPM_KE_FULL : FPM_KE_PAPER;
        p.gamma = gk ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER;
        fpm_model *m = make_model_p(&p);
        const int n = fpm_model_ncoords(m);
        for (int st = 0; st < STATES; st++) {
          double q[NQ_MAX], qd[NQ_MAX], M[NQ_MAX * NQ_MAX], L[NQ_MAX * NQ_MAX];
          random_state(m, &g, q, qd, NULL, NULL);
          fpm_model_mass_matrix(m, q, M);
          double mmax = 0.0;
          for (int k = 0; k < n * n; k++)
            mmax = fmax(mmax, fabs(M[k]));
          /* Both triangles come from the same products: a few eps at most. */
          for (int a = 0; a < n; a++)
            for (int b = 0; b < a; b++)
              CHECK_CLOSE(&wsym, M[a * n + b] / mmax, M[b * n + a] / mmax, 4.0 * EPS);
          CHECK_CLOSE(&wpl, M[6 * n + 6], p.platform_mass, 0.0);
          CHECK_CLOSE(&wpl, M[7 * n + 7], p.platform_mass, 0.0);
          CHECK_CLOSE(&wpl, M[8 * n + 8],
                      p.platform_mass * p.platform_side * p.platform_side / 12.0,
                      2.0 * EPS * M[8 * n + 8]);
          /* Positive definite: Cholesky succeeds; record the smallest
           * pivot ratio min L_kk² / max M_kk as a conditioning indicator. */
          memcpy(L, M, sizeof(double) * n * n);
          lapack_int info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', n, L, n);
          assert_int_equal(info, 0);
          for (int k = 0; k < n; k++)
            mincond = fmin(mincond, L[k * n + k] * L[k * n + k] / mmax);
          /* ½ q̇ᵀMq̇ against the independent quadrature: rounding of the
           * 640-node sum here and of the 128-node mode integrals of the
           * model, each ≲ N·eps relative to the absolute-value sum Tabs:
           * tolerance 1000·eps·Tabs ≈ 2.2e-13·Tabs. */
          double Tabs, Tq = quad_form(n, M, qd, NULL);
          double Town = own_kinetic_energy(m, &qr, q, qd, &Tabs);
          CHECK_CLOSE(&wke, Tq / Tabs, Town / Tabs, 1000.0 * EPS);
          /* The model's own T: the same products summed in another order. */
          double Tm = fpm_model_kinetic_energy(m, q, qd), Tqa;
          quad_form(n, M, qd, &Tqa);
          CHECK_CLOSE(&wkf, Tm / Tqa, Tq / Tqa, 4.0 * n * EPS);
        }
        fpm_model_free(m);
      }
  printf("  smallest Cholesky pivot L_kk^2 / max|M| = %.3e\n", mincond);
  worst_print(&wsym);
  worst_print(&wpl);
  worst_print(&wke);
  worst_print(&wkf);
}

/* ---- h = Ṁq̇ − ∂T/∂q ----------------------------------------------------- */

static void mqd_fun(void *ctx, double s, double *out)
{
  const q_ctx *c = ctx;
  const int n = fpm_model_ncoords(c->m);
  double qs[NQ_MAX], M[NQ_MAX * NQ_MAX];
  shifted(c, s, qs);
  fpm_model_mass_matrix(c->m, qs, M);
  for (int a = 0; a < n; a++) {
    out[a] = 0.0;
    for (int b = 0; b < n; b++)
      out[a] += M[a * n + b] * c->qd[b];
  }
}

static void t_fun(void *ctx, double s, double *out)
{
  const q_ctx *c = ctx;
  double qs[NQ_MAX];
  shifted(c, s, qs);
  out[0] = fpm_model_kinetic_energy(c->m, qs, c->qd);
}

static void test_velocity_terms(void **state)
{
  (void)state;
  worst wh = {"h vs Mdot qdot - dT/dq by central differences", 0, 0};
  rng g = {0xa4093822299f31d0ULL};
  for (int gk = 0; gk < 2; gk++)
    for (int ke = 0; ke < 2; ke++)
      for (int ri = 0; ri < NRS; ri++) {
        fpm_params p;
        fpm_params_default(&p);
        p.modes = RS[ri];
        p.kinetic_energy = ke ? FPM_KE_FULL : FPM_KE_PAPER;
        p.gamma = gk ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER;
        fpm_model *m = make_model_p(&p);
        const int n = fpm_model_ncoords(m);
        for (int st = 0; st < STATES; st++) {
          double q[NQ_MAX], qd[NQ_MAX], M[NQ_MAX * NQ_MAX], h[NQ_MAX];
          double mdq[NQ_MAX], tol1[NQ_MAX], fs[NQ_MAX], dT, tol2, Tabs;
          random_state(m, &g, q, qd, NULL, NULL);
          fpm_model_mass_matrix(m, q, M);
          quad_form(n, M, qd, &Tabs);
          for (int a = 0; a < n; a++) {
            fs[a] = 0.0;
            for (int b = 0; b < n; b++)
              fs[a] += fabs(M[a * n + b] * qd[b]);
          }
          /* Ṁq̇ = d/dε [M(q + εq̇)] q̇, rounding scale Σ_b |M_ab q̇_b|. */
          q_ctx c = {m, q, qd, -1};
          fd_derivative(mqd_fun, &c, n, dir_step(n, qd), fs, mdq, tol1);
          fpm_model_velocity_terms(m, q, qd, h);
          for (int k = 0; k < n; k++) {
            /* ∂T/∂q_k at fixed q̇, rounding scale Tabs. */
            q_ctx ck = {m, q, qd, k};
            fd_derivative(t_fun, &ck, 1, coord_step(k), &Tabs, &dT, &tol2);
            CHECK_CLOSE(&wh, h[k], mdq[k] - dT, tol1[k] + tol2);
          }
        }
        fpm_model_free(m);
      }
  worst_print(&wh);
}

/* ---- elastic forces and strain energy ----------------------------------- */

static void v_fun(void *ctx, double s, double *out)
{
  const q_ctx *c = ctx;
  double qs[NQ_MAX];
  shifted(c, s, qs);
  out[0] = fpm_model_strain_energy(c->m, qs);
}

static void test_elastic(void **state)
{
  (void)state;
  static quad_rule qr;
  quad_default(&qr);
  worst wk = {"dV/dq vs central differences of V", 0, 0};
  worst wv = {"V vs own 1/2 int EI (w'')^2 dx [/ Vabs]", 0, 0};
  worst wc = {"link EI, rho_A l vs E b h^3/12, density b h l [rel]", 0, 0};
  rng g = {0x082efa98ec4e6c89ULL};
  for (int gk = 0; gk < 2; gk++)
    for (int ri = 0; ri < NRS; ri++) {
      const int r = RS[ri];
      fpm_model *m = make_model(r, FPM_KE_PAPER, gk ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER);
      const fpm_params *p = fpm_model_params(m);
      const int n = fpm_model_ncoords(m);
      const double l = p->link_length;
      const double EI = p->youngs_modulus * p->width * pow(p->thickness, 3) / 12.0;
      CHECK_CLOSE(&wc, fpm_model_link_EI(m) / EI, 1.0, 4.0 * EPS);
      CHECK_CLOSE(&wc, fpm_model_link_mass(m) / (p->density * p->width * p->thickness * l), 1.0,
                  4.0 * EPS);
      for (int st = 0; st < STATES; st++) {
        double q[NQ_MAX], qd[NQ_MAX], k[NQ_MAX];
        random_state(m, &g, q, qd, NULL, NULL);
        fpm_model_elastic_forces(m, q, k);
        /* Own V and its rounding scale Vabs = ½(EI/l³)∫(Σ|η_j ψ_j''|)² dξ. */
        double V = 0.0, Vabs = 0.0;
        for (int i = 0; i < 3; i++)
          for (int t = 0; t < qr.n; t++) {
            double w2 = 0.0, w2a = 0.0;
            for (int j = 0; j < r; j++) {
              double d[4];
              ref_shape(fpm_gamma(p->gamma, j + 1), qr.x[t], d);
              w2 += q[FPM_Q_ETA(r, i, j)] * d[2]; /* l²·w'' */
              w2a += fabs(q[FPM_Q_ETA(r, i, j)] * d[2]);
            }
            V += qr.w[t] * w2 * w2;
            Vabs += qr.w[t] * w2a * w2a;
          }
        V *= 0.5 * EI / (l * l * l); /* w'' = (1/l²) d²w/dξ², dx = l dξ */
        Vabs *= 0.5 * EI / (l * l * l);
        double Vm = fpm_model_strain_energy(m, q);
        /* 640 + 128 node sums and shape values (as for M̂, K̂):
         * 1500·eps·Vabs. */
        if (r > 0)
          CHECK_CLOSE(&wv, Vm / Vabs, V / Vabs, 1500.0 * EPS);
        else
          assert_true(Vm == 0.0);
        for (int c = 0; c < n; c++) {
          /* V is quadratic in η: the central difference has no truncation
           * error (the estimated f''' is rounding noise), only rounding of
           * V at scale Vabs. */
          q_ctx cc = {m, q, qd, c};
          double d1, tol;
          fd_derivative(v_fun, &cc, 1, coord_step(c), &Vabs, &d1, &tol);
          if (c < 9) assert_true(k[c] == 0.0);
          CHECK_CLOSE(&wk, k[c], d1, tol);
        }
      }
      fpm_model_free(m);
    }
  worst_print(&wc);
  worst_print(&wv);
  worst_print(&wk);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_constraint_jacobian_bias),
    cmocka_unit_test(test_mass_matrix),
    cmocka_unit_test(test_velocity_terms),
    cmocka_unit_test(test_elastic),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
