/* test_jacobian.c — the analytic Jacobians of both formulations (ops->jac,
 * assembled from the tangents of embedded_sens.c and multipliers_sens.c)
 * against central differences of the right-hand side, and the Newton
 * solver of newton.c against SUNDIALS's dense solver on the full matrix.
 *
 * Cases: the ideal PD with the PZT loop (r = 0, 1, 3, both kinetic
 * energies), every term of the servo as built on (filter, integral, Padé,
 * current loop, friction, drag, amplifier), and the force and voltage
 * clamps active; states at random along the move.
 *
 * Tolerance, per entry, from the difference quotient's own error.  D(h) is
 * the central difference at step h, 1e-4 of the length over which the
 * right-hand side bends (0.1 m for positions, 1 m/s for rates, the scale
 * of a controller state).  Its truncation error is O(h²), about
 * |D(h) − D(2h)|/3; its rounding error is O(1/h) and comes mostly from
 * intermediates much larger than their change (ρ ≈ 0.2 m moves by w δw/l),
 * so it is measured, as |D(h/2) − D(h)|, rather than bounded from f; with
 * 4 ε max|f| / h for the rounding of f itself.  The analytic entry must lie
 * within ten times their sum (plus 1e-12 of the column's largest entry): a
 * missing or wrong term, an O(1) error of the entry, fails by orders of
 * magnitude.
 * The first nstate/2 rows must be [0 I 0] exactly (newton.h).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "newton.h"
#include "sim_impl.h"

static double urand(uint64_t *s)
{
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return ((*s >> 11) * (1.0 / 9007199254740992.0)) * 2.0 - 1.0;
}

typedef struct {
  fpm_model *m;
  const fpm_formulation_ops *ops;
  fpm_rhs_ctx ctx;
  SUNContext sun;
  int ny, nk;
  double scale[FPM_NY_MAX]; /* the size of each state along the move */
  double step[FPM_NY_MAX];  /* the length over which f is far from linear in it */
} rig;

static void rig_init(rig *R, const fpm_params *p)
{
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &R->m, &e), FPM_OK);
  R->ops = p->formulation == FPM_FORM_MULTIPLIERS ? &fpm_multipliers_ops : &fpm_embedded_ops;
  assert_int_equal(fpm_rhs_ctx_init(&R->ctx, R->m, R->ops, &e), FPM_OK);
  assert_int_equal(SUNContext_Create(NULL, &R->sun), 0);
  R->ny = R->ctx.ny;
  R->nk = R->ctx.nmech / 2;
  const fpm_servo_layout *L = &R->m->sv;
  for (int k = 0; k < R->ny; k++) {
    int c = k % R->nk;
    double pos = R->ops == &fpm_embedded_ops ? (c < 3 ? 1e-3 : 1e-4) : (c < 9 ? 1e-3 : 1e-4);
    R->scale[k] = k < R->nk ? pos : 0.1;
  }
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < L->nx; k++)
      R->scale[R->ctx.nmech + i * L->nx + k] = k == L->xf ? 1e-4 : k == L->integ ? 1e-6 : 10.0;
  /* Positions: the geometry's length, 0.1 m (also for η: the kinematics
   * bend with w/l); rates: 1 m/s; the controller is linear in its states
   * (up to the clamps): its scale. */
  for (int k = 0; k < R->ny; k++)
    R->step[k] = k < R->nk ? 0.1 : k < R->ctx.nmech ? 1.0 : R->scale[k];
}

static void rig_free(rig *R)
{
  fpm_rhs_ctx_free(&R->ctx);
  SUNContext_Free(&R->sun);
  fpm_model_free(R->m);
}

/* A state near the move: the initial state, moved by a random multiple of
 * each state's scale (the multipliers' positions then off the manifold by
 * the same amount, which their right-hand side accepts). */
static void random_state(rig *R, uint64_t *g, double *y)
{
  fpm_error e;
  assert_int_equal(R->ops->initial(R->m, y, &e), FPM_OK);
  for (int k = 0; k < R->ny; k++)
    y[k] += R->scale[k] * urand(g);
}

static void rhs(rig *R, double t, const double *y, double *f)
{
  N_Vector yv = N_VMake_Serial(R->ny, (double *)y, R->sun);
  N_Vector fv = N_VMake_Serial(R->ny, f, R->sun);
  assert_int_equal(R->ops->rhs(t, yv, fv, &R->ctx), 0);
  N_VDestroy(yv);
  N_VDestroy(fv);
}

/* The analytic Jacobian at (t, y) into J. */
static void jacobian(rig *R, double t, double *y, SUNMatrix J)
{
  double f[FPM_NY_MAX];
  rhs(R, t, y, f);
  N_Vector yv = N_VMake_Serial(R->ny, y, R->sun), fv = N_VMake_Serial(R->ny, f, R->sun);
  N_Vector tmp = N_VNew_Serial(R->ny, R->sun);
  assert_int_equal(R->ops->jac(t, yv, fv, J, &R->ctx, tmp, tmp, tmp), 0);
  N_VDestroy(yv);
  N_VDestroy(fv);
  N_VDestroy(tmp);
}

/* Worst ratio of |J − D| to the difference quotient's error over every
 * entry; also checks the kinematic rows. */
static double check_state(rig *R, double t, double *y)
{
  const int ny = R->ny;
  SUNMatrix J = SUNDenseMatrix(ny, ny, R->sun);
  jacobian(R, t, y, J);
  for (int i = 0; i < R->nk; i++)
    for (int j = 0; j < ny; j++)
      assert_true(SM_ELEMENT_D(J, i, j) == (j == R->nk + i ? 1.0 : 0.0));
  double worst = 0.0;
  for (int j = 0; j < ny; j++) {
    const double h = 1e-3 * R->step[j];
    double yp[FPM_NY_MAX], d[3][FPM_NY_MAX], fmax_ = 0.0, jmax = 0.0;
    for (int pass = 0; pass < 3; pass++) { /* steps h/2, h, 2h */
      double hs = 0.5 * h * (1 << pass), fp[FPM_NY_MAX], fm[FPM_NY_MAX];
      memcpy(yp, y, sizeof(double) * ny);
      yp[j] = y[j] + hs;
      rhs(R, t, yp, fp);
      yp[j] = y[j] - hs;
      rhs(R, t, yp, fm);
      for (int i = 0; i < ny; i++) {
        d[pass][i] = (fp[i] - fm[i]) / (2 * hs);
        fmax_ = fmax(fmax_, fmax(fabs(fp[i]), fabs(fm[i])));
      }
    }
    for (int i = 0; i < ny; i++)
      jmax = fmax(jmax, fabs(SM_ELEMENT_D(J, i, j)));
    for (int i = R->nk; i < ny; i++) {
      double trunc = fabs(d[1][i] - d[2][i]) / 3.0, round = fabs(d[0][i] - d[1][i]);
      double tol = 10.0 * (trunc + round + 4.0 * 2.2e-16 * fmax_ / h) + 1e-12 * jmax;
      double ratio = fabs(SM_ELEMENT_D(J, i, j) - d[1][i]) / tol;
      if (ratio > 1.0)
        print_message("column %d row %d: analytic %.10e, difference quotient %.10e (tol %.2e)\n", j,
                      i, SM_ELEMENT_D(J, i, j), d[1][i], tol);
      worst = fmax(worst, ratio);
    }
  }
  SUNMatDestroy(J);
  return worst;
}

static double check_params(const fpm_params *p, uint64_t seed)
{
  rig R;
  rig_init(&R, p);
  uint64_t g = seed;
  double worst = 0.0;
  for (int trial = 0; trial < 3; trial++) {
    double y[FPM_NY_MAX];
    random_state(&R, &g, y);
    worst = fmax(worst, check_state(&R, 0.001 + 0.003 * trial, y));
  }
  rig_free(&R);
  return worst;
}

/* Every term of docs/servo.md on, the patch near the tip. */
static void servo_params(fpm_params *p, fpm_formulation form)
{
  fpm_params_default(p);
  p->formulation = form;
  p->a1 = 0.145;
  p->a2 = 0.195;
  p->ki = 2e5;
  p->tau_f = 3e-5;
  p->loop_delay = 1.5e-4;
  p->tau_a = 1e-4;
  p->friction_viscous = 3.0;
  p->friction_coulomb = 1.0;
  p->friction_velocity = 1e-2;
  p->slider_disturbance[0] = 0.5;
  p->tau_v = 3e-5;
}

static void ideal_pd(void **st)
{
  (void)st;
  double worst = 0.0;
  const int rs[] = {0, 1, 3};
  for (int form = 0; form < 2; form++)
    for (int ri = 0; ri < 3; ri++)
      for (int ke = 0; ke < 2; ke++) {
        fpm_params p;
        fpm_params_default(&p);
        p.modes = rs[ri];
        p.kinetic_energy = (fpm_kinetic_energy)ke;
        p.formulation = form ? FPM_FORM_MULTIPLIERS : FPM_FORM_EMBEDDED;
        p.v_max = 1e9; /* the feedback voltage unclamped */
        p.baumgarte = form ? 50.0 : 0.0;
        worst = fmax(worst, check_params(&p, 7 + (uint64_t)(10 * ri + ke)));
      }
  print_message("ideal PD: worst |J - D| / tolerance %.3g\n", worst);
  assert_true(worst <= 1.0);
}

static void servo_as_built(void **st)
{
  (void)st;
  double worst = 0.0;
  for (int form = 0; form < 2; form++)
    for (int clamp = 0; clamp < 2; clamp++) {
      fpm_params p;
      servo_params(&p, form ? FPM_FORM_MULTIPLIERS : FPM_FORM_EMBEDDED);
      /* clamped: far inside both clamps, so the difference quotients stay
       * on one side of them */
      p.v_max = clamp ? 1e-3 : 1e9;
      p.force_unlimited = !clamp;
      p.force_max = 1e-6;
      worst = fmax(worst, check_params(&p, 99 + (uint64_t)(2 * form + clamp)));
    }
  print_message("servo as built: worst |J - D| / tolerance %.3g\n", worst);
  assert_true(worst <= 1.0);
}

/* The reduced Newton solve against SUNLinSol_Dense on M = I − γJ. */
static void newton_solver(void **st)
{
  (void)st;
  for (int form = 0; form < 2; form++) {
    fpm_params p;
    servo_params(&p, form ? FPM_FORM_MULTIPLIERS : FPM_FORM_EMBEDDED);
    rig R;
    rig_init(&R, &p);
    uint64_t g = 5;
    double y[FPM_NY_MAX];
    random_state(&R, &g, y);
    const int ny = R.ny;
    SUNMatrix M = SUNDenseMatrix(ny, ny, R.sun), M2 = SUNDenseMatrix(ny, ny, R.sun);
    jacobian(&R, 0.004, y, M);
    const double gamma = 2.5e-5; /* a step of about 50 µs at order 2 */
    assert_int_equal(SUNMatScaleAddI(-gamma, M), 0);
    assert_int_equal(SUNMatCopy(M, M2), 0);
    N_Vector b = N_VNew_Serial(ny, R.sun), x1 = N_VClone(b), x2 = N_VClone(b);
    for (int k = 0; k < ny; k++)
      NV_Ith_S(b, k) = urand(&g);
    SUNLinearSolver S = fpm_newton_solver(b, R.nk, R.sun), D = SUNLinSol_Dense(b, M2, R.sun);
    assert_non_null(S);
    assert_int_equal(SUNLinSolSetup(S, M), 0);
    assert_int_equal(SUNLinSolSolve(S, M, x1, b, 0.0), 0);
    assert_int_equal(SUNLinSolSetup(D, M2), 0);
    assert_int_equal(SUNLinSolSolve(D, M2, x2, b, 0.0), 0);
    double dmax = 0.0, xmax = 0.0;
    for (int k = 0; k < ny; k++) {
      dmax = fmax(dmax, fabs(NV_Ith_S(x1, k) - NV_Ith_S(x2, k)));
      xmax = fmax(xmax, fabs(NV_Ith_S(x2, k)));
    }
    print_message("%s: reduced and full Newton solves differ by %.3g of the solution\n",
                  R.ops->name, dmax / xmax);
    assert_true(dmax <= 1e-10 * xmax);
    SUNLinSolFree(S);
    SUNLinSolFree(D);
    N_VDestroy(b);
    N_VDestroy(x1);
    N_VDestroy(x2);
    SUNMatDestroy(M);
    SUNMatDestroy(M2);
    rig_free(&R);
  }
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(ideal_pd),
    cmocka_unit_test(servo_as_built),
    cmocka_unit_test(newton_solver),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
