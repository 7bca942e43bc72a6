/* test_design.c — the design evaluation behind `flexpm optimize`: the
 * gradient of the objective and the Jacobian of every constraint (Eq. 34
 * margins, patch length, voltage, force, stress, buckling, moving mass,
 * closed-loop stability) against central differences of the evaluation,
 * on the codesign variables of the paper's manipulator (r = 2, a stable
 * loop), and a failed evaluation reported, not crashed.
 *
 * Central differences of sixth order at rtol 1e-12 with h = 1e-3 |x| (the
 * reference of tests/sens/test_gradients.c, accurate to ~1e-6 there); the
 * tolerance 1e-4 here checks the assembly (signs, scales, chain rules) of
 * the objective and constraints, which would fail at O(1) if wrong.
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

#include "flexpm/design.h"

static void codesign(fpm_problem_def *pb)
{
  static const struct {
    int id;
    double lo, hi, scale;
  } vars[] = {{FPM_DP_A1, 0.005, 0.15, 0.05},
              {FPM_DP_A2, 0.02, 0.195, 0.05},
              {FPM_DP_KP, 2000, 40000, 1e4},
              {FPM_DP_KD, 50, 2000, 500},
              {FPM_DP_KF, 0, 6000, 1500},
              {FPM_DP_WIDTH, 0.01, 0.05, 0.025},
              {FPM_DP_THICKNESS, 8e-4, 6e-3, 1.5e-3}};
  memset(pb, 0, sizeof *pb);
  snprintf(pb->name, sizeof pb->name, "codesign");
  pb->nvars = 7;
  for (int k = 0; k < 7; k++)
    pb->var[k] = (fpm_study_var){vars[k].id, vars[k].lo, vars[k].hi, 0, 0.0, vars[k].scale};
  pb->nterms = 2;
  pb->term[0] = (fpm_objective_term){FPM_M_SETTLING_SURROGATE, 1.0, 0.01};
  pb->term[1] = (fpm_objective_term){FPM_M_RESIDUAL_RMS, 1.0, 2e-5};
  pb->neq34 = 2;
  pb->eq34_modes[0] = 1;
  pb->eq34_modes[1] = 2;
  pb->has_patch_length = 1;
  pb->patch_min = 0.02;
  pb->patch_max = 0.08;
  pb->has_voltage = 1;
  pb->voltage_max = 200;
  pb->has_force = 1;
  pb->force_max = 200;
  pb->has_stress = 1;
  pb->yield_strength = 276e6;
  pb->stress_safety = 2;
  pb->has_buckling = 1;
  pb->buckling_safety = 3;
  pb->has_mass = 1;
  pb->mass_max = 1.6;
  pb->has_stability = 1;
  pb->damping_min = 0.002;
}

static void gradients_match(void **st)
{
  (void)st;
  fpm_params base;
  fpm_params_default(&base);
  base.modes = 2;
  base.rtol = 1e-12;
  base.atol = 1e-16;
  fpm_problem_def pb;
  codesign(&pb);
  fpm_design_eval *ev;
  fpm_error e;
  assert_int_equal(fpm_design_eval_create(&base, &pb, &ev, &e), FPM_OK);
  fpm_opt_problem op;
  fpm_design_eval_problem(ev, &op);
  const int n = op.n, m = op.m;
  /* Eq. 34 (2), patch length (2), five peaks and mass, and one per
   * eigenvalue of the closed loop: 2 (3 + 3r) = 18 for r = 2. */
  assert_int_equal(m, 2 + 2 + 5 + 2 * (3 + 3 * 2));
  double f, g[7], *c = malloc(sizeof(double) * m), *J = malloc(sizeof(double) * m * n);
  double *cp = malloc(sizeof(double) * m * 6), fp[6];
  assert_int_equal(fpm_design_evaluate(op.x0, &f, g, c, J, ev), FPM_EVAL_OK);
  double worst_f = 0.0, worst_c = 0.0;
  for (int k = 0; k < n; k++) {
    double h = 1e-3 * fabs(op.x0[k]), x[7];
    const double off[6] = {h, -h, 2 * h, -2 * h, 3 * h, -3 * h};
    for (int q = 0; q < 6; q++) {
      memcpy(x, op.x0, sizeof x);
      x[k] += off[q];
      assert_int_equal(fpm_design_evaluate(x, &fp[q], NULL, cp + q * m, NULL, ev), FPM_EVAL_OK);
    }
#define D6(v, j)                                                                                   \
  ((45 * ((v)[j] - (v)[m * 1 + (j)]) - 9 * ((v)[m * 2 + (j)] - (v)[m * 3 + (j)]) +                 \
    ((v)[m * 4 + (j)] - (v)[m * 5 + (j)])) /                                                       \
   (60 * h))
    double fd = (45 * (fp[0] - fp[1]) - 9 * (fp[2] - fp[3]) + (fp[4] - fp[5])) / (60 * h);
    worst_f = fmax(worst_f, fabs(fd - g[k]) / fmax(fabs(g[k]), 1e-8 * fabs(f) / op.x_scale[k]));
    for (int j = 0; j < m; j++) {
      double fdc = D6(cp, j);
      double an = J[j * n + k];
      /* A slope that moves the constraint by less than 1e-3 of its scale
       * when the variable moves by its scale is zero for the optimizer; it
       * is also where the rounding of LAPACK's eigenvalues (~1e-9 1/s,
       * divided by h) limits the differences of the stability constraints,
       * whose derivatives tests/sens/test_stability.c checks on their own. */
      double floor = 1e-3 * op.c_scale[j] / op.x_scale[k];
      double err = fabs(fdc - an) / fmax(fabs(an), floor);
      if (err > 1e-4)
        print_message("%s / %s: analytic %.9e fd %.9e\n", fpm_design_eval_con_name(ev, j),
                      fpm_design_info_of(pb.var[k].design)->name, an, fdc);
      worst_c = fmax(worst_c, err);
    }
  }
  print_message("objective %.6f: worst relative gradient error %.3e; %d constraints, worst "
                "relative Jacobian error %.3e\n",
                f, worst_f, m, worst_c);
  for (int j = 0; j < m; j++)
    if (c[j] > 0.0)
      print_message("  violated at the start: %s = %.4g\n", fpm_design_eval_con_name(ev, j), c[j]);
  assert_true(worst_f < 1e-4);
  assert_true(worst_c < 1e-4);
  free(c);
  free(J);
  free(cp);
  fpm_design_eval_free(ev);
}

/* A design the model cannot build (a patch past the link end) is a failed
 * evaluation with its reason, not a crash or a NaN. */
static void failed_evaluation(void **st)
{
  (void)st;
  fpm_params base;
  fpm_params_default(&base);
  base.modes = 1;
  fpm_problem_def pb;
  codesign(&pb);
  pb.has_stability = 0;
  fpm_design_eval *ev;
  fpm_error e;
  assert_int_equal(fpm_design_eval_create(&base, &pb, &ev, &e), FPM_OK);
  fpm_opt_problem op;
  fpm_design_eval_problem(ev, &op);
  double x[7], f, g[7], c[64], J[64 * 7];
  memcpy(x, op.x0, sizeof x);
  x[1] = 0.25; /* a2 beyond l = 0.2 m */
  assert_int_equal(fpm_design_evaluate(x, &f, g, c, J, ev), FPM_EVAL_FAILED);
  print_message("failed: %s\n", fpm_design_eval_error(ev)->msg);
  assert_true(strlen(fpm_design_eval_error(ev)->msg) > 0);
  fpm_design_eval_free(ev);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(gradients_match),
    cmocka_unit_test(failed_evaluation),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
