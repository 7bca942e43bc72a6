/* test_modes.c — assumed modes of Eq. (14), γ_j, the mode integrals of the
 * model (e, f, M̂, K̂), the sign condition (34) and fpm_model_create's
 * validation.
 *
 * References are independent of src/model: Eq. (14) typed in literally
 * (ref_shape), closed forms of ∫ψ and ∫ξψ, Green's identity for
 * ψ'''' = γ⁴ψ (ref_delta), bisection for tan γ = tanh γ and a Golub–Welsch
 * Gauss–Legendre rule.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>

#include "model_test_util.h"

static const fpm_gamma_kind KINDS[2] = {FPM_GAMMA_PAPER, FPM_GAMMA_EXACT};
static const char *KIND_NAME[2] = {"paper", "exact"};

/* Size of the terms ψ^{(p)} is summed from: |1/(2 sin γ)|·γ^p·(1 + 1),
 * since |sin γ|·sinh(γξ)/sinh γ ≤ |sin γ| ≤ 1 on [0, 1]. */
static double shape_scale(double g, int p)
{
  return 2.0 * pow(g, p) / fabs(2.0 * sin(g));
}

/* Root of f(γ) = sin γ − cos γ tanh γ (⇔ tan γ = tanh γ) by bisection on
 * [(j+¼)π − 0.01, (j+¼)π + 0.01], until the bracket stops shrinking. */
static double bisect_gamma(int j)
{
  double lo = (j + 0.25) * FPM_PI - 0.01, hi = (j + 0.25) * FPM_PI + 0.01;
  double flo = sin(lo) - cos(lo) * tanh(lo);
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    double fm = sin(mid) - cos(mid) * tanh(mid);
    if ((fm < 0.0) == (flo < 0.0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

/* ---- γ ------------------------------------------------------------------ */

static void test_gamma(void **state)
{
  (void)state;
  worst wres = {"exact gamma: |tan g - tanh g| / tanh g", 0, 0};
  worst wbis = {"exact gamma vs bisection |dg|", 0, 0};
  worst wtab = {"exact gamma vs 3.9266, 7.0686, 10.2102", 0, 0};
  worst wpap = {"paper gamma vs (j+1/4)pi", 0, 0};
  const double table[3] = {3.9266, 7.0686, 10.2102};
  for (int j = 1; j <= FPM_MAX_MODES; j++) {
    double g = fpm_gamma(FPM_GAMMA_EXACT, j), g0 = (j + 0.25) * FPM_PI;
    /* A double within ~1 ulp (≤ eps·γ) of the root: the residual's slope
     * is 1 + tan²γ − sech²γ ≈ 2, so |tan γ − tanh γ| ≲ 2·eps·γ, plus a few
     * eps from evaluating tan and tanh: tolerance 4·eps·(γ + 1). */
    CHECK_CLOSE(&wres, fabs(tan(g) - tanh(g)) / tanh(g), 0.0, 4.0 * EPS * (g + 1.0));
    /* Bisection ends within an ulp of the root; two roundings apart:
     * 4·eps·γ. */
    CHECK_CLOSE(&wbis, g, bisect_gamma(j), 4.0 * EPS * g);
    /* The root lies just below (j+¼)π (tanh γ < 1), by ≈ e^{−2γ} ≤ 4e-4. */
    assert_true(g < g0 || j >= 6); /* for j ≥ 6 e^{−2γ} < eps: g0 itself */
    assert_true(fabs(g - g0) < 1e-3);
    if (j <= 3) /* printed to 4 decimals: half a unit of the last place */
      CHECK_CLOSE(&wtab, g, table[j - 1], 5e-5);
    CHECK_CLOSE(&wpap, fpm_gamma(FPM_GAMMA_PAPER, j), g0, 2.0 * EPS * g0);
  }
  worst_print(&wres);
  worst_print(&wbis);
  worst_print(&wtab);
  worst_print(&wpap);
}

/* ---- ψ at the ends ------------------------------------------------------ */

static void test_shape_ends(void **state)
{
  (void)state;
  worst w0 = {"psi(0), psi''(0) [abs / term scale]", 0, 0};
  worst w1 = {"psi(1) - 1, psi''(1) [abs / term scale]", 0, 0};
  worst w3e = {"exact: psi'''(1) / (g^3 term scale)", 0, 0};
  worst w3p = {"paper: psi'''(1) vs g^3/(e^{2g}-1) (abs)", 0, 0};
  for (int kind = 0; kind < 2; kind++)
    for (int j = 1; j <= FPM_MAX_MODES; j++) {
      double g = fpm_gamma(KINDS[kind], j), d0[4], d1[4];
      fpm_shape(g, 0.0, d0);
      fpm_shape(g, 1.0, d1);
      /* Each value is a sum of two terms of size shape_scale(g, p) with a
       * handful of roundings: tolerance 8·eps·scale. */
      CHECK_CLOSE(&w0, d0[0], 0.0, 8.0 * EPS * shape_scale(g, 0));
      CHECK_CLOSE(&w0, d0[2], 0.0, 8.0 * EPS * shape_scale(g, 2));
      CHECK_CLOSE(&w1, d1[0], 1.0, 8.0 * EPS * shape_scale(g, 0));
      CHECK_CLOSE(&w1, d1[2], 0.0, 8.0 * EPS * shape_scale(g, 2));
      /* ψ'''(1) cancels two terms of size γ³/|2 sin γ|; γ itself carries a
       * relative error ~eps, which moves −cos γ + sin γ coth γ by ~2·eps·γ:
       * tolerance 8·eps·(1 + γ)·scale. */
      double tol3 = 8.0 * EPS * (1.0 + g) * shape_scale(g, 3);
      if (KINDS[kind] == FPM_GAMMA_EXACT) {
        CHECK_CLOSE(&w3e, d1[3] / shape_scale(g, 3), 0.0, tol3 / shape_scale(g, 3));
      } else {
        double pred = g * g * g / expm1(2.0 * g);
        CHECK_CLOSE(&w3p, d1[3], pred, tol3);
        /* Clearly nonzero (100× the rounding level) for modes 1…3; it
         * falls below the rounding level from mode 5 on (γ³e^{−2γ} ≈ 2e-11
         * vs 2e-10): there the paper's γ is the root to double precision. */
        printf("  paper gamma, mode %d: psi'''(1) = %.6e (rounding level %.1e)\n", j, d1[3], tol3);
        if (j <= 3) assert_true(fabs(d1[3]) > 100.0 * tol3);
      }
    }
  worst_print(&w0);
  worst_print(&w1);
  worst_print(&w3e);
  worst_print(&w3p);
}

/* ---- fpm_shape against Eq. (14) typed in, and its own derivatives ------ */

typedef struct {
  double g;
  double xi;
} shape_ctx;

static void shape_fun(void *ctx, double s, double *out)
{
  const shape_ctx *c = ctx;
  double d[4];
  fpm_shape(c->g, c->xi + s, d);
  out[0] = d[0];
  out[1] = d[1];
  out[2] = d[2];
}

static void test_shape_derivatives(void **state)
{
  (void)state;
  worst wref = {"fpm_shape vs Eq. (14) literal [rel. to term scale]", 0, 0};
  worst wfd = {"fpm_shape d[1..3] vs central differences of d[0..2]", 0, 0};
  const double xis[] = {0.0, 0.1, 0.28, 0.5, 0.53, 0.77, 0.95, 1.0};
  for (int kind = 0; kind < 2; kind++)
    for (int j = 1; j <= FPM_MAX_MODES; j++) {
      double g = fpm_gamma(KINDS[kind], j);
      for (size_t x = 0; x < sizeof xis / sizeof xis[0]; x++) {
        double d[4], r[4];
        fpm_shape(g, xis[x], d);
        ref_shape(g, xis[x], r);
        for (int p = 0; p < 4; p++) {
          /* sin(γξ) and sinh(γξ) of an argument rounded by eps·γξ differ
           * by eps·γ relative; both forms then round a few times:
           * tolerance 16·eps·(1 + γ)·scale. */
          double sc = shape_scale(g, p);
          CHECK_CLOSE(&wref, d[p] / sc, r[p] / sc, 16.0 * EPS * (1.0 + g));
        }
        /* Step h = 6e-6/γ: each derivative brings a factor γ, so this is
         * the usual eps^{1/3} step in units of the wavelength. */
        shape_ctx c = {g, xis[x]};
        double h = 6e-6 / g, fs[3], d1[3], tol[3];
        for (int p = 0; p < 3; p++)
          fs[p] = shape_scale(g, p) * (1.0 + g); /* as above */
        fd_derivative(shape_fun, &c, 3, h, fs, d1, tol);
        for (int p = 0; p < 3; p++)
          CHECK_CLOSE(&wfd, d[p + 1], d1[p], tol[p]);
      }
    }
  worst_print(&wref);
  worst_print(&wfd);
}

/* ---- e_j and f_j -------------------------------------------------------- */

static void test_integrals_e_f(void **state)
{
  (void)state;
  worst we = {"e_j vs closed form (abs)", 0, 0};
  worst wf = {"f_j vs closed form (abs)", 0, 0};
  worst wg = {"f_j vs Green delta_j/g^4 (abs)", 0, 0};
  for (int kind = 0; kind < 2; kind++) {
    fpm_model *m = make_model(FPM_MAX_MODES, FPM_KE_PAPER, KINDS[kind]);
    const fpm_mode_integrals *mi = fpm_model_mode_integrals(m);
    assert_int_equal(mi->r, FPM_MAX_MODES);
    for (int j = 0; j < FPM_MAX_MODES; j++) {
      double g = mi->gamma[j], sg = sin(g), cg = cos(g), r = sg / sinh(g);
      assert_true(g == fpm_gamma(KINDS[kind], j + 1));
      /* ∫sin γξ = (1 − cos γ)/γ, ∫sinh γξ = (cosh γ − 1)/γ,
       * ∫ξ sin γξ = (sin γ − γ cos γ)/γ², ∫ξ sinh γξ = (γ cosh γ − sinh γ)/γ²;
       * r·cosh γ and r·sinh γ are written as sin γ/tanh γ and sin γ. */
      double e = ((1.0 - cg) / g + (sg / tanh(g) - r) / g) / (2.0 * sg);
      double f = ((sg - g * cg) / (g * g) + (g * sg / tanh(g) - sg) / (g * g)) / (2.0 * sg);
      /* The model sums 128 quadrature terms of size ≤ |ψ|·w, so its
       * rounding is ≤ 128·eps·∫|ψ| ≤ 128·eps·max|ψ| (≤ 1.5); the closed
       * forms add a few eps·|1/(2 sin γ)|: tolerance 1e-13 (≈ 450 eps). */
      CHECK_CLOSE(&we, mi->e[j], e, 1e-13);
      CHECK_CLOSE(&wf, mi->f[j], f, 1e-13);
      /* Green: ∫ξψ = ∫ξψ''''/γ⁴ = [ξψ''' − ψ'']₀¹/γ⁴ = ψ'''(1)/γ⁴. */
      CHECK_CLOSE(&wg, mi->f[j], ref_delta(g) / pow(g, 4), 1e-13);
      if (KINDS[kind] == FPM_GAMMA_EXACT) /* orthogonal to the rigid rotation */
        assert_true(fabs(mi->f[j]) <= 1e-13);
    }
    fpm_model_free(m);
  }
  worst_print(&we);
  worst_print(&wf);
  worst_print(&wg);
}

/* ---- M̂ and K̂ ------------------------------------------------------------ */

static void test_integrals_M_K(void **state)
{
  (void)state;
  static quad_rule qr;
  quad_default(&qr);
  /* Shape values at the nodes, Eq. (14) typed in. */
  static double psi[FPM_MAX_MODES][QUAD_MAX], psi2[FPM_MAX_MODES][QUAD_MAX];
  worst wm = {"Mhat vs Golub-Welsch quadrature [/ int|psi psi|]", 0, 0};
  worst wk = {"Khat vs Golub-Welsch quadrature [/ int|psi'' psi''|]", 0, 0};
  worst wgm = {"Mhat_jk (j!=k) vs Green (d_j-d_k)/(g_j^4-g_k^4)", 0, 0};
  worst wgk = {"Khat_jk vs Green g_j^4 Mhat_jk - d_j [/ int|..|]", 0, 0};
  worst wod = {"exact: |Mhat_jk| / sqrt(Mhat_jj Mhat_kk), j!=k", 0, 0};
  worst wsym = {"Mhat, Khat symmetry (abs)", 0, 0};
  for (int kind = 0; kind < 2; kind++) {
    fpm_model *m = make_model(FPM_MAX_MODES, FPM_KE_PAPER, KINDS[kind]);
    const fpm_mode_integrals *mi = fpm_model_mode_integrals(m);
    for (int j = 0; j < FPM_MAX_MODES; j++)
      for (int q = 0; q < qr.n; q++) {
        double d[4];
        ref_shape(mi->gamma[j], qr.x[q], d);
        psi[j][q] = d[0];
        psi2[j][q] = d[2];
      }
    double maxoff_paper = 0.0;
    for (int j = 0; j < FPM_MAX_MODES; j++)
      for (int k = 0; k < FPM_MAX_MODES; k++) {
        double M = 0, Ma = 0, K = 0, Ka = 0;
        for (int q = 0; q < qr.n; q++) {
          M += qr.w[q] * psi[j][q] * psi[k][q];
          Ma += qr.w[q] * fabs(psi[j][q] * psi[k][q]);
          K += qr.w[q] * psi2[j][q] * psi2[k][q];
          Ka += qr.w[q] * fabs(psi2[j][q] * psi2[k][q]);
        }
        /* Rounding of the two quadratures (128 + 640 terms, worst case
         * (128 + 640)·eps·∫|f|) and of the shape values (≲ 16·eps·(1+γ)
         * relative each, γ ≤ 26): tolerance 1500·eps·∫|f| ≈ 3.3e-13·∫|f|. */
        double tolM = 1500.0 * EPS * Ma, tolK = 1500.0 * EPS * Ka;
        CHECK_CLOSE(&wm, mi->Mhat[j][k] / Ma, M / Ma, tolM / Ma);
        CHECK_CLOSE(&wk, mi->Khat[j][k] / Ka, K / Ka, tolK / Ka);
        CHECK_CLOSE(&wsym, mi->Mhat[j][k], mi->Mhat[k][j], 4.0 * EPS * Ma);
        CHECK_CLOSE(&wsym, mi->Khat[j][k], mi->Khat[k][j], 4.0 * EPS * Ka);
        double gj = mi->gamma[j], gk = mi->gamma[k];
        double dj = ref_delta(gj), dk = ref_delta(gk);
        /* δ = ψ'''(1) is a cancellation with absolute error ≲ 8·eps·(1+γ)·γ³
         * (see test_shape_ends); divided by γ_j⁴ − γ_k⁴ that is ≲ eps. */
        if (j != k) {
          double gm = (dj - dk) / (pow(gj, 4) - pow(gk, 4));
          double tg = tolM +
            8.0 * EPS * ((1 + gj) * pow(gj, 3) + (1 + gk) * pow(gk, 3)) /
              fabs(pow(gj, 4) - pow(gk, 4));
          CHECK_CLOSE(&wgm, mi->Mhat[j][k], gm, tg);
          double rel = fabs(mi->Mhat[j][k]) / sqrt(mi->Mhat[j][j] * mi->Mhat[k][k]);
          if (KINDS[kind] == FPM_GAMMA_EXACT) {
            /* Exact eigenfunctions: orthogonal to rounding.  By
             * Cauchy–Schwarz ∫|ψ_jψ_k| ≤ √(M̂_jj M̂_kk), so the quadrature
             * tolerance is ≤ 1500·eps ≈ 3.3e-13 relative to the diagonal. */
            CHECK_CLOSE(&wod, rel, 0.0, 1500.0 * EPS);
          } else if (rel > maxoff_paper) {
            maxoff_paper = rel;
          }
        }
        /* K̂_jk = ∫ψ_j''ψ_k'' = [ψ_j''ψ_k' − ψ_j'''ψ_k]₀¹ + γ_j⁴∫ψ_jψ_k. */
        double gk_ = pow(gj, 4) * mi->Mhat[j][k] - dj;
        CHECK_CLOSE(&wgk, mi->Khat[j][k] / Ka, gk_ / Ka,
                    (tolK + pow(gj, 4) * tolM + 8.0 * EPS * (1 + gj) * pow(gj, 3)) / Ka);
        if (KINDS[kind] == FPM_GAMMA_EXACT) /* K̂ = γ⁴ M̂ (δ = 0) */
          assert_true(fabs(mi->Khat[j][k] - pow(gj, 4) * mi->Mhat[j][k]) <=
                      tolK + pow(gj, 4) * tolM + 8.0 * EPS * (1 + gj) * pow(gj, 3));
      }
    if (KINDS[kind] == FPM_GAMMA_PAPER) {
      /* The paper's γ: modes 1–2 couple at ~1e-5 of the diagonal, eight
       * orders above the rounding level — hence the full quadrature. */
      double r12 = fabs(mi->Mhat[0][1]) / sqrt(mi->Mhat[0][0] * mi->Mhat[1][1]);
      double r13 = fabs(mi->Mhat[0][2]) / sqrt(mi->Mhat[0][0] * mi->Mhat[2][2]);
      printf("  paper gamma: |Mhat_12|/diag = %.3e, |Mhat_13|/diag = %.3e, max %.3e\n", r12, r13,
             maxoff_paper);
      assert_true(r12 > 1e-6);
      assert_true(r13 > 1e-6);
      double k12 = fabs(mi->Khat[0][1]) / sqrt(mi->Khat[0][0] * mi->Khat[1][1]);
      printf("  paper gamma: |Khat_12|/diag = %.3e\n", k12);
      assert_true(k12 > 1e-6);
    }
    printf("  %s gamma: Mhat_11 = %.15f, Khat_11 = %.12f\n", KIND_NAME[kind], mi->Mhat[0][0],
           mi->Khat[0][0]);
    fpm_model_free(m);
  }
  worst_print(&wm);
  worst_print(&wk);
  worst_print(&wgm);
  worst_print(&wgk);
  worst_print(&wod);
  worst_print(&wsym);
}

/* ---- sign condition (34) ----------------------------------------------- */

static void test_sign_condition(void **state)
{
  (void)state;
  worst ws = {"sign condition vs own fpm_shape evaluation (abs)", 0, 0};
  fpm_params p;
  fpm_params_default(&p);
  assert_true(p.a1 == 0.056 && p.a2 == 0.106 && p.gamma == FPM_GAMMA_PAPER);
  fpm_model *m = make_model_p(&p);
  double l = p.link_length;
  for (int j = 1; j <= FPM_MAX_MODES; j++) {
    double g = fpm_gamma(FPM_GAMMA_PAPER, j), d1[4], d2[4], r1[4], r2[4];
    fpm_shape(g, p.a1 / l, d1);
    fpm_shape(g, p.a2 / l, d2);
    ref_shape(g, p.a1 / l, r1);
    ref_shape(g, p.a2 / l, r2);
    double own = (d2[0] - d1[0]) * (d2[1] - d1[1]) / l; /* ψ' = (1/l) dψ/dξ */
    double lit = (r2[0] - r1[0]) * (r2[1] - r1[1]) / l;
    double got = fpm_model_sign_condition(m, j, p.a1, p.a2);
    /* Same formula, same inputs: only the ordering of a few roundings may
     * differ, 8·eps·|terms|; against Eq. (14) typed in, the shape
     * tolerance of test_shape_derivatives, 16·eps·(1 + γ) per factor. */
    double sc = (fabs(d2[0]) + fabs(d1[0])) * (fabs(d2[1]) + fabs(d1[1])) / l;
    CHECK_CLOSE(&ws, got, own, 8.0 * EPS * sc);
    CHECK_CLOSE(&ws, got, lit,
                16.0 * EPS * (1.0 + g) * 2.0 * shape_scale(g, 0) * 2.0 * shape_scale(g, 1) / l);
    printf("  Eq. (34), mode %d: %+.6e  (dpsi %+.4f, dpsi' %+.4f /m)\n", j, got, d2[0] - d1[0],
           (d2[1] - d1[1]) / l);
    if (j <= 2) assert_true(got > 0.0); /* docs/model.md §3: modes 1 and 2 satisfied */
    if (j == 3) assert_true(got < 0.0); /* … and mode 3 violated */
  }
  fpm_model_free(m);
  worst_print(&ws);
}

/* ---- fpm_model_create validation --------------------------------------- */

static void expect_reject(const fpm_params *p, fpm_status want, const char *needle)
{
  fpm_model *m = (fpm_model *)&m; /* must be reset to NULL */
  fpm_error e;
  fpm_error_clear(&e);
  fpm_status st = fpm_model_create(p, &m, &e);
  printf("  rejected (%s): %s\n", fpm_strerror(st), e.msg);
  assert_int_equal(st, want);
  assert_int_equal(e.status, want);
  assert_null(m);
  assert_true(strlen(e.msg) > 0);
  if (needle) assert_non_null(strstr(e.msg, needle));
  /* A NULL error record is allowed. */
  m = (fpm_model *)&m;
  assert_int_equal(fpm_model_create(p, &m, NULL), want);
  assert_null(m);
}

static void test_create_rejects(void **state)
{
  (void)state;
  fpm_params p;
  fpm_params_default(&p);
  p.modes = 9;
  expect_reject(&p, FPM_ERR_ARG, "modes = 9");
  p.modes = -1;
  expect_reject(&p, FPM_ERR_ARG, "modes = -1");

  fpm_params_default(&p);
  p.a1 = 0.106;
  p.a2 = 0.056;
  expect_reject(&p, FPM_ERR_ARG, "PZT patch");
  p.a1 = p.a2 = 0.08;
  expect_reject(&p, FPM_ERR_ARG, "PZT patch");
  /* Without the PZT the patch ends are not used: accepted. */
  p.pzt_enabled = 0;
  fpm_model *m = make_model_p(&p);
  fpm_model_free(m);

  /* D = 0.1 m: at home ρ_i ≈ D + C_i·a_i − √(l² − S_i²) < 0.  A path
   * that cannot be followed is bad input, named by the keys to change. */
  fpm_params_default(&p);
  p.rail_offset = 0.1;
  expect_reject(&p, FPM_ERR_CONFIG, "outside the rail stroke");
  expect_reject(&p, FPM_ERR_CONFIG,
                "trajectory.home_x = 0 m, trajectory.home_y = 0 m, "
                "trajectory.home_phi_deg = 10");
  expect_reject(&p, FPM_ERR_CONFIG, "rail_offset");
  fpm_error e;
  fpm_model *m2 = NULL;
  fpm_model_create(&p, &m2, &e);
  assert_true(e.chain >= 1 && e.chain <= 3);
  assert_true(e.t == 0.0); /* the home pose is the first one checked */

  fpm_model_free(NULL); /* safe */

  /* The accepted range ends: r = 0 and r = 8. */
  fpm_params_default(&p);
  p.modes = 0;
  m = make_model_p(&p);
  assert_int_equal(fpm_model_ncoords(m), 9);
  fpm_model_free(m);
  p.modes = FPM_MAX_MODES;
  m = make_model_p(&p);
  assert_int_equal(fpm_model_ncoords(m), 9 + 3 * FPM_MAX_MODES);
  fpm_model_free(m);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_gamma),
    cmocka_unit_test(test_shape_ends),
    cmocka_unit_test(test_shape_derivatives),
    cmocka_unit_test(test_integrals_e_f),
    cmocka_unit_test(test_integrals_M_K),
    cmocka_unit_test(test_sign_condition),
    cmocka_unit_test(test_create_rejects),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
