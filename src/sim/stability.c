/* stability.c — closed-loop damping ratios at the home pose and their
 * gradients with respect to the design parameters, by eigenvalue
 * perturbation.
 *
 * With A = [[0, I], [−M⁻¹K, −M⁻¹C]] on the independent coordinates
 * (linearize.h) and a simple eigenvalue λ with right and left eigenvectors
 * v, u (uᴴA = λuᴴ):  dλ/dp = uᴴ (dA/dp) v / (uᴴ v),  with
 * dA/dp = [[0, 0], [−M⁻¹(dK − dM M⁻¹K), −M⁻¹(dC − dM M⁻¹C)]].
 * The null-space basis depends on the pose only, not on the design
 * parameters, so dM, dC, dK reduce with the same basis.  ζ = −Re λ/|λ|.
 */
#include <complex.h>
#include "flexpm/lapack.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linearize.h"
#include "flexpm/kernel.h"

#define KMAX (3 + 3 * FPM_MAX_MODES)
#define DMAX FPM_LIN_MAX

/* dM (full n × n) and, in d, dC, dK and the controller blocks of the
 * closed loop at the home pose for md. */
static void matrix_derivatives(const fpm_model *m, const double *q, const fpm_model_dot *md,
                               double *dM, fpm_linsys *d)
{
  const int n = m->n, r = m->r, nc = 2 + r;
  static const double zero3[3] = {0, 0, 0};
  memset(dM, 0, sizeof(double) * n * n);
  fpm_lin_inputs_dot(m, md, d); /* servo and PZT loops, docs/servo.md §5 */
  double *dK = d->K;
  for (int i = 0; i < 3; i++) {
    fpm_chain_state s, ds;
    fpm_chain_terms ct;
    fpm_chain_dterms dt;
    fpm_chain_gather(m, i, q, NULL, &s);
    memset(&ds, 0, sizeof ds);
    fpm_chain_eval(m, i, &s, q + 6, zero3, 0.0, 0.0, &ct);
    fpm_chain_tangent(m, i, &s, &ct, &ds, zero3, zero3, zero3, 0.0, 0.0, 0.0, md, &dt);
    for (int a = 0; a < nc; a++)
      for (int b = 0; b < nc; b++)
        dM[fpm_chain_col(m, i, a) * n + fpm_chain_col(m, i, b)] = dt.dM[a * nc + b];
    for (int j = 0; j < r; j++)
      for (int l = 0; l < r; l++) {
        int a = FPM_Q_ETA(r, i, j), b = FPM_Q_ETA(r, i, l);
        dK[a * n + b] = md->EI_rel * m->K[j][l];
      }
  }
  dM[6 * n + 6] = dM[7 * n + 7] = md->mp;
  dM[8 * n + 8] = md->Ip;
}

/* X = Mr⁻¹ B for a k × cols right-hand side (LU of a copy of Mr). */
static int solve_mass_n(int k, const double *Mr, const double *B, int cols, double *X)
{
  double LU[KMAX * KMAX];
  lapack_int ipiv[KMAX];
  if (cols == 0) return 0;
  memcpy(LU, Mr, sizeof(double) * k * k);
  memcpy(X, B, sizeof(double) * k * cols);
  return fpm_lapack()->dgesv(LAPACK_ROW_MAJOR, k, cols, LU, k, ipiv, X, cols) == 0 ? 0 : -1;
}

/* X = Mr⁻¹ B for k × k matrices. */
static int solve_mass(int k, const double *Mr, const double *B, double *X)
{
  return solve_mass_n(k, Mr, B, k, X);
}

/* The rows of dA that are not zero: the mechanical ones, −Mr⁻¹ K',
 * −Mr⁻¹ C', (Mr⁻¹NᵀE)', and those of the controller states (docs/servo.md
 * §5), (Gx N)', (Hx N)', Ax'. */
typedef struct {
  double KK[KMAX * KMAX], CC[KMAX * KMAX], EE[KMAX * FPM_NXS_MAX];
  double GN[FPM_NXS_MAX * KMAX], HN[FPM_NXS_MAX * KMAX], AX[FPM_NXS_MAX * FPM_NXS_MAX];
} lower_blocks;

/* uᴴ dA v over those rows. */
static double complex quad_form(int k, int nxs, const lower_blocks *d, const double complex *u,
                                const double complex *v)
{
  double complex s = 0.0;
  for (int i = 0; i < k; i++) {
    double complex w = 0.0;
    for (int j = 0; j < k; j++)
      w += d->KK[i * k + j] * v[j] + d->CC[i * k + j] * v[k + j];
    s += conj(u[k + i]) * w;
  }
  if (nxs == 0) return s;
  for (int i = 0; i < k; i++) {
    double complex w = 0.0;
    for (int c = 0; c < nxs; c++)
      w += d->EE[i * nxs + c] * v[2 * k + c];
    s += conj(u[k + i]) * w;
  }
  for (int a = 0; a < nxs; a++) {
    double complex w = 0.0;
    for (int j = 0; j < k; j++)
      w += d->GN[a * k + j] * v[j] + d->HN[a * k + j] * v[k + j];
    for (int b = 0; b < nxs; b++)
      w += d->AX[a * nxs + b] * v[2 * k + b];
    s += conj(u[2 * k + a]) * w;
  }
  return s;
}

/* Column j of LAPACK's real-format eigenvectors as a complex vector. */
static void eigvec(int k2, const double *V, const double *wi, int j, double complex *out)
{
  for (int i = 0; i < k2; i++) {
    if (wi[j] == 0.0)
      out[i] = V[i * k2 + j];
    else if (wi[j] > 0.0)
      out[i] = V[i * k2 + j] + I * V[i * k2 + j + 1];
    else
      out[i] = V[i * k2 + j - 1] - I * V[i * k2 + j];
  }
}

typedef struct {
  int k, nxs, dim; /* dim = 2k + nxs */
  double Mr[KMAX * KMAX], Kr[KMAX * KMAX], Cr[KMAX * KMAX];
  double ME[KMAX * FPM_NXS_MAX]; /* Mr⁻¹ NᵀE */
  double A[DMAX * DMAX];
  double wr[DMAX], wi[DMAX], VL[DMAX * DMAX], VR[DMAX * DMAX];
} eig_work;

static fpm_status closed_loop(const fpm_model *m, fpm_linsys *ls, double *q, eig_work *w,
                              fpm_error *err)
{
  double G[6 * FPM_NQ_MAX], MK[KMAX * KMAX], MC[KMAX * KMAX], Er[KMAX * FPM_NXS_MAX];
  fpm_status st = fpm_lin_assemble(m, 1, q, ls, err);
  if (st != FPM_OK) return st;
  fpm_model_constraint_jacobian(m, q, G);
  if ((st = fpm_lin_null_space(6, m->n, G, ls, err)) != FPM_OK) return st;
  const int k = w->k = ls->k, nxs = w->nxs = ls->nxs, k2 = w->dim = 2 * k + nxs;
  fpm_lin_reduce(ls, ls->M, w->Mr);
  fpm_lin_reduce(ls, ls->K, w->Kr);
  fpm_lin_reduce(ls, ls->C, w->Cr);
  fpm_lin_reduce_left(ls, ls->E, nxs, Er);
  if (solve_mass(k, w->Mr, w->Kr, MK) || solve_mass(k, w->Mr, w->Cr, MC) ||
      solve_mass_n(k, w->Mr, Er, nxs, w->ME))
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "reduced mass matrix is singular");
  fpm_lin_state_matrix(ls, MK, k, MC, k, w->ME, nxs, w->A);
  double Ac[DMAX * DMAX];
  memcpy(Ac, w->A, sizeof(double) * k2 * k2);
  if (fpm_lapack()->dgeev(LAPACK_ROW_MAJOR, 'V', 'V', k2, Ac, k2, w->wr, w->wi, w->VL, k2, w->VR,
                          k2))
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dgeev failed");
  return FPM_OK;
}

/* The controller rows of dA and (Mr⁻¹NᵀE)' = Mr⁻¹ (Nᵀ dE − dMr Mr⁻¹NᵀE). */
static int servo_rows(const fpm_linsys *ls, const fpm_linsys *dl, const eig_work *w,
                      const double *dMr, lower_blocks *d)
{
  const int k = w->k, nxs = w->nxs;
  double T[KMAX * FPM_NXS_MAX];
  fpm_lin_reduce_left(ls, dl->E, nxs, T);
  for (int i = 0; i < k; i++)
    for (int c = 0; c < nxs; c++) {
      double a = 0.0;
      for (int l = 0; l < k; l++)
        a += dMr[i * k + l] * w->ME[l * nxs + c];
      T[i * nxs + c] -= a;
    }
  if (solve_mass_n(k, w->Mr, T, nxs, d->EE)) return -1;
  fpm_lin_reduce_right(ls, dl->Gx, nxs, d->GN);
  fpm_lin_reduce_right(ls, dl->Hx, nxs, d->HN);
  memcpy(d->AX, dl->Ax, sizeof(double) * nxs * nxs);
  return 0;
}

/* dA's non-zero rows for design direction md. */
static int dA_blocks(const fpm_model *m, const fpm_linsys *ls, const double *q, const eig_work *w,
                     const fpm_model_dot *md, lower_blocks *d)
{
  const int n = m->n, k = w->k;
  double *dM = malloc(sizeof(double) * n * n), dMr[KMAX * KMAX], dCr[KMAX * KMAX];
  double dKr[KMAX * KMAX], MK[KMAX * KMAX], MC[KMAX * KMAX], T1[KMAX * KMAX], T2[KMAX * KMAX];
  fpm_linsys *dl = malloc(sizeof *dl);
  if (!dM || !dl) {
    free(dM);
    free(dl);
    return -1;
  }
  matrix_derivatives(m, q, md, dM, dl);
  fpm_lin_reduce(ls, dM, dMr);
  fpm_lin_reduce(ls, dl->C, dCr);
  fpm_lin_reduce(ls, dl->K, dKr);
  free(dM);
  int bad = w->nxs > 0 && servo_rows(ls, dl, w, dMr, d) != 0;
  free(dl);
  if (bad || solve_mass(k, w->Mr, w->Kr, MK) || solve_mass(k, w->Mr, w->Cr, MC)) return -1;
  /* dK − dM M⁻¹K and dC − dM M⁻¹C, then −M⁻¹(…) */
  for (int i = 0; i < k; i++)
    for (int j = 0; j < k; j++) {
      double a = 0.0, b = 0.0;
      for (int l = 0; l < k; l++) {
        a += dMr[i * k + l] * MK[l * k + j];
        b += dMr[i * k + l] * MC[l * k + j];
      }
      T1[i * k + j] = dKr[i * k + j] - a;
      T2[i * k + j] = dCr[i * k + j] - b;
    }
  if (solve_mass(k, w->Mr, T1, d->KK) || solve_mass(k, w->Mr, T2, d->CC)) return -1;
  for (int i = 0; i < k * k; i++) {
    d->KK[i] = -d->KK[i];
    d->CC[i] = -d->CC[i];
  }
  return 0;
}

static void swap_eig(fpm_stability *s, int a, int b, int np)
{
  double t, d[FPM_NDESIGN];
  t = s->eig_re[a];
  s->eig_re[a] = s->eig_re[b];
  s->eig_re[b] = t;
  t = s->eig_im[a];
  s->eig_im[a] = s->eig_im[b];
  s->eig_im[b] = t;
  memcpy(d, s->deig_re[a], sizeof(double) * (size_t)np);
  memcpy(s->deig_re[a], s->deig_re[b], sizeof(double) * (size_t)np);
  memcpy(s->deig_re[b], d, sizeof(double) * (size_t)np);
  memcpy(d, s->deig_im[a], sizeof(double) * (size_t)np);
  memcpy(s->deig_im[a], s->deig_im[b], sizeof(double) * (size_t)np);
  memcpy(s->deig_im[b], d, sizeof(double) * (size_t)np);
}

static int eig_before(const fpm_stability *s, int a, int b)
{
  double ma = hypot(s->eig_re[a], s->eig_im[a]), mb = hypot(s->eig_re[b], s->eig_im[b]);
  return ma < mb || (ma == mb && s->eig_im[a] < s->eig_im[b]);
}

/* Order modes by frequency and real poles by value, so that a constraint
 * index keeps meaning the same mode while the design changes. */
static void sort_stability(fpm_stability *s, int np)
{
  for (int i = 1; i < s->neig; i++)
    for (int j = i; j > 0 && eig_before(s, j, j - 1); j--)
      swap_eig(s, j, j - 1, np);
  for (int i = 1; i < s->nmodes; i++)
    for (int j = i; j > 0 && s->freq_hz[j] < s->freq_hz[j - 1]; j--) {
      double t = s->freq_hz[j], z = s->zeta[j], dz[FPM_NDESIGN];
      memcpy(dz, s->dzeta[j], sizeof(double) * (size_t)np);
      s->freq_hz[j] = s->freq_hz[j - 1];
      s->zeta[j] = s->zeta[j - 1];
      memcpy(s->dzeta[j], s->dzeta[j - 1], sizeof(double) * (size_t)np);
      s->freq_hz[j - 1] = t;
      s->zeta[j - 1] = z;
      memcpy(s->dzeta[j - 1], dz, sizeof(double) * (size_t)np);
    }
  for (int i = 1; i < s->nreal; i++)
    for (int j = i; j > 0 && s->real_pole[j] < s->real_pole[j - 1]; j--) {
      double t = s->real_pole[j], dr[FPM_NDESIGN];
      memcpy(dr, s->dreal[j], sizeof(double) * (size_t)np);
      s->real_pole[j] = s->real_pole[j - 1];
      memcpy(s->dreal[j], s->dreal[j - 1], sizeof(double) * (size_t)np);
      s->real_pole[j - 1] = t;
      memcpy(s->dreal[j - 1], dr, sizeof(double) * (size_t)np);
    }
}

fpm_status fpm_stability_margins(const fpm_model *m_in, const int *ids, int np, fpm_stability *out,
                                 fpm_error *err)
{
  fpm_model *own = NULL;
  const fpm_model *m = m_in;
  fpm_linsys *ls = malloc(sizeof *ls);
  eig_work *w = malloc(sizeof *w);
  lower_blocks *d = malloc(sizeof *d * (size_t)(np > 0 ? np : 1));
  double q[FPM_NQ_MAX];
  memset(out, 0, sizeof *out);
  fpm_status st = ls && w && d ? fpm_lin_model(m_in, &own, &m, err)
                               : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st == FPM_OK) st = closed_loop(m, ls, q, w, err);
  for (int p = 0; st == FPM_OK && p < np; p++) {
    fpm_model_dot md;
    fpm_design_model_dot(m, (fpm_design_id)ids[p], &md);
    if (dA_blocks(m, ls, q, w, &md, &d[p]) != 0)
      st = fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "reduced mass matrix is singular");
  }
  if (st == FPM_OK) {
    const int k2 = w->dim;
    double scale = 0.0;
    out->stable = 1;
    for (int j = 0; j < k2; j++)
      scale = fmax(scale, hypot(w->wr[j], w->wi[j]));
    for (int j = 0; j < k2; j++) {
      double complex lam = w->wr[j] + I * w->wi[j], u[DMAX], v[DMAX];
      int oscill = fabs(w->wi[j]) > 1e-9 * scale;
      eigvec(k2, w->VR, w->wi, j, v);
      eigvec(k2, w->VL, w->wi, j, u);
      double complex uv = 0.0;
      for (int i = 0; i < k2; i++)
        uv += conj(u[i]) * v[i];
      int e = out->neig++;
      out->eig_re[e] = creal(lam);
      out->eig_im[e] = cimag(lam);
      for (int p = 0; p < np; p++) {
        double complex dl = quad_form(w->k, w->nxs, &d[p], u, v) / uv;
        out->deig_re[e][p] = creal(dl);
        out->deig_im[e][p] = cimag(dl);
      }
      if (oscill && w->wi[j] < 0.0) continue; /* one of each conjugate pair in the mode lists */
      double mag = cabs(lam);
      if (oscill) {
        int c = out->nmodes++;
        out->freq_hz[c] = mag / (2.0 * FPM_PI);
        out->zeta[c] = -creal(lam) / mag;
        for (int p = 0; p < np; p++) {
          double complex dl = quad_form(w->k, w->nxs, &d[p], u, v) / uv;
          double dmag = (creal(lam) * creal(dl) + cimag(lam) * cimag(dl)) / mag;
          out->dzeta[c][p] = -(creal(dl) * mag - creal(lam) * dmag) / (mag * mag);
        }
        out->stable &= out->zeta[c] > 0.0;
      } else {
        int c = out->nreal++;
        out->real_pole[c] = creal(lam);
        for (int p = 0; p < np; p++)
          out->dreal[c][p] = creal(quad_form(w->k, w->nxs, &d[p], u, v) / uv);
        out->stable &= creal(lam) < 0.0;
      }
    }
  }
  if (st == FPM_OK) sort_stability(out, np);
  free(ls);
  free(w);
  free(d);
  fpm_model_free(own);
  return st;
}
