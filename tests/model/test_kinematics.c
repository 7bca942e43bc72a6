/* test_kinematics.c — inverse kinematics, Eq. (7), against the forward
 * loop-closure equations (3)–(6) written out here; its failure modes; and
 * fpm_model_complete_state (the embedded formulation's q, q̇ from X_p, η).
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>

#include "model_test_util.h"

/* Eqs. (3)–(6) for chain i: the two expressions of C_i, from the chain
 * (A_i = −D a_i, Eqs. 3–4) and from the platform (Eqs. 5–6 with
 * (x'_ci, y'_ci) = R (cos φ_i, sin φ_i)); returns their difference. */
static void loop_closure(const fpm_params *p, int i, double rho, double beta, double w,
                         const double X[3], double out[2])
{
  double R = p->platform_side / sqrt(3.0), al = p->rail_angle[i], l = p->link_length;
  double xa = -p->rail_offset * cos(al), ya = -p->rail_offset * sin(al);
  double xc = xa + rho * cos(al) + l * cos(beta) - w * sin(beta);
  double yc = ya + rho * sin(al) + l * sin(beta) + w * cos(beta);
  double xcp = R * cos(p->vertex_angle[i]), ycp = R * sin(p->vertex_angle[i]);
  double xc2 = X[0] + xcp * cos(X[2]) - ycp * sin(X[2]);
  double yc2 = X[1] + xcp * sin(X[2]) + ycp * cos(X[2]);
  out[0] = xc - xc2;
  out[1] = yc - yc2;
}

/* M_i and S_i of Eq. (7). */
static void ms_of(const fpm_params *p, int i, const double X[3], double *M, double *S)
{
  double R = p->platform_side / sqrt(3.0), al = p->rail_angle[i];
  double th = p->vertex_angle[i] + X[2];
  double dx = X[0] + R * cos(th) + p->rail_offset * cos(al);
  double dy = X[1] + R * sin(th) + p->rail_offset * sin(al);
  *M = dx * cos(al) + dy * sin(al);
  *S = dx * sin(al) - dy * cos(al);
}

/* Every length in the loop is ≤ D + ρ + l + |w| + |X| + R < 1 m; each
 * side of (3)–(6) is about 8 roundings of such terms, and ρ, β inherit a
 * few more from Eq. (7): 16·eps·1 m ≈ 3.6e-15 m. */
#define LOOP_TOL (16.0 * EPS * 1.0)

static void test_ik_forward(void **state)
{
  (void)state;
  worst wg = {"IK: |Gamma| from fpm_model_constraints [m]", 0, 0};
  worst wl = {"IK: Eqs. (3)-(6) residual [m]", 0, 0};
  worst wb = {"IK: rho vs own M - sqrt(l^2 + w^2 - S^2) [m]", 0, 0};
  worst wo = {"IK: other root M + sqrt(...) also closes the loop [m]", 0, 0};
  rng g = {0x9e3779b97f4a7c15ULL};
  const int rs[] = {0, 1, 3, 8};
  for (size_t ri = 0; ri < sizeof rs / sizeof rs[0]; ri++) {
    const int r = rs[ri];
    fpm_model *m = make_model(r, FPM_KE_PAPER, FPM_GAMMA_PAPER);
    const fpm_params *p = fpm_model_params(m);
    for (int trial = 0; trial < 100; trial++) {
      double X[3] = {rng_uniform(&g, -0.02, 0.02), rng_uniform(&g, -0.02, 0.02),
                     (10.0 + rng_uniform(&g, -10.0, 10.0)) * DEG};
      double w[3], rho[3], beta[3], q[NQ_MAX];
      for (int i = 0; i < 3; i++)
        w[i] = r > 0 ? rng_uniform(&g, -5e-3, 5e-3) : 0.0;
      fpm_error e;
      assert_int_equal(fpm_model_inverse_kinematics(m, X, w, rho, beta, &e), FPM_OK);
      /* q with Σ_j η_ij = w_i: random split, last mode takes the rest. */
      for (int i = 0; i < 3; i++) {
        q[FPM_Q_RHO(i)] = rho[i];
        q[FPM_Q_BETA(i)] = beta[i];
        double rest = w[i];
        for (int j = 0; j < r - 1; j++) {
          q[FPM_Q_ETA(r, i, j)] = rng_uniform(&g, -2e-3, 2e-3);
          rest -= q[FPM_Q_ETA(r, i, j)];
        }
        if (r > 0) q[FPM_Q_ETA(r, i, r - 1)] = rest;
      }
      memcpy(q + 6, X, sizeof X);
      double gam[6];
      fpm_model_constraints(m, q, gam);
      for (int k = 0; k < 6; k++)
        CHECK_CLOSE(&wg, gam[k], 0.0, LOOP_TOL);
      for (int i = 0; i < 3; i++) {
        double res[2], M, S;
        loop_closure(p, i, rho[i], beta[i], w[i], X, res);
        CHECK_CLOSE(&wl, res[0], 0.0, LOOP_TOL);
        CHECK_CLOSE(&wl, res[1], 0.0, LOOP_TOL);
        /* The branch: ρ = M − √(l² + w² − S²), the smaller root. */
        ms_of(p, i, X, &M, &S);
        double sq = sqrt(p->link_length * p->link_length + w[i] * w[i] - S * S);
        CHECK_CLOSE(&wb, rho[i], M - sq, LOOP_TOL);
        assert_true(sq > 0.05); /* well away from the double root near home */
        /* The other root closes the loop too (so the choice is a real one),
         * with (l, w) rotated by β to d − ρa. */
        double rho2 = M + sq, al = p->rail_angle[i], R = p->platform_side / sqrt(3.0);
        double th = p->vertex_angle[i] + X[2];
        double dx = X[0] + R * cos(th) + p->rail_offset * cos(al) - rho2 * cos(al);
        double dy = X[1] + R * sin(th) + p->rail_offset * sin(al) - rho2 * sin(al);
        double beta2 = atan2(dy, dx) - atan2(w[i], p->link_length);
        loop_closure(p, i, rho2, beta2, w[i], X, res);
        CHECK_CLOSE(&wo, res[0], 0.0, LOOP_TOL);
        CHECK_CLOSE(&wo, res[1], 0.0, LOOP_TOL);
        assert_true(rho[i] < rho2);
      }
    }
    fpm_model_free(m);
  }
  worst_print(&wg);
  worst_print(&wl);
  worst_print(&wb);
  worst_print(&wo);
}

static void test_ik_home(void **state)
{
  (void)state;
  fpm_model *m = make_model(3, FPM_KE_PAPER, FPM_GAMMA_PAPER);
  const fpm_params *p = fpm_model_params(m);
  double X[3] = {p->home_x, p->home_y, p->home_phi}, w[3] = {0, 0, 0}, rho[3], beta[3];
  assert_true(X[0] == 0.0 && X[1] == 0.0 && fabs(X[2] - 10.0 * DEG) < 1e-15);
  assert_int_equal(fpm_model_inverse_kinematics(m, X, w, rho, beta, NULL), FPM_OK);
  for (int i = 0; i < 3; i++) {
    printf("  home: rho_%d = %.9f m, beta_%d = %.6f deg\n", i + 1, rho[i], i + 1, beta[i] / DEG);
    assert_true(rho[i] >= 0.0 && rho[i] <= p->rail_stroke);
  }
  /* fpm_model_desired_sliders at t = 0 is the same rigid IK at home. */
  double rd[3], rdd[3];
  assert_int_equal(fpm_model_desired_sliders(m, 0.0, rd, rdd, NULL), FPM_OK);
  for (int i = 0; i < 3; i++) {
    assert_true(rd[i] == rho[i]);
    assert_true(rdd[i] == 0.0); /* the move starts at rest */
  }
  fpm_model_free(m);
}

static void test_ik_failures(void **state)
{
  (void)state;
  fpm_model *m = make_model(3, FPM_KE_PAPER, FPM_GAMMA_PAPER);
  const fpm_params *p = fpm_model_params(m);
  const double l = p->link_length;

  /* x = 0.5 m: some chain has S² > l² + w². The chains are tried in order,
   * so the error names the first such chain. */
  double X[3] = {0.5, 0.0, 10.0 * DEG}, w[3] = {0, 0, 0}, rho[3], beta[3];
  int first = 0;
  for (int i = 0; i < 3 && !first; i++) {
    double M, S;
    ms_of(p, i, X, &M, &S);
    if (l * l - S * S < 0.0) first = i + 1;
  }
  assert_true(first > 0);
  fpm_error e;
  fpm_error_clear(&e);
  assert_int_equal(fpm_model_inverse_kinematics(m, X, w, rho, beta, &e), FPM_ERR_NO_IK_ROOT);
  printf("  no root: %s\n", e.msg);
  assert_int_equal(e.status, FPM_ERR_NO_IK_ROOT);
  assert_int_equal(e.chain, first);
  char needle[32];
  snprintf(needle, sizeof needle, "chain %d", first);
  assert_non_null(strstr(e.msg, needle));
  assert_int_equal(fpm_model_inverse_kinematics(m, X, w, rho, beta, NULL), FPM_ERR_NO_IK_ROOT);

  /* complete_state reports the same. */
  double z[3 + 9] = {0.5, 0.0, 10.0 * DEG}, q[NQ_MAX];
  fpm_error_clear(&e);
  assert_int_equal(fpm_model_complete_state(m, z, NULL, q, NULL, &e), FPM_ERR_NO_IK_ROOT);
  assert_int_equal(e.chain, first);

  /* Tip deflection alone can remove the root: |S| = l at home with w = 0
   * is a double root; move the platform so that chain 1 has S = l(1 − 1e-14):
   * √(l² − S²) ≈ l·1.4e-7 < 1e-6·l, reported as singular, not as a root. */
  double M, S, Xs[3] = {0.0, 0.0, 10.0 * DEG};
  const double al = p->rail_angle[0];
  ms_of(p, 0, Xs, &M, &S);
  double shift = l * (1.0 - 1e-14) - S; /* S grows by δ along (sin α, −cos α) */
  Xs[0] += shift * sin(al);
  Xs[1] -= shift * cos(al);
  ms_of(p, 0, Xs, &M, &S);
  printf("  near-double root: l - S = %.3e m\n", l - S);
  assert_true(S < l && l - S < 1e-14);
  fpm_error_clear(&e);
  assert_int_equal(fpm_model_inverse_kinematics(m, Xs, w, rho, beta, &e), FPM_ERR_SINGULAR);
  printf("  singular: %s\n", e.msg);
  assert_int_equal(e.chain, 1);
  assert_non_null(strstr(e.msg, "chain 1"));
  /* … and with a tip deflection the root is real and simple again. */
  double ws[3] = {1e-3, 0, 0};
  fpm_status st = fpm_model_inverse_kinematics(m, Xs, ws, rho, beta, &e);
  assert_true(st == FPM_OK || e.chain != 1);
  fpm_model_free(m);
}

/* ---- complete_state ---------------------------------------------------- */

typedef struct {
  const fpm_model *m;
  const double *z, *zd;
} path_ctx;

static void path_fun(void *ctx, double t, double *out)
{
  const path_ctx *c = ctx;
  const int nz = 3 + 3 * fpm_model_modes(c->m);
  double z[NQ_MAX];
  for (int k = 0; k < nz; k++)
    z[k] = c->z[k] + t * c->zd[k];
  assert_int_equal(fpm_model_complete_state(c->m, z, NULL, out, NULL, NULL), FPM_OK);
}

/* A NULL zdot means at rest: q̇ comes back zero (and q as with rates). */
static void test_complete_state_at_rest(void **state)
{
  (void)state;
  fpm_params p;
  fpm_params_default(&p);
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  double z[12] = {1e-3, -2e-3, 10.0 * FPM_PI / 180.0, 1e-4, 0, 0, 0, 2e-4, 0, 0, 0, -1e-4};
  double zd[12] = {0}, q1[18], qd1[18], q2[18], qd2[18];
  assert_int_equal(fpm_model_complete_state(m, z, NULL, q1, qd1, &e), FPM_OK);
  assert_int_equal(fpm_model_complete_state(m, z, zd, q2, qd2, &e), FPM_OK);
  for (int k = 0; k < 18; k++) {
    assert_true(q1[k] == q2[k]);
    assert_true(qd1[k] == 0.0 && qd2[k] == 0.0);
  }
  fpm_model_free(m);
}

static void test_complete_state(void **state)
{
  (void)state;
  worst wv = {"complete_state: |G qdot| [m/s]", 0, 0};
  worst wd = {"complete_state: qdot vs central difference of q(z0 + t zd)", 0, 0};
  worst wq = {"complete_state: |Gamma(q)| [m]", 0, 0};
  rng g = {0x243f6a8885a308d3ULL};
  const int rs[] = {0, 1, 3, 8};
  for (size_t ri = 0; ri < sizeof rs / sizeof rs[0]; ri++) {
    fpm_model *m = make_model(rs[ri], FPM_KE_PAPER, FPM_GAMMA_PAPER);
    const int n = fpm_model_ncoords(m);
    for (int trial = 0; trial < 20; trial++) {
      double q[NQ_MAX], qd[NQ_MAX], z[NQ_MAX], zd[NQ_MAX], G[6 * NQ_MAX], gam[6];
      random_state(m, &g, q, qd, z, zd);
      /* X_p, η and their rates are copied through. */
      for (int k = 6; k < n; k++) {
        assert_true(q[k] == z[k - 6]);
        assert_true(qd[k] == zd[k - 6]);
      }
      fpm_model_constraints(m, q, gam);
      for (int k = 0; k < 6; k++)
        CHECK_CLOSE(&wq, gam[k], 0.0, LOOP_TOL);
      /* G q̇ = 0: a sum of n products of size |G_kj q̇_j|, each rounded a few
       * times, and q̇ itself from a 2×2 solve (a few eps relative): 16·eps
       * times Σ_j |G_kj q̇_j|. */
      fpm_model_constraint_jacobian(m, q, G);
      for (int k = 0; k < 6; k++) {
        double s = 0.0, sa = 0.0;
        for (int j = 0; j < n; j++) {
          s += G[k * n + j] * qd[j];
          sa += fabs(G[k * n + j] * qd[j]);
        }
        CHECK_CLOSE(&wv, s, 0.0, 16.0 * EPS * sa);
      }
      /* q(t) along z(t) = z0 + t ż: step h with h·max|ż_k|/scale_k = 1e-5.
       * Rounding of q: ρ from terms ≤ 1 m, β an angle ≤ π (scale 4), X_p
       * and η are exact copies of z (scale |z| + |ż|h). */
      double vmax = 0.0;
      for (int k = 0; k < 3 + 3 * rs[ri]; k++)
        vmax = fmax(vmax, fabs(zd[k]) / coord_scale(k + 6));
      double h = 1e-5 / vmax, fs[NQ_MAX], d1[NQ_MAX], tol[NQ_MAX];
      for (int k = 0; k < n; k++)
        fs[k] = k < 3 ? 1.0 : k < 6 ? 4.0 : fabs(q[k]) + fabs(qd[k]) * h;
      path_ctx c = {m, z, zd};
      fd_derivative(path_fun, &c, n, h, fs, d1, tol);
      for (int k = 0; k < n; k++)
        CHECK_CLOSE(&wd, qd[k], d1[k], tol[k]);
    }
    fpm_model_free(m);
  }
  worst_print(&wq);
  worst_print(&wv);
  worst_print(&wd);
}

/* fpm_model_same_desired_pose: where it says the same, the pose, its rate
 * and the slider references are the same bits (so fpm_reference_at may
 * keep them); where the platform moves, it says otherwise. */
static void test_same_desired_pose(void **state)
{
  (void)state;
  fpm_model *m = make_model(3, FPM_KE_PAPER, FPM_GAMMA_PAPER);
  const double T = fpm_model_params(m)->duration;
  const double ts[] = {-1e-3,   0.0,     1e-12, 0.5 * T, T * (1.0 - 1e-12), T, T * (1.0 + 1e-15),
                       5.0 * T, 10.0 * T};
  const int n = (int)(sizeof ts / sizeof ts[0]);
  int same = 0;
  for (int a = 0; a < n; a++)
    for (int b = 0; b < n; b++) {
      if (!fpm_model_same_desired_pose(m, ts[a], ts[b])) continue;
      double X1[3], V1[3], X2[3], V2[3], r1[3], rd1[3], r2[3], rd2[3];
      fpm_model_desired_pose(m, ts[a], X1, V1);
      fpm_model_desired_pose(m, ts[b], X2, V2);
      assert_memory_equal(X1, X2, sizeof X1);
      assert_memory_equal(V1, V2, sizeof V1);
      assert_int_equal(fpm_model_desired_sliders(m, ts[a], r1, rd1, NULL), FPM_OK);
      assert_int_equal(fpm_model_desired_sliders(m, ts[b], r2, rd2, NULL), FPM_OK);
      assert_memory_equal(r1, r2, sizeof r1);
      assert_memory_equal(rd1, rd2, sizeof rd1);
      same++;
    }
  /* the pairs said the same: each t with itself, {-1e-3, 0} and the 4 at
   * or after T, both ways */
  assert_int_equal(same, n + 2 + 4 * 3);
  assert_true(fpm_model_same_desired_pose(m, T, 10.0 * T));
  assert_false(fpm_model_same_desired_pose(m, 0.0, 1e-12));
  assert_false(fpm_model_same_desired_pose(m, 0.5 * T, T));
  assert_false(fpm_model_same_desired_pose(m, T * (1.0 - 1e-12), T));
  fpm_model_free(m);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_ik_forward),        cmocka_unit_test(test_ik_home),
    cmocka_unit_test(test_same_desired_pose), cmocka_unit_test(test_ik_failures),
    cmocka_unit_test(test_complete_state),    cmocka_unit_test(test_complete_state_at_rest),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
