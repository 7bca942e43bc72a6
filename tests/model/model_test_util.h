/* model_test_util.h — shared helpers of the model tests (header only).
 *
 * Everything here is written independently of src/model: the shape
 * functions are Eq. (14) typed in literally (sin/sinh, not the decaying
 * exponentials of modes.c), the quadrature is Gauss–Legendre from the
 * Golub–Welsch eigenvalue problem (LAPACKE_dstev, not the Newton iteration
 * of modes.c), and the derivative checks use central differences with a
 * tolerance derived from their error terms (see fd_derivative).
 *
 * Include after <cmocka.h>.
 */
#ifndef FPM_TEST_MODEL_UTIL_H
#define FPM_TEST_MODEL_UTIL_H

#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "flexpm/model.h"

#define EPS DBL_EPSILON
#define DEG (FPM_PI / 180.0)
#define NQ_MAX (9 + 3 * FPM_MAX_MODES)

/* ---- worst-error bookkeeping (printed for the report) ------------------ */

typedef struct {
  const char *what;
  double err;   /* worst absolute (or relative, as labelled) error */
  double ratio; /* worst err / tol */
} worst;

static inline void worst_note(worst *w, double err, double tol)
{
  if (err > w->err) w->err = err;
  double r = tol > 0.0 ? err / tol : (err > 0.0 ? INFINITY : 0.0);
  if (r > w->ratio) w->ratio = r;
}

static inline void worst_print(const worst *w)
{
  printf("  [worst] %-58s err %.3e  err/tol %.3f\n", w->what, w->err, w->ratio);
}

/* Assert |a − b| <= tol and record it. */
#define CHECK_CLOSE(w, a, b, tol)                                                                  \
  do {                                                                                             \
    double a_ = (a), b_ = (b), t_ = (tol), e_ = fabs(a_ - b_);                                     \
    worst_note((w), e_, t_);                                                                       \
    if (!(e_ <= t_))                                                                               \
      fail_msg("%s: %s = %.17g vs %s = %.17g, |diff| %.3e > tol %.3e (%s:%d)", (w)->what, #a, a_,  \
               #b, b_, e_, t_, __FILE__, __LINE__);                                                \
  } while (0)

/* ---- deterministic random numbers (xorshift64*) ----------------------- */

typedef struct {
  uint64_t s;
} rng;

static inline double rng_uniform(rng *g, double lo, double hi)
{
  g->s ^= g->s >> 12;
  g->s ^= g->s << 25;
  g->s ^= g->s >> 27;
  uint64_t v = g->s * 2685821657736338717ULL;
  return lo + (hi - lo) * ((double)(v >> 11) * (1.0 / 9007199254740992.0));
}

/* ---- Eq. (14) typed in literally -------------------------------------- */

/* ψ(ξ) = [sin γξ + (sin γ / sinh γ) sinh γξ] / (2 sin γ) and its ξ-derivatives. */
static inline void ref_shape(double g, double xi, double d[4])
{
  double k = 1.0 / (2.0 * sin(g)), r = sin(g) / sinh(g);
  d[0] = k * (sin(g * xi) + r * sinh(g * xi));
  d[1] = k * g * (cos(g * xi) + r * cosh(g * xi));
  d[2] = k * g * g * (-sin(g * xi) + r * sinh(g * xi));
  d[3] = k * g * g * g * (-cos(g * xi) + r * cosh(g * xi));
}

/* ψ'''(1) for Eq. (14): γ³ (sin γ coth γ − cos γ) / (2 sin γ).  It vanishes
 * exactly when tan γ = tanh γ; for the paper's γ = (j+¼)π (where
 * sin γ = cos γ) it is γ³ / (e^{2γ} − 1).  Green's identity on
 * ψ'''' = γ⁴ψ with ψ(0) = ψ''(0) = ψ''(1) = 0, ψ(1) = 1 then gives
 *   ∫ξψ = δ/γ⁴,   (γ_j⁴ − γ_k⁴) ∫ψ_jψ_k = δ_j − δ_k,   ∫ψ_j''ψ_k'' = γ_j⁴ ∫ψ_jψ_k − δ_j,
 * with δ = ψ'''(1). */
static inline double ref_delta(double g)
{
  return g * g * g * (sin(g) / tanh(g) - cos(g)) / (2.0 * sin(g));
}

/* ---- Gauss–Legendre by Golub–Welsch, composite on [0, 1] --------------- */

#define QUAD_MAX 1024

typedef struct {
  int n;
  double x[QUAD_MAX], w[QUAD_MAX];
} quad_rule;

/* panels × points nodes; the Jacobi matrix of the Legendre polynomials has
 * zero diagonal and off-diagonal k/√(4k² − 1); its eigenvalues are the
 * nodes on [−1, 1] and 2·(first eigenvector component)² the weights. */
static inline void quad_make(quad_rule *qr, int panels, int points)
{
  double d[64], e[64], z[64 * 64];
  assert_true(points <= 64 && panels * points <= QUAD_MAX);
  for (int k = 0; k < points; k++) {
    d[k] = 0.0;
    e[k] = (k + 1.0) / sqrt(4.0 * (k + 1.0) * (k + 1.0) - 1.0);
  }
  lapack_int info = LAPACKE_dstev(LAPACK_COL_MAJOR, 'V', points, d, e, z, points);
  assert_int_equal(info, 0);
  double h = 1.0 / panels;
  qr->n = 0;
  for (int p = 0; p < panels; p++)
    for (int k = 0; k < points; k++) {
      double v0 = z[k * points]; /* first component of eigenvector k */
      qr->x[qr->n] = h * (p + 0.5 * (d[k] + 1.0));
      qr->w[qr->n] = 0.5 * h * 2.0 * v0 * v0;
      qr->n++;
    }
}

/* 32 panels × 20 points: a 20-point rule on a panel of width 1/32 integrates
 * e^{iωξ} with relative error about (ωh/2)^{40}/40! — below 1e-40 for the
 * fastest integrand used here (ψ_8 ψ_8'', ω = 2γ_8 ≈ 52).  What remains is
 * rounding in the 640-term sums, ≲ 640·eps·∫|f| in the worst case. */
static inline void quad_default(quad_rule *qr)
{
  quad_make(qr, 32, 20);
}

/* ---- central differences with an error-derived tolerance --------------- */

typedef void (*fd_fun)(void *ctx, double s, double *out);

/* Per evaluation of f, the rounding error is taken as FD_ROUND·eps·fscale,
 * with fscale the size of the terms f is summed from (not of f itself,
 * which may cancel to ~0): FD_ROUND = 16 covers the ~10 roundings of the
 * functions under test.  FD_SAFETY covers the use of an estimated, not a
 * bounded, third derivative. */
#define FD_ROUND 16.0
#define FD_SAFETY 4.0

/* d1[k] = (f(h) − f(−h))/(2h) and its tolerance
 *   tol[k] = FD_SAFETY·(h²/6·|f'''| + FD_ROUND·eps·fscale[k]/h),
 * the truncation term of the Taylor expansion plus the amplified rounding
 * of the two evaluations.  f''' is estimated from the same function with
 * the step H = 100h, (f(2H) − 2f(H) + 2f(−H) − f(−2H))/(2H³), plus that
 * estimate's own rounding bound 3·FD_ROUND·eps·fscale/H³. */
static inline void fd_derivative(fd_fun f, void *ctx, int nout, double h, const double *fscale,
                                 double *d1, double *tol)
{
  double fp[NQ_MAX], fm[NQ_MAX], a[NQ_MAX], b[NQ_MAX], c[NQ_MAX], d[NQ_MAX];
  double H = 100.0 * h;
  assert_true(nout <= NQ_MAX);
  f(ctx, h, fp);
  f(ctx, -h, fm);
  f(ctx, 2.0 * H, a);
  f(ctx, H, b);
  f(ctx, -H, c);
  f(ctx, -2.0 * H, d);
  for (int k = 0; k < nout; k++) {
    d1[k] = (fp[k] - fm[k]) / (2.0 * h);
    double d3 = fabs(a[k] - 2.0 * b[k] + 2.0 * c[k] - d[k]) / (2.0 * H * H * H) +
      3.0 * FD_ROUND * EPS * fscale[k] / (H * H * H);
    tol[k] = FD_SAFETY * (h * h / 6.0 * d3 + FD_ROUND * EPS * fscale[k] / h);
  }
}

/* ---- models and states ------------------------------------------------- */

static inline fpm_model *make_model_p(const fpm_params *p)
{
  fpm_model *m = NULL;
  fpm_error e;
  fpm_error_clear(&e);
  fpm_status st = fpm_model_create(p, &m, &e);
  if (st != FPM_OK) fprintf(stderr, "fpm_model_create: %s\n", e.msg);
  assert_int_equal(st, FPM_OK);
  assert_non_null(m);
  return m;
}

static inline fpm_model *make_model(int r, fpm_kinetic_energy ke, fpm_gamma_kind g)
{
  fpm_params p;
  fpm_params_default(&p);
  p.modes = r;
  p.kinetic_energy = ke;
  p.gamma = g;
  return make_model_p(&p);
}

/* A random consistent state near home: x, y within ±20 mm, φ = 10° ± 10°,
 * η_ij = U(−1, 1)·1 mm / j (so |w_i| ≤ Σ 1/j mm, rescaled to ≤ 5 mm),
 * ẋ, ẏ within ±0.5 m/s, φ̇ within ±5 rad/s, η̇_ij within ±0.2/j m/s;
 * ρ, β, ρ̇, β̇ from fpm_model_complete_state.  z, zd may be NULL. */
static inline void random_state(const fpm_model *m, rng *g, double *q, double *qd, double *zout,
                                double *zdout)
{
  const int r = fpm_model_modes(m);
  double z[NQ_MAX], zd[NQ_MAX];
  z[0] = rng_uniform(g, -0.02, 0.02);
  z[1] = rng_uniform(g, -0.02, 0.02);
  z[2] = (10.0 + rng_uniform(g, -10.0, 10.0)) * DEG;
  zd[0] = rng_uniform(g, -0.5, 0.5);
  zd[1] = rng_uniform(g, -0.5, 0.5);
  zd[2] = rng_uniform(g, -5.0, 5.0);
  for (int i = 0; i < 3; i++) {
    double w = 0.0;
    for (int j = 0; j < r; j++) {
      z[3 + i * r + j] = rng_uniform(g, -1.0, 1.0) * 1e-3 / (j + 1);
      zd[3 + i * r + j] = rng_uniform(g, -1.0, 1.0) * 0.2 / (j + 1);
      w += z[3 + i * r + j];
    }
    if (fabs(w) > 5e-3)
      for (int j = 0; j < r; j++)
        z[3 + i * r + j] *= 5e-3 / fabs(w);
  }
  fpm_error e;
  fpm_status st = fpm_model_complete_state(m, z, zd, q, qd, &e);
  if (st != FPM_OK) fprintf(stderr, "complete_state: %s\n", e.msg);
  assert_int_equal(st, FPM_OK);
  if (zout) memcpy(zout, z, sizeof(double) * (3 + 3 * r));
  if (zdout) memcpy(zdout, zd, sizeof(double) * (3 + 3 * r));
}

/* Length over which the model terms vary nonlinearly in coordinate k of q,
 * for finite-difference steps: 1 rad for β and φ, 0.1 m (~ l/2) for the
 * lengths ρ, x_p, y_p and η (every term is at most quadratic in η, with
 * geometric coupling on the scale of l). */
static inline double coord_scale(int k)
{
  if (k < 3) return 0.1;
  if (k < 6) return 1.0;
  if (k < 8) return 0.1;
  if (k == 8) return 1.0;
  return 0.1;
}

/* Central-difference step in coordinate k alone: 1e-5 of its scale
 * (≈ eps^{1/3}, balancing truncation h² and rounding eps/h), except for η:
 * every model term is a polynomial of degree ≤ 2 in η (Eqs. 13, 16, 17,
 * 23–24), so a central difference in η has no truncation error at all and
 * a long step, 1 mm, only reduces the rounding eps·f/h. */
static inline double coord_step(int k)
{
  return k >= 9 ? 1e-3 : 1e-5 * coord_scale(k);
}

#endif
