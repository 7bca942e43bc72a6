/* loop.c — the frequency response of the open position loop of one chain
 * (fpm_loop_response, flexpm/sim.h; docs/servo.md §5), from the same
 * linearization at the home pose as the closed-loop eigenvalues
 * (linearize.c):
 *
 *   links locked (δη = 0), the other two chains closed by their servos,
 *   chain i's loop broken where its force acts on the slider: an input
 *   force w on ρ_i, and the force its controller then commands,
 *   F_i = C_F x_i − D_Fe δρ_i − D_Fė δρ̇_i,
 *
 * so that, with the state (δz, δż, x) of the broken loop,
 * G(s) = F_i/w = c (sI − A)⁻¹ b and the loop gain is L = −G (the closed
 * loop is w = F_i).  The margins are those of L: the phase margin 180° +
 * ∠L at |L| = 1, and the gain margin −20 log₁₀|L| where ∠L = −180°, both
 * located by bisection between the grid points that bracket them.
 */
#include <complex.h>
#include "flexpm/lapack.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linearize.h"

#define DIM FPM_LIN_MAX

typedef struct {
  int dim;
  double A[DIM * DIM], b[DIM], c[DIM];
} loop_sys;

/* ls with chain i's servo taken out of the mechanics: the direct terms on
 * ρ_i and the force of its controller states. */
static void break_chain(const fpm_model *m, int i, const fpm_servo_linear *L, fpm_linsys *ls)
{
  const int n = ls->n, rho = FPM_Q_RHO(i);
  ls->K[rho * n + rho] -= L->D[0];
  ls->C[rho * n + rho] -= L->D[1];
  for (int a = 0; a < L->nx; a++)
    ls->E[rho * ls->nxs + i * L->nx + a] = 0.0;
  (void)m;
}

static fpm_status loop_system(const fpm_model *m, int i, loop_sys *sys, fpm_error *err)
{
  const int n = m->n, r = m->r;
  double q[FPM_NQ_MAX], *G = calloc((size_t)n * (size_t)n, sizeof *G);
  fpm_linsys *ls = malloc(sizeof *ls);
  fpm_servo_linear L;
  fpm_status st = G && ls ? fpm_lin_assemble(m, 1, q, ls, err)
                          : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st == FPM_OK) {
    /* Γ = 0 and the links locked: the platform's 3 coordinates remain. */
    fpm_model_constraint_jacobian(m, q, G);
    for (int a = 0; a < 3 * r; a++)
      G[(6 + a) * n + 9 + a] = 1.0;
    st = fpm_lin_null_space(6 + 3 * r, n, G, ls, err);
  }
  if (st == FPM_OK) {
    fpm_servo_linearize(m, &L);
    break_chain(m, i, &L, ls);
    const int k = ls->k, nxs = ls->nxs, dim = sys->dim = 2 * k + nxs;
    double Mr[FPM_NQ_MAX * FPM_NQ_MAX], Kr[FPM_NQ_MAX * FPM_NQ_MAX], Cr[FPM_NQ_MAX * FPM_NQ_MAX];
    double B[FPM_NQ_MAX * (DIM + 1)], Er[FPM_NQ_MAX * FPM_NXS_MAX];
    lapack_int ipiv[FPM_NQ_MAX];
    const int nb = 2 * k + nxs + 1;
    fpm_lin_reduce(ls, ls->M, Mr);
    fpm_lin_reduce(ls, ls->K, Kr);
    fpm_lin_reduce(ls, ls->C, Cr);
    fpm_lin_reduce_left(ls, ls->E, nxs, Er);
    /* Mr⁻¹ [Kr Cr NᵀE Nᵀe_ρi] */
    for (int a = 0; a < k; a++) {
      for (int j = 0; j < k; j++) {
        B[a * nb + j] = Kr[a * k + j];
        B[a * nb + k + j] = Cr[a * k + j];
      }
      for (int c = 0; c < nxs; c++)
        B[a * nb + 2 * k + c] = Er[a * nxs + c];
      B[a * nb + nb - 1] = ls->N[FPM_Q_RHO(i) * k + a];
    }
    if (fpm_lapack()->dgesv(LAPACK_ROW_MAJOR, k, nb, Mr, k, ipiv, B, nb) != 0)
      st = fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "reduced mass matrix is singular");
    if (st == FPM_OK) {
      fpm_lin_state_matrix(ls, B, nb, B + k, nb, B + 2 * k, nb, sys->A);
      memset(sys->b, 0, sizeof sys->b);
      memset(sys->c, 0, sizeof sys->c);
      for (int a = 0; a < k; a++) {
        sys->b[k + a] = B[a * nb + nb - 1];
        sys->c[a] = -L.D[0] * ls->N[FPM_Q_RHO(i) * k + a];
        sys->c[k + a] = -L.D[1] * ls->N[FPM_Q_RHO(i) * k + a];
      }
      for (int a = 0; a < L.nx; a++)
        sys->c[2 * k + i * L.nx + a] = L.C[a];
      (void)dim;
    }
  }
  free(G);
  free(ls);
  return st;
}

/* L(jω) = −c (jωI − A)⁻¹ b. */
static fpm_status loop_gain(const loop_sys *s, double w, double complex *out, fpm_error *err)
{
  const int n = s->dim;
  lapack_complex_double *M = malloc(sizeof *M * (size_t)(n * n)), x[DIM];
  lapack_int ipiv[DIM];
  if (!M) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  for (int a = 0; a < n; a++) {
    for (int b = 0; b < n; b++)
      M[a * n + b] = -s->A[a * n + b] + (a == b ? I * w : 0.0);
    x[a] = s->b[a];
  }
  lapack_int info = fpm_lapack()->zgesv(LAPACK_ROW_MAJOR, n, 1, M, n, ipiv, x, 1);
  free(M);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "the open loop has a pole at %.6g Hz",
                         w / (2.0 * FPM_PI));
  double complex g = 0.0;
  for (int a = 0; a < n; a++)
    g += s->c[a] * x[a];
  *out = -g;
  return FPM_OK;
}

/* The phase of L [deg], unwrapped to be nearest ref. */
static double unwrap(double complex L, double ref)
{
  double ph = carg(L) * 180.0 / FPM_PI;
  while (ph - ref > 180.0)
    ph -= 360.0;
  while (ph - ref < -180.0)
    ph += 360.0;
  return ph;
}

/* g = log|L| (which 0) or phase + 180° (which 1) at f, phase unwrapped
 * near ref. */
static fpm_status crossing_value(const loop_sys *s, double f, double ref, int which, double *g,
                                 double complex *L, fpm_error *err)
{
  fpm_status st = loop_gain(s, 2.0 * FPM_PI * f, L, err);
  *g = which ? unwrap(*L, ref) + 180.0 : log(cabs(*L));
  return st;
}

/* The zero of g between the grid points f0 < f1 (log-bisection); *other
 * is the phase margin (which 0) or the gain margin (which 1) there. */
static fpm_status bisect(const loop_sys *s, double f0, double f1, double ref, int which, double *f,
                         double *other, fpm_error *err)
{
  double complex L;
  double g0, g;
  fpm_status st = crossing_value(s, f0, ref, which, &g0, &L, err);
  for (int it = 0; it < 60 && st == FPM_OK; it++) {
    double fm = sqrt(f0 * f1);
    st = crossing_value(s, fm, ref, which, &g, &L, err);
    if ((g > 0) == (g0 > 0)) {
      f0 = fm;
      g0 = g;
    } else {
      f1 = fm;
    }
    *f = fm;
    *other = which ? -20.0 * log10(cabs(L)) : unwrap(L, ref) + 180.0;
  }
  return st;
}

/* The margins from the grid: the last gain crossover, the phase
 * crossovers next above and below it. */
static fpm_status margins(const loop_sys *s, int nf, const double *f, const double *mag,
                          const double *ph, fpm_loop_margins *mg, fpm_error *err)
{
  fpm_status st = FPM_OK;
  int kc = -1;
  for (int k = 1; k < nf; k++)
    if ((mag[k - 1] > 0) != (mag[k] > 0)) kc = k;
  if (kc < 0) return FPM_OK;
  st =
    bisect(s, f[kc - 1], f[kc], ph[kc - 1], 0, &mg->gain_crossover_hz, &mg->phase_margin_deg, err);
  for (int k = kc; st == FPM_OK && k < nf; k++)
    if (k > 0 && (ph[k - 1] > -180.0) != (ph[k] > -180.0)) {
      st =
        bisect(s, f[k - 1], f[k], ph[k - 1], 1, &mg->phase_crossover_hz, &mg->gain_margin_db, err);
      break;
    }
  for (int k = kc - 1; st == FPM_OK && k > 0; k--)
    if ((ph[k - 1] > -180.0) != (ph[k] > -180.0)) {
      st = bisect(s, f[k - 1], f[k], ph[k - 1], 1, &mg->lower_phase_crossover_hz,
                  &mg->lower_gain_margin_db, err);
      break;
    }
  return st;
}

fpm_status fpm_loop_response(const fpm_model *m_in, int chain, int nf, const double *freq_hz,
                             double *mag_db, double *phase_deg, fpm_loop_margins *mg,
                             fpm_error *err)
{
  fpm_model *own;
  const fpm_model *m;
  loop_sys *s = malloc(sizeof *s);
  fpm_status st = s ? fpm_lin_model(m_in, &own, &m, err)
                    : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st != FPM_OK) {
    free(s);
    return st;
  }
  st = loop_system(m, chain, s, err);
  mg->gain_margin_db = mg->lower_gain_margin_db = INFINITY;
  mg->phase_crossover_hz = mg->lower_phase_crossover_hz = NAN;
  mg->gain_crossover_hz = mg->phase_margin_deg = NAN;
  for (int k = 0; st == FPM_OK && k < nf; k++) {
    double complex L;
    st = loop_gain(s, 2.0 * FPM_PI * freq_hz[k], &L, err);
    mag_db[k] = 20.0 * log10(cabs(L));
    /* the first point on (−360°, 0°], the others continued from it */
    phase_deg[k] = unwrap(L, k ? phase_deg[k - 1] : -180.0);
  }
  if (st == FPM_OK) st = margins(s, nf, freq_hz, mag_db, phase_deg, mg, err);
  fpm_model_free(own);
  free(s);
  return st;
}
