/* test_sample_thread.c — the output samples made on a second thread
 * (fpm_sim_set_sample_thread, src/sim/samples.c) are the samples made on
 * the integrating thread, bit for bit:
 *   - every row, the running summary, every metric and the integrator's
 *     counts, for the aluminium links (both formulations), the paper's
 *     saturating patch (933 clamp switches, band crossings between the
 *     samples) and the servo with a sampled controller (held commands);
 *   - over repeated runs of one sim (the queue and worker reused);
 *   - the row sink gets every row, in order, on either thread;
 *   - a run that fails at a sample (a slider pushed off its rail) reports the
 *     same failure, at the same t, on either thread, and the next run of
 *     the same sim is whole again;
 *   - with sensitivities (the worker then makes the tangents and gradient
 *     aggregates of each sample and the settling entry of each crossing),
 *     every gradient and kept sensitivity row is the same bits.
 * And the sensitivity corrector's Newton systems solved together
 * (src/sim/nls_sens.c) give the bits of CVODES's own iteration, which
 * solves them one at a time (FLEXPM_SENS_NEWTON=cvodes): rows, metrics,
 * gradients, sensitivity rows and counts, in both formulations, with the
 * saturating patch's restarts and with the servo's controller states.
 */
#include <string.h>

#include "simtest.h"

typedef struct {
  int n;
  int ncols;
  double *rows; /* the rows fed, in order */
} feed;

static void collect(void *ctx, const double *row, int ncols)
{
  feed *f = ctx;
  f->rows = realloc(f->rows, sizeof(double) * (size_t)(f->n + 1) * (size_t)ncols);
  assert_non_null(f->rows);
  memcpy(f->rows + (size_t)f->n * (size_t)ncols, row, sizeof(double) * (size_t)ncols);
  f->ncols = ncols;
  f->n++;
}

typedef struct {
  fpm_model *m;
  fpm_sim *s;
  feed fed;
  fpm_status st;
  fpm_error err;
} run;

/* r is where the sink writes: it must outlive the sim. */
static void run_with(run *r, const fpm_params *p, int thread, const int *sens, int nsens)
{
  memset(r, 0, sizeof *r);
  if (fpm_model_create(p, &r->m, &r->err) != FPM_OK) fail_msg("model: %s", r->err.msg);
  if (fpm_sim_create(r->m, &r->s, &r->err) != FPM_OK) fail_msg("sim: %s", r->err.msg);
  if (nsens && fpm_sim_set_sensitivities(r->s, sens, nsens, &r->err) != FPM_OK)
    fail_msg("sensitivities: %s", r->err.msg);
  fpm_sim_record_sensitivities(r->s, nsens > 0);
  fpm_sim_set_sample_thread(r->s, thread);
  fpm_sim_set_row_sink(r->s, collect, &r->fed);
  r->st = fpm_sim_run(r->s, &r->err);
}

static void run_free(run *r)
{
  fpm_sim_free(r->s);
  fpm_model_free(r->m);
  free(r->fed.rows);
}

/* The table, the summary, the metrics (with gradients) and the counts of
 * two successful runs are the same bits; the sink had every row. */
static void assert_same_run(const run *a, const run *b)
{
  assert_int_equal(a->st, FPM_OK);
  assert_int_equal(b->st, FPM_OK);
  const int nr = fpm_sim_nrows(a->s), nc = fpm_sim_ncols(a->s);
  assert_int_equal(nr, fpm_sim_nrows(b->s));
  assert_true(nr > 100);
  for (int k = 0; k < nr; k++)
    assert_memory_equal(fpm_sim_row(a->s, k), fpm_sim_row(b->s, k), sizeof(double) * (size_t)nc);
  for (const run *r = a; r; r = r == a ? b : NULL) {
    assert_int_equal(r->fed.n, nr);
    assert_int_equal(r->fed.ncols, nc);
    assert_memory_equal(r->fed.rows, fpm_sim_row(r->s, 0), sizeof(double) * (size_t)nr * nc);
  }
  assert_memory_equal(fpm_sim_get_summary(a->s), fpm_sim_get_summary(b->s), sizeof(fpm_summary));
  for (int id = 0; id < FPM_NMETRICS; id++) {
    const fpm_metric *x = fpm_sim_get_metric(a->s, id), *y = fpm_sim_get_metric(b->s, id);
    assert_int_equal(x->defined, y->defined);
    assert_memory_equal(&x->value, &y->value, sizeof x->value);
    assert_memory_equal(&x->exact_max, &y->exact_max, sizeof x->exact_max);
    assert_memory_equal(x->grad, y->grad, sizeof x->grad);
  }
  const fpm_sim_stats *u = fpm_sim_get_stats(a->s), *v = fpm_sim_get_stats(b->s);
  assert_int_equal(u->steps, v->steps);
  assert_int_equal(u->rhs_evals, v->rhs_evals);
  assert_int_equal(u->jac_evals, v->jac_evals);
  assert_int_equal(u->root_events, v->root_events);
  assert_int_equal(u->clamp_switches, v->clamp_switches);
}

/* One run on each thread; the counts of band crossings and clamp switches
 * (the events queued between the samples) in *crossings, *switches. */
static void compare(const fpm_params *p, const char *what, long *crossings, long *switches)
{
  run a, b;
  run_with(&a, p, 0, NULL, 0);
  run_with(&b, p, 1, NULL, 0);
  assert_same_run(&a, &b);
  const fpm_sim_stats *u = fpm_sim_get_stats(a.s);
  print_message("%s: %d rows, %ld steps, %ld band crossings, %ld clamp switches: the same bits\n",
                what, fpm_sim_nrows(a.s), u->steps, u->root_events, u->clamp_switches);
  *crossings = u->root_events;
  *switches = u->clamp_switches;
  run_free(&a);
  run_free(&b);
}

static void aluminium(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  long crossings, switches;
  compare(&p, "aluminium, embedded", &crossings, &switches);
  assert_true(crossings > 0);
  p.formulation = FPM_FORM_MULTIPLIERS;
  compare(&p, "aluminium, multipliers", &crossings, &switches);
}

static void saturating(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p); /* the paper's patch: the voltage saturates */
  long crossings, switches;
  compare(&p, "paper, saturating", &crossings, &switches);
  assert_true(crossings > 0 && switches > 100);
}

static void sampled_controller(void **st)
{
  (void)st;
  fpm_params p;
  params_sampled_2khz(&p);
  long crossings, switches;
  compare(&p, "servo, sampled at 2 kHz", &crossings, &switches);
}

/* Runs of one sim: the worker and its queue are made again each run. */
static void repeated(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  run a, b;
  run_with(&a, &p, 0, NULL, 0);
  run_with(&b, &p, 1, NULL, 0);
  for (int k = 0; k < 3; k++) {
    b.fed.n = 0;
    assert_int_equal(b.st = fpm_sim_run(b.s, &b.err), FPM_OK);
  }
  assert_same_run(&a, &b);
  run_free(&a);
  run_free(&b);
}

/* A slider that leaves its (short) rail stops the run at that sample,
 * whichever thread made it; the same sim then runs whole. */
static void failure(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  p.slider_disturbance[0] = 20.0; /* pushes slider 1 up its rail from 0.15925 m */
  p.rail_stroke = 0.1596;         /* to 0.1603 m with a long rail */
  run a, b;
  run_with(&a, &p, 0, NULL, 0);
  run_with(&b, &p, 1, NULL, 0);
  assert_int_equal(a.st, FPM_ERR_STROKE);
  assert_true(a.fed.n > 10 && a.fed.n < 1000);
  assert_int_equal(b.st, a.st);
  assert_string_equal(b.err.msg, a.err.msg);
  assert_memory_equal(&b.err.t, &a.err.t, sizeof a.err.t);
  assert_int_equal(b.err.chain, a.err.chain);
  assert_int_equal(b.fed.n, a.fed.n); /* the rows before the failure */
  assert_int_equal(fpm_sim_nrows(b.s), fpm_sim_nrows(a.s));
  print_message("off the rail: '%s' after %d rows, on either thread\n", a.err.msg, a.fed.n);
  /* the same sims, with a rail long enough: whole runs again */
  run_free(&a);
  run_free(&b);
  p.rail_stroke = 0.4; /* the default */
  p.slider_disturbance[0] = 0.0;
  run_with(&a, &p, 0, NULL, 0);
  run_with(&b, &p, 1, NULL, 0);
  b.fed.n = 0;
  assert_int_equal(fpm_sim_run(b.s, &b.err), FPM_OK);
  assert_same_run(&a, &b);
  run_free(&a);
  run_free(&b);
}

/* With sensitivities the worker makes the gradients' samples too (the
 * tangents, the KS gradients, the settling entry at a band crossing): the
 * gradients and the kept sensitivity rows are the same bits. */
static void design_ids(const char *const *names, int n, int *ids)
{
  for (int k = 0; k < n; k++)
    assert_true((ids[k] = fpm_design_find(names[k])) >= 0);
}

/* Two sensitivity runs of n parameters: assert_same_run, and the same
 * number of kept sensitivity rows, the same bits; that number. */
static int assert_same_sens(const run *a, const run *b, int n)
{
  assert_same_run(a, b);
  const int nr = fpm_sim_sens_nrows(a->s);
  assert_int_equal(nr, fpm_sim_sens_nrows(b->s));
  for (int k = 0; k < nr; k++)
    assert_memory_equal(fpm_sim_sens_row(a->s, k), fpm_sim_sens_row(b->s, k),
                        sizeof(double) * (size_t)(1 + 3 * n));
  return nr;
}

static void sens_case(const fpm_params *p, const char *const *names, int n, const char *what)
{
  int ids[8];
  design_ids(names, n, ids);
  run a, b;
  run_with(&a, p, 0, ids, n);
  run_with(&b, p, 1, ids, n);
  const int nr = assert_same_sens(&a, &b, n);
  assert_int_equal(nr, fpm_sim_nrows(a.s));
  const fpm_metric *T = fpm_sim_get_metric(a.s, FPM_M_SETTLING_TIME);
  print_message("%s, %d sensitivities: gradients and %d sensitivity rows the same bits "
                "(settling %s, dT/dp0 = %.6g)\n",
                what, n, nr, T->defined ? "defined" : "undefined", T->grad[0]);
  run_free(&a);
  run_free(&b);
}

static void sensitivities(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  const char *const al[] = {"control.kp", "control.kd", "link.thickness"};
  sens_case(&p, al, 3, "aluminium");
  fpm_params_default(&p); /* the paper's patch, saturating: the clamps restart the sensitivities */
  const char *const pa[] = {"pzt.a1", "pzt.a2", "pzt.kf", "control.kp", "link.width"};
  sens_case(&p, pa, 5, "paper, saturating");
  fpm_params_default(&p);
  p.a1 = 0.145;
  p.a2 = 0.195;
  p.modes = 2;
  p.horizon = 0.03;
  const char *const tp[] = {"pzt.a1", "pzt.kf", "control.kd"};
  sens_case(&p, tp, 3, "tip patch, 30 ms");
}

/* The batched corrector (default) against CVODES's (environment), both on
 * the integrating thread. */
static void newton_case(const fpm_params *p, const char *const *names, int n, const char *what)
{
  int ids[8];
  design_ids(names, n, ids);
  run a, b;
  assert_int_equal(setenv("FLEXPM_SENS_NEWTON", "cvodes", 1), 0);
  run_with(&a, p, 0, ids, n);
  assert_int_equal(unsetenv("FLEXPM_SENS_NEWTON"), 0);
  run_with(&b, p, 0, ids, n);
  assert_same_sens(&a, &b, n);
  print_message("%s, %d sensitivities, %ld steps: CVODES's corrector and the batched one give "
                "the same bits\n",
                what, n, fpm_sim_get_stats(a.s)->steps);
  run_free(&a);
  run_free(&b);
}

static void sens_newton(void **st)
{
  (void)st;
  fpm_params p;
  fpm_params_default(&p);
  p.pzt_enabled = 0;
  const char *const seven[] = {"pzt.a1", "pzt.a2",     "control.kp",    "control.kd",
                               "pzt.kf", "link.width", "link.thickness"};
  newton_case(&p, seven + 2, 2, "aluminium");
  p.formulation = FPM_FORM_MULTIPLIERS;
  newton_case(&p, seven + 2, 3, "aluminium, multipliers");
  fpm_params_default(&p); /* saturating: restarts at the clamp switches */
  newton_case(&p, seven, 7, "paper, saturating");
  fpm_params_default(&p);
  p.a1 = 0.145;
  p.a2 = 0.195;
  p.modes = 2;
  p.horizon = 0.03;
  p.ki = 2e5; /* the servo as built: controller states in the Newton systems */
  p.tau_f = 3e-5;
  p.loop_delay = 1.5e-4;
  p.pade_order = 2;
  p.tau_a = 1e-4;
  p.force_unlimited = 0;
  p.force_max = 200;
  p.friction_viscous = 3;
  newton_case(&p, seven + 2, 3, "servo as built, 30 ms");
  /* anything else is refused, naming the variable */
  run r;
  memset(&r, 0, sizeof r);
  assert_int_equal(setenv("FLEXPM_SENS_NEWTON", "batched", 1), 0);
  assert_int_equal(fpm_model_create(&p, &r.m, &r.err), FPM_OK);
  assert_int_equal(fpm_sim_create(r.m, &r.s, &r.err), FPM_OK);
  const int kp = fpm_design_find("control.kp");
  assert_int_equal(fpm_sim_set_sensitivities(r.s, &kp, 1, &r.err), FPM_ERR_ARG);
  assert_non_null(strstr(r.err.msg, "FLEXPM_SENS_NEWTON is 'batched'"));
  unsetenv("FLEXPM_SENS_NEWTON");
  run_free(&r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(aluminium),
    cmocka_unit_test(saturating),
    cmocka_unit_test(sampled_controller),
    cmocka_unit_test(repeated),
    cmocka_unit_test(failure),
    cmocka_unit_test(sensitivities),
    cmocka_unit_test(sens_newton),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
