/* linearize.c — natural frequencies and damping at the home pose.
 *
 * At the home pose at rest every input is zero (ρ = ρ_d exactly, η = 0), so
 * the multipliers vanish and the linearization of Eq. (18) is
 *
 *   M δq̈ + C δq̇ + K δq = Gᵀ δλ,   G δq = 0,
 *
 * with K = strain stiffness + k_p on ρ, C = k_d on ρ + the PZT loop
 * c k_f Δψ' Δψᵀ on each link's η (not symmetric: the L-type feedback is not
 * collocated).  With N an orthonormal basis of ker G (LAPACK SVD) the
 * independent dynamics are Nᵀ M N, Nᵀ C N, Nᵀ K N; their eigenvalues come
 * from LAPACK (dsygv for the undamped locked case, dgeev otherwise).
 * Locking the sliders adds the constraints δρ = 0.
 */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linearize.h"

/* Orthonormal basis of the null space of the rows × n matrix A. */
fpm_status fpm_lin_null_space(int rows, int n, const double *A, fpm_linsys *ls, fpm_error *err)
{
  double a[(6 + 3) * FPM_NQ_MAX], s[FPM_NQ_MAX], u[1], vt[FPM_NQ_MAX * FPM_NQ_MAX], superb[FPM_NQ_MAX];
  memcpy(a, A, sizeof(double) * rows * n);
  lapack_int info = LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', rows, n, a, n, s, u, 1, vt, n,
                                   superb);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dgesvd failed (info %d)",
                         (int)info);
  int rank = 0;
  for (int i = 0; i < rows && i < n; i++)
    if (s[i] > 1e-10 * s[0])
      rank++;
  if (rank < rows)
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0,
                         "the constraint Jacobian at the home pose has rank %d < %d", rank, rows);
  ls->k = n - rank;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < ls->k; j++)
      ls->N[i * ls->k + j] = vt[(rank + j) * n + i];
  return FPM_OK;
}

/* R = Nᵀ A N (k × k) for a full n × n matrix A. */
void fpm_lin_reduce(const fpm_linsys *ls, const double *A, double *R)
{
  const int n = ls->n, k = ls->k;
  double AN[FPM_NQ_MAX * FPM_NQ_MAX];
  for (int i = 0; i < n; i++)
    for (int j = 0; j < k; j++) {
      double s = 0.0;
      for (int l = 0; l < n; l++)
        s += A[i * n + l] * ls->N[l * k + j];
      AN[i * k + j] = s;
    }
  for (int i = 0; i < k; i++)
    for (int j = 0; j < k; j++) {
      double s = 0.0;
      for (int l = 0; l < n; l++)
        s += ls->N[l * k + i] * AN[l * k + j];
      R[i * k + j] = s;
    }
}

/* Full M, C, K at the home pose; with_inputs adds the PD and PZT loops. */
fpm_status fpm_lin_assemble(const fpm_model *m, int with_inputs, double *q, fpm_linsys *ls,
                            fpm_error *err)
{
  const int n = m->n, r = m->r;
  double qd[FPM_NQ_MAX];
  fpm_status st = fpm_initial_coordinates(m, q, qd, err);
  if (st != FPM_OK)
    return st;
  ls->n = n;
  fpm_model_mass_matrix(m, q, ls->M);
  memset(ls->C, 0, sizeof ls->C);
  memset(ls->K, 0, sizeof ls->K);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < r; j++)
      for (int l = 0; l < r; l++)
        ls->K[FPM_Q_ETA(r, i, j) * n + FPM_Q_ETA(r, i, l)] = m->K[j][l];
  if (!with_inputs)
    return FPM_OK;
  for (int i = 0; i < 3; i++) {
    ls->K[FPM_Q_RHO(i) * n + FPM_Q_RHO(i)] += m->p.kp;   /* Eq. (31) */
    ls->C[FPM_Q_RHO(i) * n + FPM_Q_RHO(i)] += m->p.kd;
    for (int j = 0; j < r; j++)                          /* Eqs. (32)–(33) */
      for (int l = 0; l < r; l++)
        ls->C[FPM_Q_ETA(r, i, j) * n + FPM_Q_ETA(r, i, l)] +=
            m->c_pzt * m->p.kf * m->ddpsi[j] * m->dpsi[l];
  }
  return FPM_OK;
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Sort the oscillatory modes by frequency (damping ratio follows). */
static void sort_modes(fpm_modes *md)
{
  for (int i = 1; i < md->nmodes; i++)
    for (int j = i; j > 0 && md->freq_hz[j] < md->freq_hz[j - 1]; j--) {
      double f = md->freq_hz[j], z = md->damping_ratio[j];
      md->freq_hz[j] = md->freq_hz[j - 1];
      md->damping_ratio[j] = md->damping_ratio[j - 1];
      md->freq_hz[j - 1] = f;
      md->damping_ratio[j - 1] = z;
    }
  qsort(md->real_poles, (size_t)md->nreal, sizeof(double), cmp_double);
}

/* Undamped: ω² from the symmetric-definite pencil (Kr, Mr). */
static fpm_status undamped_modes(const fpm_linsys *ls, fpm_modes *md, fpm_error *err)
{
  const int k = ls->k;
  double Mr[FPM_NQ_MAX * FPM_NQ_MAX], Kr[FPM_NQ_MAX * FPM_NQ_MAX], w[FPM_NQ_MAX];
  fpm_lin_reduce(ls, ls->M, Mr);
  fpm_lin_reduce(ls, ls->K, Kr);
  memset(md, 0, sizeof *md);
  md->stable = 1;
  if (k == 0)
    return FPM_OK;
  lapack_int info = LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'N', 'U', k, Kr, k, Mr, k, w);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dsygv failed (info %d)",
                         (int)info);
  for (int i = 0; i < k; i++) {
    if (w[i] > 0.0) {
      md->freq_hz[md->nmodes] = sqrt(w[i]) / (2.0 * FPM_PI);
      md->damping_ratio[md->nmodes++] = 0.0;
    } else {
      md->real_poles[md->nreal++] = 0.0;   /* a mechanism (zero-stiffness) mode */
    }
  }
  sort_modes(md);
  return FPM_OK;
}

/* Damped: eigenvalues of [[0, I], [−Mr⁻¹Kr, −Mr⁻¹Cr]]. */
static fpm_status damped_modes(const fpm_linsys *ls, fpm_modes *md, fpm_error *err)
{
  const int k = ls->k, k2 = 2 * k;
  double Mr[FPM_NQ_MAX * FPM_NQ_MAX], Kr[FPM_NQ_MAX * FPM_NQ_MAX], Cr[FPM_NQ_MAX * FPM_NQ_MAX];
  double A[4 * FPM_NQ_MAX * FPM_NQ_MAX], wr[2 * FPM_NQ_MAX], wi[2 * FPM_NQ_MAX], vdum[1];
  lapack_int ipiv[FPM_NQ_MAX];
  fpm_lin_reduce(ls, ls->M, Mr);
  fpm_lin_reduce(ls, ls->K, Kr);
  fpm_lin_reduce(ls, ls->C, Cr);
  memset(md, 0, sizeof *md);
  md->stable = 1;
  if (k == 0)
    return FPM_OK;
  /* Mr⁻¹ [Kr Cr] in one solve with k × 2k right-hand side. */
  double B[FPM_NQ_MAX * 2 * FPM_NQ_MAX];
  for (int i = 0; i < k; i++)
    for (int j = 0; j < k; j++) {
      B[i * 2 * k + j] = Kr[i * k + j];
      B[i * 2 * k + k + j] = Cr[i * k + j];
    }
  lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, k, 2 * k, Mr, k, ipiv, B, 2 * k);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "reduced mass matrix is singular");
  memset(A, 0, sizeof(double) * k2 * k2);
  for (int i = 0; i < k; i++) {
    A[i * k2 + k + i] = 1.0;
    for (int j = 0; j < 2 * k; j++)
      A[(k + i) * k2 + j] = -B[i * 2 * k + j];
  }
  info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', k2, A, k2, wr, wi, vdum, 1, vdum, 1);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dgeev failed (info %d)",
                         (int)info);
  double scale = 0.0;
  for (int i = 0; i < k2; i++)
    scale = fmax(scale, hypot(wr[i], wi[i]));
  for (int i = 0; i < k2; i++) {
    double mag = hypot(wr[i], wi[i]);
    if (fabs(wi[i]) > 1e-9 * scale) {
      if (wi[i] < 0.0)
        continue;   /* one of each conjugate pair */
      md->freq_hz[md->nmodes] = mag / (2.0 * FPM_PI);
      md->damping_ratio[md->nmodes++] = -wr[i] / mag;
    } else {
      md->real_poles[md->nreal++] = wr[i];
    }
    if (wr[i] > 1e-12 * scale)
      md->stable = 0;
  }
  sort_modes(md);
  return FPM_OK;
}

fpm_status fpm_linearize_modes(const fpm_model *m, fpm_modes *locked,
                               fpm_modes *closed_loop, fpm_error *err)
{
  const int n = m->n;
  double q[FPM_NQ_MAX], G[(6 + 3) * FPM_NQ_MAX];
  fpm_linsys *ls = malloc(sizeof *ls);
  if (!ls)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  fpm_status st = fpm_lin_assemble(m, 0, q, ls, err);
  if (st == FPM_OK) {
    /* Sliders locked: Γ = 0 and δρ_i = 0. */
    fpm_model_constraint_jacobian(m, q, G);
    memset(G + 6 * n, 0, sizeof(double) * 3 * n);
    for (int i = 0; i < 3; i++)
      G[(6 + i) * n + FPM_Q_RHO(i)] = 1.0;
    st = fpm_lin_null_space(9, n, G, ls, err);
  }
  if (st == FPM_OK)
    st = undamped_modes(ls, locked, err);
  if (st == FPM_OK)
    st = fpm_lin_assemble(m, 1, q, ls, err);
  if (st == FPM_OK) {
    fpm_model_constraint_jacobian(m, q, G);
    st = fpm_lin_null_space(6, n, G, ls, err);
  }
  if (st == FPM_OK)
    st = damped_modes(ls, closed_loop, err);
  free(ls);
  return st;
}
