/* linearize.c — natural frequencies and damping at the home pose.
 *
 * At the home pose at rest every input is zero (ρ = ρ_d exactly, η = 0), so
 * the multipliers vanish and the linearization of Eq. (18) is
 *
 *   M δq̈ + C δq̇ + K δq = Gᵀ δλ,   G δq = 0,
 *
 * with K = strain stiffness + k_p on ρ, C = k_d on ρ + the PZT loop
 * c k_f Δψ' Δψᵀ on each link's η (not symmetric: the L-type feedback is not
 * collocated).  The servo as built (docs/servo.md §5) adds its controller
 * states x: the force and voltage they command enter as E x, and
 * ẋ = Gx δq + Hx δq̇ + Ax x; the viscous rail friction adds c_v on ρ (the
 * tanh friction is left out: its slope at rest, F_c/v_s, is an artefact of
 * the smoothing).  With N an orthonormal basis of ker G (LAPACK SVD) the
 * independent dynamics are Nᵀ M N, Nᵀ C N, Nᵀ K N; their eigenvalues come
 * from LAPACK (dsygv for the undamped locked case, dgeev otherwise).
 * Locking the sliders adds the constraints δρ = 0.
 */
#include "flexpm/lapack.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linearize.h"

/* Orthonormal basis of the null space of the rows × n matrix A. */
fpm_status fpm_lin_null_space(int rows, int n, const double *A, fpm_linsys *ls, fpm_error *err)
{
  double a[FPM_NQ_MAX * FPM_NQ_MAX], s[FPM_NQ_MAX], u[1], vt[FPM_NQ_MAX * FPM_NQ_MAX],
    superb[FPM_NQ_MAX];
  memcpy(a, A, sizeof(double) * rows * n);
  lapack_int info =
    fpm_lapack()->dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', rows, n, a, n, s, u, 1, vt, n, superb);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dgesvd failed (info %d)", (int)info);
  int rank = 0;
  for (int i = 0; i < rows && i < n; i++)
    if (s[i] > 1e-10 * s[0]) rank++;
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

/* The controller's blocks of chain i (docs/servo.md §5) from its linear
 * model L: outputs F (on ρ_i) and V (through c Δψ'_j on η_ij); inputs
 * e = −δρ_i, ė = −δρ̇_i, s = Σ_l Δψ_l δη̇_il. */
static void servo_blocks(const fpm_model *m, int i, const fpm_servo_linear *L, fpm_linsys *ls)
{
  const int n = m->n, r = m->r, nx = L->nx, nxs = ls->nxs, rho = FPM_Q_RHO(i);
  for (int a = 0; a < nx; a++) {
    int row = i * nx + a;
    ls->E[rho * nxs + row] = L->C[a];
    for (int j = 0; j < r; j++)
      ls->E[FPM_Q_ETA(r, i, j) * nxs + row] = m->c_pzt * m->ddpsi[j] * L->C[nx + a];
    ls->Gx[row * n + rho] = -L->B[a * 3];
    ls->Hx[row * n + rho] = -L->B[a * 3 + 1];
    for (int l = 0; l < r; l++)
      ls->Hx[row * n + FPM_Q_ETA(r, i, l)] = L->B[a * 3 + 2] * m->dpsi[l];
    for (int b = 0; b < nx; b++)
      ls->Ax[row * nxs + i * nx + b] = L->A[a * nx + b];
  }
}

/* Full M, C, K at the home pose; with_inputs adds the servo (its direct
 * terms and its states), the PZT loop and the viscous rail friction. */
fpm_status fpm_lin_assemble(const fpm_model *m, int with_inputs, double *q, fpm_linsys *ls,
                            fpm_error *err)
{
  const int n = m->n, r = m->r;
  double qd[FPM_NQ_MAX];
  fpm_servo_linear L;
  fpm_status st = fpm_initial_coordinates(m, q, qd, err);
  if (st != FPM_OK) return st;
  ls->n = n;
  ls->nxs = 0;
  fpm_model_mass_matrix(m, q, ls->M);
  memset(ls->C, 0, sizeof ls->C);
  memset(ls->K, 0, sizeof ls->K);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < r; j++)
      for (int l = 0; l < r; l++)
        ls->K[FPM_Q_ETA(r, i, j) * n + FPM_Q_ETA(r, i, l)] = m->K[j][l];
  if (!with_inputs) return FPM_OK;
  /* Ideal PD: D = (k_p, k_d, 0 | 0, 0, −k_f), no states. */
  fpm_servo_linearize(m, &L);
  ls->nxs = 3 * L.nx;
  memset(ls->E, 0, sizeof ls->E);
  memset(ls->Gx, 0, sizeof ls->Gx);
  memset(ls->Hx, 0, sizeof ls->Hx);
  memset(ls->Ax, 0, sizeof ls->Ax);
  for (int i = 0; i < 3; i++) {
    ls->K[FPM_Q_RHO(i) * n + FPM_Q_RHO(i)] += L.D[0]; /* Eq. (31) */
    ls->C[FPM_Q_RHO(i) * n + FPM_Q_RHO(i)] += L.D[1];
    if (m->p.friction_viscous != 0.0) /* docs/servo.md §2 */
      ls->C[FPM_Q_RHO(i) * n + FPM_Q_RHO(i)] += m->p.friction_viscous;
    double kf = -L.D[5];
    for (int j = 0; j < r; j++) /* Eqs. (32)–(33) */
      for (int l = 0; l < r; l++)
        ls->C[FPM_Q_ETA(r, i, j) * n + FPM_Q_ETA(r, i, l)] +=
          m->c_pzt * kf * m->ddpsi[j] * m->dpsi[l];
    servo_blocks(m, i, &L, ls);
  }
  return FPM_OK;
}

void fpm_lin_inputs_dot(const fpm_model *m, const fpm_model_dot *md, fpm_linsys *d)
{
  const int n = m->n, r = m->r;
  fpm_servo_linear L, dL;
  fpm_servo_linearize(m, &L);
  fpm_servo_linearize_dot(m, md, &dL);
  const int nx = L.nx, nxs = 3 * nx;
  d->n = n;
  d->nxs = nxs;
  memset(d->C, 0, sizeof d->C);
  memset(d->K, 0, sizeof d->K);
  memset(d->E, 0, sizeof d->E);
  memset(d->Gx, 0, sizeof d->Gx);
  memset(d->Hx, 0, sizeof d->Hx);
  memset(d->Ax, 0, sizeof d->Ax);
  double kf = -L.D[5], dkf = -dL.D[5];
  for (int i = 0; i < 3; i++) {
    const int rho = FPM_Q_RHO(i);
    d->K[rho * n + rho] = dL.D[0];
    d->C[rho * n + rho] = dL.D[1];
    for (int j = 0; j < r; j++)
      for (int l = 0; l < r; l++)
        /* δ(c k_f Δψ'_j Δψ_l) */
        d->C[FPM_Q_ETA(r, i, j) * n + FPM_Q_ETA(r, i, l)] =
          md->c_pzt * kf * m->ddpsi[j] * m->dpsi[l] + m->c_pzt * dkf * m->ddpsi[j] * m->dpsi[l] +
          m->c_pzt * kf * (md->ddpsi[j] * m->dpsi[l] + m->ddpsi[j] * md->dpsi[l]);
    for (int a = 0; a < nx; a++) {
      int row = i * nx + a;
      d->E[rho * nxs + row] = dL.C[a];
      for (int j = 0; j < r; j++)
        d->E[FPM_Q_ETA(r, i, j) * nxs + row] =
          (md->c_pzt * m->ddpsi[j] + m->c_pzt * md->ddpsi[j]) * L.C[nx + a] +
          m->c_pzt * m->ddpsi[j] * dL.C[nx + a];
      d->Gx[row * n + rho] = -dL.B[a * 3];
      d->Hx[row * n + rho] = -dL.B[a * 3 + 1];
      for (int l = 0; l < r; l++)
        d->Hx[row * n + FPM_Q_ETA(r, i, l)] =
          dL.B[a * 3 + 2] * m->dpsi[l] + L.B[a * 3 + 2] * md->dpsi[l];
      for (int b = 0; b < nx; b++)
        d->Ax[row * nxs + i * nx + b] = dL.A[a * nx + b];
    }
  }
}

void fpm_lin_reduce_right(const fpm_linsys *ls, const double *A, int rows, double *R)
{
  const int n = ls->n, k = ls->k;
  for (int i = 0; i < rows; i++)
    for (int j = 0; j < k; j++) {
      double s = 0.0;
      for (int l = 0; l < n; l++)
        s += A[i * n + l] * ls->N[l * k + j];
      R[i * k + j] = s;
    }
}

void fpm_lin_reduce_left(const fpm_linsys *ls, const double *E, int cols, double *R)
{
  const int n = ls->n, k = ls->k;
  for (int i = 0; i < k; i++)
    for (int j = 0; j < cols; j++) {
      double s = 0.0;
      for (int l = 0; l < n; l++)
        s += ls->N[l * k + i] * E[l * cols + j];
      R[i * cols + j] = s;
    }
}

void fpm_lin_state_matrix(const fpm_linsys *ls, const double *MK, int ldk, const double *MC,
                          int ldc, const double *ME, int lde, double *A)
{
  const int k = ls->k, nxs = ls->nxs, dim = 2 * k + nxs;
  memset(A, 0, sizeof(double) * (size_t)(dim * dim));
  for (int i = 0; i < k; i++) {
    A[i * dim + k + i] = 1.0;
    for (int j = 0; j < k; j++) {
      A[(k + i) * dim + j] = -MK[i * ldk + j];
      A[(k + i) * dim + k + j] = -MC[i * ldc + j];
    }
    for (int c = 0; c < nxs; c++)
      A[(k + i) * dim + 2 * k + c] = ME[i * lde + c];
  }
  if (nxs == 0) return;
  double GN[FPM_NXS_MAX * FPM_NQ_MAX], HN[FPM_NXS_MAX * FPM_NQ_MAX];
  fpm_lin_reduce_right(ls, ls->Gx, nxs, GN);
  fpm_lin_reduce_right(ls, ls->Hx, nxs, HN);
  for (int a = 0; a < nxs; a++) {
    for (int j = 0; j < k; j++) {
      A[(2 * k + a) * dim + j] = GN[a * k + j];
      A[(2 * k + a) * dim + k + j] = HN[a * k + j];
    }
    for (int b = 0; b < nxs; b++)
      A[(2 * k + a) * dim + 2 * k + b] = ls->Ax[a * nxs + b];
  }
}

fpm_status fpm_lin_model(const fpm_model *m, fpm_model **own, const fpm_model **use, fpm_error *err)
{
  *own = NULL;
  *use = m;
  if (!m->sv.sampled) return FPM_OK;
  fpm_params p = m->p;
  p.loop_delay += 0.5 / p.sample_rate;
  p.sample_rate = 0.0;
  fpm_status st = fpm_model_create(&p, own, err);
  if (st == FPM_OK) *use = *own;
  return st;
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
  if (k == 0) return FPM_OK;
  lapack_int info = fpm_lapack()->dsygv(LAPACK_ROW_MAJOR, 1, 'N', 'U', k, Kr, k, Mr, k, w);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dsygv failed (info %d)", (int)info);
  for (int i = 0; i < k; i++) {
    if (w[i] > 0.0) {
      md->freq_hz[md->nmodes] = sqrt(w[i]) / (2.0 * FPM_PI);
      md->damping_ratio[md->nmodes++] = 0.0;
    } else {
      md->real_poles[md->nreal++] = 0.0; /* a mechanism (zero-stiffness) mode */
    }
  }
  sort_modes(md);
  return FPM_OK;
}

/* Damped: eigenvalues of [[0, I, 0], [−Mr⁻¹Kr, −Mr⁻¹Cr, Mr⁻¹NᵀE], [Gx N, Hx N, Ax]]. */
static fpm_status damped_modes(const fpm_linsys *ls, fpm_modes *md, fpm_error *err)
{
  const int k = ls->k, nxs = ls->nxs, k2 = 2 * k + nxs, nb = 2 * k + nxs;
  double Mr[FPM_NQ_MAX * FPM_NQ_MAX], Kr[FPM_NQ_MAX * FPM_NQ_MAX], Cr[FPM_NQ_MAX * FPM_NQ_MAX];
  double A[FPM_LIN_MAX * FPM_LIN_MAX], wr[FPM_LIN_MAX], wi[FPM_LIN_MAX], vdum[1];
  double Er[FPM_NQ_MAX * FPM_NXS_MAX];
  lapack_int ipiv[FPM_NQ_MAX];
  fpm_lin_reduce(ls, ls->M, Mr);
  fpm_lin_reduce(ls, ls->K, Kr);
  fpm_lin_reduce(ls, ls->C, Cr);
  fpm_lin_reduce_left(ls, ls->E, nxs, Er);
  memset(md, 0, sizeof *md);
  md->stable = 1;
  if (k == 0) return FPM_OK;
  /* Mr⁻¹ [Kr Cr NᵀE] in one solve with k × (2k + nxs) right-hand side. */
  double B[FPM_NQ_MAX * FPM_LIN_MAX];
  for (int i = 0; i < k; i++) {
    for (int j = 0; j < k; j++) {
      B[i * nb + j] = Kr[i * k + j];
      B[i * nb + k + j] = Cr[i * k + j];
    }
    for (int c = 0; c < nxs; c++)
      B[i * nb + 2 * k + c] = Er[i * nxs + c];
  }
  lapack_int info = fpm_lapack()->dgesv(LAPACK_ROW_MAJOR, k, nb, Mr, k, ipiv, B, nb);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_SINGULAR, -1, 0, "reduced mass matrix is singular");
  fpm_lin_state_matrix(ls, B, nb, B + k, nb, B + 2 * k, nb, A);
  info = fpm_lapack()->dgeev(LAPACK_ROW_MAJOR, 'N', 'N', k2, A, k2, wr, wi, vdum, 1, vdum, 1);
  if (info != 0)
    return fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "LAPACK dgeev failed (info %d)", (int)info);
  double scale = 0.0;
  for (int i = 0; i < k2; i++)
    scale = fmax(scale, hypot(wr[i], wi[i]));
  for (int i = 0; i < k2; i++) {
    double mag = hypot(wr[i], wi[i]);
    if (fabs(wi[i]) > 1e-9 * scale) {
      if (wi[i] < 0.0) continue; /* one of each conjugate pair */
      md->freq_hz[md->nmodes] = mag / (2.0 * FPM_PI);
      md->damping_ratio[md->nmodes++] = -wr[i] / mag;
    } else {
      md->real_poles[md->nreal++] = wr[i];
    }
    if (wr[i] > 1e-12 * scale) md->stable = 0;
  }
  sort_modes(md);
  return FPM_OK;
}

fpm_status fpm_linearize_modes(const fpm_model *m_in, fpm_modes *locked, fpm_modes *closed_loop,
                               fpm_error *err)
{
  double q[FPM_NQ_MAX], G[(6 + 3) * FPM_NQ_MAX];
  fpm_model *own;
  const fpm_model *m;
  fpm_status st = fpm_lin_model(m_in, &own, &m, err);
  if (st != FPM_OK) return st;
  const int n = m->n;
  fpm_linsys *ls = malloc(sizeof *ls);
  if (!ls) {
    fpm_model_free(own);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  st = fpm_lin_assemble(m, 0, q, ls, err);
  if (st == FPM_OK) {
    /* Sliders locked: Γ = 0 and δρ_i = 0. */
    fpm_model_constraint_jacobian(m, q, G);
    memset(G + 6 * n, 0, sizeof(double) * 3 * n);
    for (int i = 0; i < 3; i++)
      G[(6 + i) * n + FPM_Q_RHO(i)] = 1.0;
    st = fpm_lin_null_space(9, n, G, ls, err);
  }
  if (st == FPM_OK) st = undamped_modes(ls, locked, err);
  if (st == FPM_OK) st = fpm_lin_assemble(m, 1, q, ls, err);
  if (st == FPM_OK) {
    fpm_model_constraint_jacobian(m, q, G);
    st = fpm_lin_null_space(6, n, G, ls, err);
  }
  if (st == FPM_OK) st = damped_modes(ls, closed_loop, err);
  free(ls);
  fpm_model_free(own);
  return st;
}
