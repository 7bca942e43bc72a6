/* test_inputs.c — the move and the inputs: desired pose, Eq. (35); desired
 * sliders (rigid IK, Eqs. 7 and 9); PD forces, Eq. (31) with the corrected
 * sign; L-type PZT voltages, Eq. (32), with saturation; their generalized
 * forces, Eqs. (25) and (33), and power.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>

#include "model_test_util.h"

/* ---- Eq. (35) ------------------------------------------------------------ */

static void own_pose(const fpm_params *p, double t, double X[3], double Xd[3])
{
  double s = 0.0, sd = 0.0, tf = p->duration, xf = p->stroke;
  if (t >= tf) {
    s = xf;
  } else if (t > 0.0) {
    s = xf * t / tf - xf / (2.0 * FPM_PI) * sin(2.0 * FPM_PI * t / tf);
    sd = xf / tf * (1.0 - cos(2.0 * FPM_PI * t / tf));
  }
  X[0] = p->home_x + s * cos(p->direction);
  X[1] = p->home_y + s * sin(p->direction);
  X[2] = p->home_phi;
  Xd[0] = sd * cos(p->direction);
  Xd[1] = sd * sin(p->direction);
  Xd[2] = 0.0;
}

typedef struct {
  const fpm_model *m;
  double t;
} t_ctx;

static void pose_fun(void *ctx, double s, double *out)
{
  const t_ctx *c = ctx;
  double Xd[3];
  fpm_model_desired_pose(c->m, c->t + s, out, Xd);
}

static void test_desired_pose(void **state)
{
  (void)state;
  worst wp = {"desired pose vs Eq. (35) [m, m/s]", 0, 0};
  worst wfd = {"desired pose: Xdot vs central difference of X", 0, 0};
  const double dirs[] = {0.0, 30.0, 90.0, -135.0};
  for (size_t di = 0; di < sizeof dirs / sizeof dirs[0]; di++) {
    fpm_params p;
    fpm_params_default(&p);
    p.direction = dirs[di] * DEG;
    fpm_model *m = make_model_p(&p);
    const double tf = p.duration, xf = p.stroke;
    /* Values: the same few operations on terms ≤ x_f (positions) and
     * ≤ 2x_f/t_f (rates), home offsets 0: 8·eps times those. */
    for (int k = -5; k <= 30; k++) {
      double t = k * tf / 20.0, X[3], Xd[3], Xo[3], Xdo[3];
      fpm_model_desired_pose(m, t, X, Xd);
      own_pose(&p, t, Xo, Xdo);
      for (int c = 0; c < 3; c++) {
        CHECK_CLOSE(&wp, X[c], Xo[c], 8.0 * EPS * (xf + fabs(Xo[c])));
        CHECK_CLOSE(&wp, Xd[c], Xdo[c], 8.0 * EPS * 2.0 * xf / tf);
      }
      /* The move is along (cos d, sin d), of length x(t) ∈ [0, x_f]. */
      double s = hypot(X[0] - p.home_x, X[1] - p.home_y);
      assert_true(s <= xf * (1.0 + 4.0 * EPS));
      assert_true(fabs((X[0] - p.home_x) * sin(p.direction) -
                       (X[1] - p.home_y) * cos(p.direction)) <= 4.0 * EPS * xf);
      assert_true(X[2] == p.home_phi && Xd[2] == 0.0);
      if (t > 0.0 && t < tf) {
        /* x''' ≤ x_f (2π/t_f)³/(2π) ≈ 7.9e4 m/s³; h = 1e-6 s, H = 1e-4 s
         * keeps t ± 2H inside (0, t_f) except near the ends. */
        if (t < 2.1e-4 || t > tf - 2.1e-4) continue;
        t_ctx c = {m, t};
        double fs[3] = {xf, xf, 1.0}, d1[3], tol[3];
        fd_derivative(pose_fun, &c, 3, 1e-6, fs, d1, tol);
        for (int k2 = 0; k2 < 3; k2++)
          CHECK_CLOSE(&wfd, Xd[k2], d1[k2], tol[k2]);
      }
    }
    /* Ends: at rest at 0 and t_f, x(t_f) = x_f, constant afterwards. */
    double X0[3], Xd0[3], Xf[3], Xdf[3], Xa[3], Xda[3];
    fpm_model_desired_pose(m, 0.0, X0, Xd0);
    fpm_model_desired_pose(m, tf, Xf, Xdf);
    assert_true(X0[0] == p.home_x && X0[1] == p.home_y);
    assert_true(Xd0[0] == 0.0 && Xd0[1] == 0.0);
    CHECK_CLOSE(&wp, hypot(Xf[0] - p.home_x, Xf[1] - p.home_y), xf, 4.0 * EPS * xf);
    assert_true(fabs(Xdf[0]) <= 8.0 * EPS * xf / tf && fabs(Xdf[1]) <= 8.0 * EPS * xf / tf);
    for (int k = 1; k <= 5; k++) {
      fpm_model_desired_pose(m, tf * (1.0 + 0.7 * k), Xa, Xda);
      for (int c = 0; c < 3; c++) {
        assert_true(Xa[c] == Xf[c]);
        assert_true(Xda[c] == 0.0);
      }
    }
    /* Just inside t_f the rate is already ~0: ẋ(t_f − δ) ≈ x_f/t_f·(2πδ/t_f)²/2. */
    fpm_model_desired_pose(m, tf * (1.0 - 1e-4), Xa, Xda);
    assert_true(hypot(Xda[0], Xda[1]) <= xf / tf * 1e-6);
    fpm_model_free(m);
  }
  worst_print(&wp);
  worst_print(&wfd);
}

/* ---- desired sliders ------------------------------------------------------ */

static void rho_fun(void *ctx, double s, double *out)
{
  const t_ctx *c = ctx;
  double rd[3];
  assert_int_equal(fpm_model_desired_sliders(c->m, c->t + s, out, rd, NULL), FPM_OK);
}

static void test_desired_sliders(void **state)
{
  (void)state;
  worst wfd = {"rho_d dot vs central difference of rho_d(t) [m/s]", 0, 0};
  worst wik = {"rho_d vs IK of the desired pose, w = 0 [m]", 0, 0};
  worst we9 = {"rho_d dot vs Eq. (9): (v_C . b)/(a . b) [m/s]", 0, 0};
  const double dirs[] = {0.0, 90.0};
  for (size_t di = 0; di < 2; di++) {
    fpm_params p;
    fpm_params_default(&p);
    p.direction = dirs[di] * DEG;
    fpm_model *m = make_model_p(&p);
    const double tf = p.duration, R = fpm_model_circumradius(m);
    for (int k = 0; k <= 24; k++) {
      double t = (k - 2) * tf / 20.0, rho[3], rd[3], X[3], Xd[3], w0[3] = {0, 0, 0};
      double rho_ik[3], beta[3];
      assert_int_equal(fpm_model_desired_sliders(m, t, rho, rd, NULL), FPM_OK);
      fpm_model_desired_pose(m, t, X, Xd);
      assert_int_equal(fpm_model_inverse_kinematics(m, X, w0, rho_ik, beta, NULL), FPM_OK);
      for (int i = 0; i < 3; i++) {
        CHECK_CLOSE(&wik, rho[i], rho_ik[i], 0.0); /* the same computation */
        /* Eq. (9) (valid for w = 0): dot the velocity loop
         * v_C = ρ̇ a + l β̇ n with b. */
        double th = p.vertex_angle[i] + X[2];
        double vc[2] = {Xd[0] - Xd[2] * R * sin(th), Xd[1] + Xd[2] * R * cos(th)};
        double b[2] = {cos(beta[i]), sin(beta[i])};
        double ab = cos(p.rail_angle[i]) * b[0] + sin(p.rail_angle[i]) * b[1];
        double e9 = (vc[0] * b[0] + vc[1] * b[1]) / ab;
        /* A 2×2 solve vs a dot product: a few eps of |v_C|/|a·b|. */
        CHECK_CLOSE(&we9, rd[i], e9, 16.0 * EPS * hypot(vc[0], vc[1]) / fabs(ab));
        if (t <= 0.0 || t >= tf) assert_true(rd[i] == 0.0);
      }
      if (t > 2.1e-5 && t < tf - 2.1e-5) {
        /* ρ_d''' ≲ |∂ρ/∂x|·x''' ≈ 2·7.9e4 m/s³ and ρ_d is computed from
         * terms ≤ 1 m: h = 1e-7 s is near (3 eps/|ρ'''|)^{1/3}; H = 1e-5 s
         * keeps t ± 2H inside the move. */
        t_ctx c = {m, t};
        double fs[3] = {1, 1, 1}, d1[3], tol[3];
        fd_derivative(rho_fun, &c, 3, 1e-7, fs, d1, tol);
        for (int i = 0; i < 3; i++)
          CHECK_CLOSE(&wfd, rd[i], d1[i], tol[i]);
      }
    }
    fpm_model_free(m);
  }
  worst_print(&wik);
  worst_print(&we9);
  worst_print(&wfd);
}

/* ---- PD ----------------------------------------------------------------- */

static void test_pd(void **state)
{
  (void)state;
  worst wf = {"PD force vs k_p(rho_d - rho) + k_d(rhodot_d - rhodot) [N]", 0, 0};
  fpm_model *m = make_model(3, FPM_KE_PAPER, FPM_GAMMA_PAPER);
  const fpm_params *p = fpm_model_params(m);
  const double ts[] = {0.0, 0.003, 0.0075, 0.02};
  for (size_t ti = 0; ti < sizeof ts / sizeof ts[0]; ti++) {
    double t = ts[ti], rho_d[3], rd_d[3], q[NQ_MAX], qd[NQ_MAX] = {0};
    fpm_inputs u;
    fpm_error e;
    assert_int_equal(fpm_model_desired_sliders(m, t, rho_d, rd_d, NULL), FPM_OK);
    /* Home geometry with sliders offset from their targets:
     * chain 1 behind (ρ < ρ_d), chain 2 ahead, chain 3 on target but
     * moving backwards relative to ρ̇_d. */
    double z[NQ_MAX] = {p->home_x, p->home_y, p->home_phi};
    assert_int_equal(fpm_model_complete_state(m, z, NULL, q, NULL, NULL), FPM_OK);
    const double drho[3] = {-1e-3, 2e-3, 0.0}, drd[3] = {0.0, 0.0, -0.01};
    for (int i = 0; i < 3; i++) {
      q[FPM_Q_RHO(i)] = rho_d[i] + drho[i];
      qd[FPM_Q_RHO(i)] = rd_d[i] + drd[i];
    }
    assert_int_equal(fpm_model_inputs(m, t, q, qd, &u, &e), FPM_OK);
    double Q[NQ_MAX];
    fpm_model_generalized_forces(m, &u, Q);
    for (int i = 0; i < 3; i++) {
      double F = p->kp * (rho_d[i] - q[FPM_Q_RHO(i)]) + p->kd * (rd_d[i] - qd[FPM_Q_RHO(i)]);
      /* Two differences of nearly equal numbers ≤ 1 m, 1 m/s: 8·eps times
       * k_p·(|ρ_d| + |ρ|) + k_d·(|ρ̇_d| + |ρ̇|). */
      double sc = p->kp * (fabs(rho_d[i]) + fabs(q[FPM_Q_RHO(i)])) +
        p->kd * (fabs(rd_d[i]) + fabs(qd[FPM_Q_RHO(i)]));
      CHECK_CLOSE(&wf, u.F[i], F, 8.0 * EPS * sc);
      CHECK_CLOSE(&wf, Q[FPM_Q_RHO(i)], u.F[i], 0.0); /* Eq. (25) */
      assert_true(Q[FPM_Q_BETA(i)] == 0.0);
    }
    for (int k = 6; k < 9; k++)
      assert_true(Q[k] == 0.0);
    /* Corrected sign: the slider behind its target is pushed forward. */
    assert_true(u.F[0] > 0.0);
    assert_true(u.F[1] < 0.0);
    assert_true(u.F[2] > 0.0);
    CHECK_CLOSE(&wf, u.F[0], p->kp * 1e-3, 8.0 * EPS * p->kp);
  }
  fpm_model_free(m);
  worst_print(&wf);
}

/* ---- PZT ------------------------------------------------------------------ */

/* Δψ_j = ψ_j(a2/l) − ψ_j(a1/l) and Δψ'_j = (dψ_j/dξ(a2/l) − dψ_j/dξ(a1/l))/l
 * from fpm_shape; sc, scd get |ψ(a2)| + |ψ(a1)| and (|ψ'(a2)| + |ψ'(a1)|)
 * (the rounding scales of the differences). */
static void patch_diffs(const fpm_params *p, int r, double *dpsi, double *ddpsi, double *sc,
                        double *scd)
{
  const double l = p->link_length;
  for (int j = 0; j < r; j++) {
    double d1[4], d2[4], g = fpm_gamma(p->gamma, j + 1);
    fpm_shape(g, p->a1 / l, d1);
    fpm_shape(g, p->a2 / l, d2);
    dpsi[j] = d2[0] - d1[0];
    ddpsi[j] = (d2[1] - d1[1]) / l;
    sc[j] = fabs(d2[0]) + fabs(d1[0]);
    scd[j] = (fabs(d2[1]) + fabs(d1[1])) / l;
  }
}

static void test_pzt(void **state)
{
  (void)state;
  worst wv = {"PZT voltage vs -k_f [wdot(a2) - wdot(a1)] [V]", 0, 0};
  worst wq = {"Q on eta_ij vs c V_i [psi'_j(a2) - psi'_j(a1)] [N]", 0, 0};
  worst wc = {"moment per volt vs E_p d31 b_p (h + t_p)/2 [rel]", 0, 0};
  worst wp = {"input power vs Q'qdot [W]", 0, 0};
  rng g = {0x452821e638d01377ULL};
  const int rs[] = {1, 3, 8};
  for (int gk = 0; gk < 2; gk++)
    for (size_t ri = 0; ri < sizeof rs / sizeof rs[0]; ri++) {
      const int r = rs[ri];
      fpm_params p;
      fpm_params_default(&p);
      p.modes = r;
      p.gamma = gk ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER;
      fpm_model *m = make_model_p(&p);
      const int n = fpm_model_ncoords(m);
      double c = fpm_params_moment_per_volt(&p);
      CHECK_CLOSE(
        &wc,
        c / (p.pzt_youngs_modulus * p.d31 * p.pzt_width * (p.thickness + p.pzt_thickness) / 2.0),
        1.0, 4.0 * EPS);
      double dpsi[FPM_MAX_MODES], ddpsi[FPM_MAX_MODES], sc[FPM_MAX_MODES], scd[FPM_MAX_MODES];
      patch_diffs(&p, r, dpsi, ddpsi, sc, scd);
      double s2 = 0.0;
      for (int j = 0; j < r; j++)
        s2 += dpsi[j] * dpsi[j];

      /* Home pose, undeformed (ρ = ρ_d(0)), ρ̇ = 0; η̇ drawn below. */
      double z[NQ_MAX] = {p.home_x, p.home_y, p.home_phi}, q[NQ_MAX], qd[NQ_MAX] = {0};
      assert_int_equal(fpm_model_complete_state(m, z, NULL, q, NULL, NULL), FPM_OK);
      for (int mode = 0; mode < 4; mode++) {
        /* mode 0: small random η̇ (|V| ≪ v_max); 1: saturate on, chains
         * driven to +1.5 v_max, −1.5 v_max, +0.25 v_max; 2: the same with
         * saturate off; 3: the same with the PZT off. */
        fpm_params pp = p;
        if (mode == 2) pp.saturate = 0;
        if (mode == 3) pp.pzt_enabled = 0;
        fpm_model *mm = mode >= 2 ? make_model_p(&pp) : m;
        const double target[3] = {1.5 * p.v_max, -1.5 * p.v_max, 0.25 * p.v_max};
        for (int i = 0; i < 3; i++)
          for (int j = 0; j < r; j++)
            qd[FPM_Q_ETA(r, i, j)] =
              mode == 0 ? rng_uniform(&g, -1e-3, 1e-3) : -target[i] / (p.kf * s2) * dpsi[j];
        fpm_inputs u;
        fpm_error e;
        assert_int_equal(fpm_model_inputs(mm, 0.0, q, qd, &u, &e), FPM_OK);
        double Q[NQ_MAX];
        fpm_model_generalized_forces(mm, &u, Q);
        for (int i = 0; i < 3; i++) {
          /* ρ = ρ_d, ρ̇ = ρ̇_d = 0 at t = 0: no servo force. */
          assert_true(u.F[i] == 0.0);
          double V = 0.0, Vs = 0.0;
          for (int j = 0; j < r; j++) {
            V += dpsi[j] * qd[FPM_Q_ETA(r, i, j)];
            Vs += sc[j] * fabs(qd[FPM_Q_ETA(r, i, j)]);
          }
          V *= -p.kf;
          Vs *= p.kf;
          /* Eq. (32) with ψ(a2) − ψ(a1) cancelling terms of size sc:
           * 8·eps·k_f·Σ sc_j|η̇_j|. */
          double Vwant = V;
          int sat = 0;
          if (mode == 3) {
            Vwant = 0.0;
          } else if (mode == 1 && fabs(V) > p.v_max) {
            Vwant = copysign(p.v_max, V);
            sat = 1;
          }
          if (mode == 0) assert_true(fabs(V) < 0.5 * p.v_max);
          if (mode >= 1 && mode <= 2) /* our η̇ design hits its targets */
            assert_true(fabs(V - target[i]) <= 1e-9 * p.v_max);
          CHECK_CLOSE(&wv, u.V[i], Vwant, sat ? 0.0 : 8.0 * EPS * Vs);
          assert_int_equal(u.saturated[i], sat);
          /* Eq. (33): c V_i Δψ'_j on η_ij, ψ' = (1/l) dψ/dξ; a difference
           * of terms of size scd and two products: 8·eps·|c V|·scd. */
          double cc = mode == 3 ? 0.0 : c;
          for (int j = 0; j < r; j++)
            CHECK_CLOSE(&wq, Q[FPM_Q_ETA(r, i, j)], cc * u.V[i] * ddpsi[j],
                        8.0 * EPS * fabs(c * u.V[i]) * scd[j]);
        }
        /* Power Qᵀq̇ at a random q̇ (sliders moving too). */
        double qd2[NQ_MAX], P = 0.0, Pa = 0.0;
        for (int k = 0; k < n; k++)
          qd2[k] = rng_uniform(&g, -1.0, 1.0) * (k >= 9 ? 0.1 : 1.0);
        for (int k = 0; k < n; k++) {
          P += Q[k] * qd2[k];
          Pa += fabs(Q[k] * qd2[k]);
        }
        CHECK_CLOSE(&wp, fpm_model_input_power(mm, &u, qd2), P, 4.0 * n * EPS * Pa);
        if (mm != m) fpm_model_free(mm);
      }
      fpm_model_free(m);
    }
  worst_print(&wc);
  worst_print(&wv);
  worst_print(&wq);
  worst_print(&wp);
}

/* Eqs. (32)–(34) together: with one mode j moving alone (and ρ̇ = 0, so
 * the servo does no work), the patch's power is
 *   P = c V Δψ'_j η̇_j = −c k_f Δψ_j Δψ'_j η̇_j² = −c k_f S_j η̇_j²,
 * S_j the sign condition (34): the patch damps mode j exactly when (34)
 * holds — modes 1, 2 of the default patch — and feeds mode 3. */
static void test_pzt_power_sign(void **state)
{
  (void)state;
  worst wp = {"PZT power vs -c k_f S_j etadot_j^2 [W]", 0, 0};
  fpm_params p;
  fpm_params_default(&p);
  fpm_model *m = make_model_p(&p);
  const int r = p.modes;
  const double c = fpm_params_moment_per_volt(&p);
  double z[NQ_MAX] = {p.home_x, p.home_y, p.home_phi}, q[NQ_MAX];
  assert_int_equal(fpm_model_complete_state(m, z, NULL, q, NULL, NULL), FPM_OK);
  for (int j = 0; j < r; j++) {
    double qd[NQ_MAX] = {0};
    const double v = 0.01; /* m/s: |V| = k_f |Δψ| v ≤ 1500·1.04·0.01 ≈ 16 V, unsaturated */
    for (int i = 0; i < 3; i++)
      qd[FPM_Q_ETA(r, i, j)] = v;
    fpm_inputs u;
    assert_int_equal(fpm_model_inputs(m, 0.0, q, qd, &u, NULL), FPM_OK);
    double P = fpm_model_input_power(m, &u, qd);
    double S = fpm_model_sign_condition(m, j + 1, p.a1, p.a2);
    double want = -3.0 * c * p.kf * S * v * v;
    /* A handful of products and two differences of shape values: the
     * relative rounding of S, a few tens of eps (S is O(1)–O(100)). */
    CHECK_CLOSE(&wp, P, want, 64.0 * EPS * fabs(want));
    printf("  mode %d alone: PZT power %+.4e W (%s)\n", j + 1, P, P < 0 ? "damped" : "fed");
    if (j < 2)
      assert_true(P < 0.0);
    else
      assert_true(P > 0.0);
  }
  fpm_model_free(m);
  worst_print(&wp);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_desired_pose),
    cmocka_unit_test(test_desired_sliders),
    cmocka_unit_test(test_pd),
    cmocka_unit_test(test_pzt),
    cmocka_unit_test(test_pzt_power_sign),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
