/* test_modes.c — docs/model.md §6, analytical frequencies and the linearization:
 *  - one link on its own (pinned at B, free at C) reproduces
 *    γ_j² √(EI/(ρ_A l⁴)): exactly with the exact γ (the assumed shapes are
 *    then the eigenfunctions), from above with the paper's γ (Rayleigh–Ritz);
 *  - with the sliders locked the chains become pinned–pinned beams and the
 *    frequencies approach (nπ)² √(EI/(ρ_A l⁴))/2π from above as r grows;
 *  - the analytic linearization (flexpm modes) agrees with eigenvalues of a
 *    central-difference Jacobian of the embedded right-hand side;
 *  - the closed loop of the paper's design is unstable for r = 3 (mode 3
 *    violates Eq. 34) and stable with the first two modes only or no PZT.
 */
#include <lapacke.h>
#include <string.h>

#include "simtest.h"
#include "sim_impl.h"

static double beam_omega(const fpm_params *p)
{
  double rhoA = p->density * p->width * p->thickness;
  double EI = p->youngs_modulus * p->width * pow(p->thickness, 3) / 12.0;
  return sqrt(EI / (rhoA * pow(p->link_length, 4)));
}

/* Eigenfrequencies [rad/s] of link 1 alone: coordinates β1, η11 … η1r. */
static int single_link(const fpm_params *p, double *omega)
{
  fpm_model *m;
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  const int n = fpm_model_ncoords(m), r = p->modes, k = r + 1;
  double z[3 + 3 * FPM_MAX_MODES] = {p->home_x, p->home_y, p->home_phi};
  double q[9 + 3 * FPM_MAX_MODES], M[(9 + 3 * FPM_MAX_MODES) * (9 + 3 * FPM_MAX_MODES)];
  double Ms[(1 + FPM_MAX_MODES) * (1 + FPM_MAX_MODES)],
    Ks[(1 + FPM_MAX_MODES) * (1 + FPM_MAX_MODES)];
  double w[1 + FPM_MAX_MODES];
  assert_int_equal(fpm_model_complete_state(m, z, NULL, q, NULL, &e), FPM_OK);
  fpm_model_mass_matrix(m, q, M);
  int idx[1 + FPM_MAX_MODES];
  idx[0] = FPM_Q_BETA(0);
  for (int j = 0; j < r; j++)
    idx[1 + j] = FPM_Q_ETA(r, 0, j);
  for (int a = 0; a < k; a++) {
    double qa[9 + 3 * FPM_MAX_MODES] = {0}, f[9 + 3 * FPM_MAX_MODES];
    qa[idx[a]] = 1.0; /* V is quadratic in η: ∂V/∂q at a unit vector is a column of K */
    fpm_model_elastic_forces(m, qa, f);
    for (int b = 0; b < k; b++) {
      Ms[a * k + b] = M[idx[a] * n + idx[b]];
      Ks[b * k + a] = f[idx[b]];
    }
  }
  assert_int_equal(LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'N', 'U', k, Ks, k, Ms, k, w), 0);
  for (int j = 0; j < k; j++)
    omega[j] = sqrt(fmax(w[j], 0.0));
  fpm_model_free(m);
  return k;
}

static void pinned_free_link(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.modes = FPM_MAX_MODES;
  double om[1 + FPM_MAX_MODES], w0 = beam_omega(&p);
  for (int kind = 0; kind < 2; kind++) {
    p.gamma = kind ? FPM_GAMMA_EXACT : FPM_GAMMA_PAPER;
    int k = single_link(&p, om);
    /* The rigid rotation about B is the zero mode. */
    assert_true(om[0] < 1e-6 * w0);
    for (int j = 1; j < k; j++) {
      double g = fpm_gamma(FPM_GAMMA_EXACT, j), exact = g * g * w0;
      double rel = om[j] / exact - 1.0;
      print_message("gamma %s mode %d: %.6f Hz vs %.6f Hz (rel %.2e)\n", kind ? "exact" : "paper",
                    j, om[j] / (2 * FPM_PI), exact / (2 * FPM_PI), rel);
      if (kind) {
        /* Same function space as the exact solution: only the quadrature
         * and the eigen-solver's rounding (cond ~ 1e7 for r = 8). */
        assert_true(fabs(rel) < 1e-8);
      } else {
        /* Rayleigh–Ritz: never below, and the paper's γ_j are within ~1e-3
         * of the roots, so the shapes are close: a few percent at most. */
        assert_true(rel > -1e-10);
        assert_true(rel < 0.05);
      }
    }
  }
}

static void locked_pinned_pinned(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.gamma = FPM_GAMMA_EXACT;
  double w0 = beam_omega(&p), prev[3] = {INFINITY, INFINITY, INFINITY};
  for (int r = 1; r <= FPM_MAX_MODES; r++) {
    p.modes = r;
    fpm_model *m;
    fpm_error e;
    fpm_modes lk, cl;
    assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
    assert_int_equal(fpm_linearize_modes(m, &lk, &cl, &e), FPM_OK);
    /* The platform cannot move: three identical, decoupled chains, so each
     * frequency appears three times. */
    assert_int_equal(lk.nmodes, 3 * r);
    for (int nn = 1; nn <= r && nn <= 3; nn++) {
      double f = lk.freq_hz[3 * (nn - 1)], exact = nn * nn * FPM_PI * FPM_PI * w0 / (2 * FPM_PI);
      assert_true(fabs(lk.freq_hz[3 * (nn - 1) + 2] / f - 1.0) < 1e-9);
      print_message("r %d: pinned-pinned mode %d %.4f Hz (exact %.4f, rel %.3e)\n", r, nn, f, exact,
                    f / exact - 1.0);
      assert_true(f >= exact * (1.0 - 1e-12));        /* from above */
      assert_true(f <= prev[nn - 1] * (1.0 + 1e-12)); /* and monotonically */
      prev[nn - 1] = f;
    }
    if (r == FPM_MAX_MODES) /* eight shapes: mode 1 within 0.1 % */
      assert_true(lk.freq_hz[0] / (FPM_PI * FPM_PI * w0 / (2 * FPM_PI)) - 1.0 < 1e-3);
    fpm_model_free(m);
  }
}

/* Eigenvalues of the central-difference Jacobian of the embedded RHS. */
static void fd_modes(const fpm_model *m, fpm_modes *md)
{
  const int ny = fpm_embedded_ops.nstate(m);
  double *y = calloc((size_t)ny, sizeof(double)), *A = calloc((size_t)ny * ny, sizeof(double));
  double wr[2 * (3 + 3 * FPM_MAX_MODES)], wi[2 * (3 + 3 * FPM_MAX_MODES)], dum[1];
  fpm_error e;
  fpm_rhs_ctx ctx;
  assert_int_equal(fpm_rhs_ctx_init(&ctx, m, &fpm_embedded_ops, &e), FPM_OK);
  SUNContext sctx;
  SUNContext_Create(NULL, &sctx);
  N_Vector yv = N_VNew_Serial(ny, sctx), fp = N_VNew_Serial(ny, sctx), fm = N_VNew_Serial(ny, sctx);
  assert_int_equal(fpm_embedded_ops.initial(m, N_VGetArrayPointer(yv), &e), FPM_OK);
  /* h: the RHS is smooth at rest; 1e-7 (m, rad, m/s) balances truncation
   * O(h²) against rounding O(eps/h) for accelerations of order ω² h. */
  const double h = 1e-7;
  for (int k = 0; k < ny; k++) {
    double y0 = NV_Ith_S(yv, k);
    NV_Ith_S(yv, k) = y0 + h;
    assert_int_equal(fpm_embedded_ops.rhs(0.0, yv, fp, &ctx), 0);
    NV_Ith_S(yv, k) = y0 - h;
    assert_int_equal(fpm_embedded_ops.rhs(0.0, yv, fm, &ctx), 0);
    NV_Ith_S(yv, k) = y0;
    for (int i = 0; i < ny; i++)
      A[i * ny + k] = (NV_Ith_S(fp, i) - NV_Ith_S(fm, i)) / (2 * h);
  }
  assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', ny, A, ny, wr, wi, dum, 1, dum, 1), 0);
  memset(md, 0, sizeof *md);
  for (int i = 0; i < ny; i++) {
    if (wi[i] > 1e-6 * hypot(wr[i], wi[i])) {
      double mag = hypot(wr[i], wi[i]);
      int j = md->nmodes++;
      md->freq_hz[j] = mag / (2 * FPM_PI);
      md->damping_ratio[j] = -wr[i] / mag;
      for (; j > 0 && md->freq_hz[j] < md->freq_hz[j - 1]; j--) {
        double f = md->freq_hz[j], z = md->damping_ratio[j];
        md->freq_hz[j] = md->freq_hz[j - 1];
        md->damping_ratio[j] = md->damping_ratio[j - 1];
        md->freq_hz[j - 1] = f;
        md->damping_ratio[j - 1] = z;
      }
    } else if (fabs(wi[i]) <= 1e-6 * hypot(wr[i], wi[i])) {
      md->real_poles[md->nreal++] = wr[i];
    }
  }
  N_VDestroy(yv);
  N_VDestroy(fp);
  N_VDestroy(fm);
  SUNContext_Free(&sctx);
  fpm_rhs_ctx_free(&ctx);
  free(y);
  free(A);
}

static void linearization_matches_rhs(void **st)
{
  (void)st;
  for (int r = 0; r <= 3; r++) {
    fpm_params p;
    fpm_params_default(&p);
    p.modes = r;
    fpm_model *m;
    fpm_error e;
    fpm_modes lk, cl, fd;
    assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
    assert_int_equal(fpm_linearize_modes(m, &lk, &cl, &e), FPM_OK);
    fd_modes(m, &fd);
    assert_int_equal(cl.nmodes, fd.nmodes);
    assert_int_equal(cl.nreal, fd.nreal);
    for (int k = 0; k < cl.nmodes; k++) {
      print_message("r %d: %.6f Hz zeta %.6f | FD %.6f Hz zeta %.6f\n", r, cl.freq_hz[k],
                    cl.damping_ratio[k], fd.freq_hz[k], fd.damping_ratio[k]);
      /* FD Jacobian error ~1e-7 relative (see h above). */
      assert_true(fabs(cl.freq_hz[k] / fd.freq_hz[k] - 1.0) < 1e-5);
      assert_true(fabs(cl.damping_ratio[k] - fd.damping_ratio[k]) < 1e-5);
    }
    fpm_model_free(m);
  }
}

static int closed_loop_stable(int modes, int pzt)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = modes;
  p.pzt_enabled = pzt;
  fpm_model *m;
  fpm_error e;
  fpm_modes lk, cl;
  assert_int_equal(fpm_model_create(&p, &m, &e), FPM_OK);
  assert_int_equal(fpm_linearize_modes(m, &lk, &cl, &e), FPM_OK);
  double zmin = INFINITY;
  for (int k = 0; k < cl.nmodes; k++)
    zmin = fmin(zmin, cl.damping_ratio[k]);
  print_message("r %d pzt %d: smallest damping ratio %.4f, stable %d\n", modes, pzt, zmin,
                cl.stable);
  assert_int_equal(cl.stable, zmin > 0.0);
  fpm_model_free(m);
  return cl.stable;
}

static void paper_design_stability(void **st)
{
  (void)st;
  assert_true(closed_loop_stable(3, 0));
  assert_true(closed_loop_stable(1, 1));
  assert_true(closed_loop_stable(2, 1));
  /* Mode 3 violates Eq. (34) at the paper's patch: the loop pumps it. */
  assert_false(closed_loop_stable(3, 1));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(pinned_free_link),
    cmocka_unit_test(locked_pinned_pinned),
    cmocka_unit_test(linearization_matches_rhs),
    cmocka_unit_test(paper_design_stability),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
