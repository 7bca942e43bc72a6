/* linearize.h — internal: the linearization at the home pose (reduced
 * mass, damping and stiffness on the null space of the constraint
 * Jacobian), shared by flexpm modes (linearize.c) and the stability
 * margins with their eigenvalue-perturbation gradients (stability.c). */
#ifndef FPM_LINEARIZE_H
#define FPM_LINEARIZE_H

#include "sim_impl.h"

/* The first-order state of the closed loop at most: (δz, δż, x). */
#define FPM_LIN_MAX (2 * FPM_NQ_MAX + FPM_NXS_MAX)

typedef struct {
  int n, k;                          /* coordinates, independent coordinates */
  double N[FPM_NQ_MAX * FPM_NQ_MAX]; /* n × k basis, row-major */
  double M[FPM_NQ_MAX * FPM_NQ_MAX], C[FPM_NQ_MAX * FPM_NQ_MAX], K[FPM_NQ_MAX * FPM_NQ_MAX];
  /* The controller states x (docs/servo.md §5), nxs = 3 nx of them:
   *   M δq̈ + C δq̇ + K δq = Gᵀδλ + E x,   ẋ = Gx δq + Hx δq̇ + Ax x;
   * the direct terms of the loops (k_p, k_d, k_f in the ideal PD) are in
   * K and C. */
  int nxs;
  double E[FPM_NQ_MAX * FPM_NXS_MAX];                                /* n × nxs */
  double Gx[FPM_NXS_MAX * FPM_NQ_MAX], Hx[FPM_NXS_MAX * FPM_NQ_MAX]; /* nxs × n */
  double Ax[FPM_NXS_MAX * FPM_NXS_MAX];
} fpm_linsys;

/* Full M, C, K at the home pose (q out); with_inputs adds the servo, PZT
 * and viscous rail friction (and the controller blocks). */
fpm_status fpm_lin_assemble(const fpm_model *m, int with_inputs, double *q, fpm_linsys *ls,
                            fpm_error *err);

/* The derivatives of C, K, E, Gx, Hx, Ax along md (M's come from the chain
 * tangents, stability.c); the arrays are zeroed first. */
void fpm_lin_inputs_dot(const fpm_model *m, const fpm_model_dot *md, fpm_linsys *d);

/* R = A N (rows × k) for a rows × n matrix A, and R = Nᵀ E (k × cols) for
 * an n × cols matrix E. */
void fpm_lin_reduce_right(const fpm_linsys *ls, const double *A, int rows, double *R);
void fpm_lin_reduce_left(const fpm_linsys *ls, const double *E, int cols, double *R);

/* The closed loop's state matrix (dimension 2k + nxs, row-major):
 *   [[0, I, 0], [−MK, −MC, ME], [Gx N, Hx N, Ax]],
 * MK = Mr⁻¹Kr, MC = Mr⁻¹Cr (k × k, leading dimensions ldk, ldc) and
 * ME = Mr⁻¹NᵀE (k × nxs, leading dimension lde). */
void fpm_lin_state_matrix(const fpm_linsys *ls, const double *MK, int ldk, const double *MC,
                          int ldc, const double *ME, int lde, double *A);

/* The model to linearize: m itself, or for a sampled controller its
 * continuous model with the loop delay T + 1/(2 f_s) (docs/servo.md §4),
 * made into *own (free it after use). */
fpm_status fpm_lin_model(const fpm_model *m, fpm_model **own, const fpm_model **use,
                         fpm_error *err);
/* Orthonormal basis of the null space of the rows × n matrix A (rows ≤ n)
 * into ls. */
fpm_status fpm_lin_null_space(int rows, int n, const double *A, fpm_linsys *ls, fpm_error *err);
/* R = Nᵀ A N (k × k) for a full n × n matrix A. */
void fpm_lin_reduce(const fpm_linsys *ls, const double *A, double *R);

#endif
