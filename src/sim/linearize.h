/* linearize.h — internal: the linearization at the home pose (reduced
 * mass, damping and stiffness on the null space of the constraint
 * Jacobian), shared by flexpm modes (linearize.c) and the stability
 * margins with their eigenvalue-perturbation gradients (stability.c). */
#ifndef FPM_LINEARIZE_H
#define FPM_LINEARIZE_H

#include "sim_impl.h"

typedef struct {
  int n, k;                             /* coordinates, independent coordinates */
  double N[FPM_NQ_MAX * FPM_NQ_MAX];    /* n × k basis, row-major */
  double M[FPM_NQ_MAX * FPM_NQ_MAX], C[FPM_NQ_MAX * FPM_NQ_MAX], K[FPM_NQ_MAX * FPM_NQ_MAX];
} fpm_linsys;

/* Full M, C, K at the home pose (q out); with_inputs adds the PD and PZT loops. */
fpm_status fpm_lin_assemble(const fpm_model *m, int with_inputs, double *q, fpm_linsys *ls,
                            fpm_error *err);
/* Orthonormal basis of the null space of the rows × n matrix A into ls. */
fpm_status fpm_lin_null_space(int rows, int n, const double *A, fpm_linsys *ls, fpm_error *err);
/* R = Nᵀ A N (k × k) for a full n × n matrix A. */
void fpm_lin_reduce(const fpm_linsys *ls, const double *A, double *R);

#endif
