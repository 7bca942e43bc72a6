/* test_servo.c — the servo as built (docs/servo.md), checked against what
 * its theory says:
 *  - each new term tends to the ideal PD as its parameter goes to 0: the
 *    loop delay T, the derivative filter τ_f, the current loop τ_a and the
 *    amplifier τ_v all enter to first order, so halving the parameter
 *    halves the difference (ratio 2 ± 10 %);
 *  - Padé orders 1, 2, 3 at a fixed T converge (the phase error of the
 *    [N/N] approximant falls as (ωT)^(2N+1));
 *  - the sampled controller tends to the continuous one as f_s grows, at
 *    first order to the model with delay T and at second order to the model
 *    with delay T + 1/(2 f_s), so at 10 kHz it is much closer to the latter;
 *  - energy: the rail friction does negative work, and T + V − E0 equals
 *    the work of inputs and rail forces;
 *  - stability: with T = 150 µs and τ_a = 100 µs raising k_d destabilizes
 *    the loop (with T = 0 it stays stable), and the growth rate of the
 *    simulated oscillation is the one the eigenvalues predict;
 *  - a constant drag F_d leaves the static error F_d/k_p with k_i = 0, and
 *    with k_i > 0 the error decays at the rate of the slowest closed-loop
 *    pole;
 *  - both formulations agree with every term on.
 * The designs use the patch near the link tip (every mode damped) and
 * r = 2, over a 30 ms horizon unless the physics needs longer.
 */
#include "simtest.h"

#include <string.h>

/* The tip patch, r = 2, 30 ms, tight tolerances. */
static void servo_base(fpm_params *p)
{
  fpm_params_default(p);
  p->a1 = 0.145;
  p->a2 = 0.195;
  p->modes = 2;
  p->horizon = 0.03;
  p->rtol = 1e-10;
  p->atol = 1e-14;
}

/* max over the samples of the platform difference |a − b| (x, y, R φ). */
static double run_diff(const fpm_params *a, const fpm_params *b)
{
  simrun ra = sim_run(a), rb = sim_run(b);
  double d = sim_pose_diff(&ra, &rb);
  sim_done(&ra);
  sim_done(&rb);
  return d;
}

typedef void (*setter)(fpm_params *p, double v);
static void set_T(fpm_params *p, double v)
{
  p->loop_delay = v;
}
static void set_tf(fpm_params *p, double v)
{
  p->tau_f = v;
}
static void set_ta(fpm_params *p, double v)
{
  p->tau_a = v;
}
static void set_tv(fpm_params *p, double v)
{
  p->tau_v = v;
}

/* d(h) and d(h/2) from the ideal run: the ratio is 2 at first order. */
static void first_order(const char *what, setter set, double h)
{
  fpm_params ideal, a, b;
  servo_base(&ideal);
  a = b = ideal;
  set(&a, h);
  set(&b, h / 2);
  double da = run_diff(&ideal, &a), db = run_diff(&ideal, &b);
  print_message("%s: difference from the ideal PD %.4e at %g, %.4e at %g (ratio %.4f)\n", what, da,
                h, db, h / 2, da / db);
  assert_true(da > 1e-8); /* the term does something */
  assert_true(fabs(da / db - 2.0) < 0.2);
}

static void delay_limit(void **st)
{
  (void)st;
  first_order("loop delay T", set_T, 1e-4);
}
static void filter_limit(void **st)
{
  (void)st;
  first_order("derivative filter", set_tf, 1e-4);
}
static void current_loop_limit(void **st)
{
  (void)st;
  first_order("current loop", set_ta, 1e-4);
}
static void amplifier_limit(void **st)
{
  (void)st;
  first_order("PZT amplifier", set_tv, 1e-4);
}

static void pade_orders(void **st)
{
  (void)st;
  fpm_params p[4];
  servo_base(&p[0]);
  for (int N = 1; N <= 3; N++) {
    p[N] = p[0];
    p[N].loop_delay = 3e-4;
    p[N].pade_order = N;
  }
  double d13 = run_diff(&p[1], &p[3]), d23 = run_diff(&p[2], &p[3]);
  double delay = run_diff(&p[0], &p[3]);
  print_message("Pade at T = 0.3 ms: |N1 - N3| %.3e, |N2 - N3| %.3e; the delay itself %.3e\n", d13,
                d23, delay);
  /* (ωT)² ~ 1e-2 at the loop's bandwidth: each order gains a factor ~100
   * (measured 90); 30 leaves margin, and N = 1 is already within 1 % of
   * the delay's effect. */
  assert_true(d23 * 30.0 < d13);
  assert_true(d13 < 1e-2 * delay);
}

/* Sampled at fs against the continuous model with delay T (+ 1/(2 fs)). */
static void sampled_at(double fs, double T, double *to_T, double *to_half)
{
  fpm_params s, cT, ch;
  servo_base(&s);
  s.loop_delay = T;
  cT = ch = s;
  s.sample_rate = fs;
  ch.loop_delay = T + 0.5 / fs;
  simrun rs = sim_run(&s), rT = sim_run(&cT), rh = sim_run(&ch);
  *to_T = sim_pose_diff(&rs, &rT);
  *to_half = sim_pose_diff(&rs, &rh);
  sim_done(&rs);
  sim_done(&rT);
  sim_done(&rh);
}

static void sampled_converges(void **st)
{
  (void)st;
  const double fs[3] = {1e4, 2e4, 4e4}, T = 1.5e-4;
  double dT[3], dh[3];
  for (int k = 0; k < 3; k++) {
    sampled_at(fs[k], T, &dT[k], &dh[k]);
    print_message("f_s = %g Hz: sampled vs continuous with T: %.3e, with T + 1/(2 f_s): %.3e\n",
                  fs[k], dT[k], dh[k]);
  }
  for (int k = 0; k < 2; k++) {
    /* first order to delay T, faster to T + 1/(2 f_s): second order once
     * f_s is well above the loop's modes (measured ratios 2.4, 4.0) */
    assert_true(fabs(dT[k] / dT[k + 1] - 2.0) < 0.3);
    assert_true(dh[k] / dh[k + 1] > 2.2);
  }
  assert_true(dh[1] / dh[2] > 3.0);
  /* at 10 kHz: measured 5.5e-8 against 4.9e-6 */
  assert_true(dh[0] * 20.0 < dT[0]);
}

/* Friction does negative work; the balance holds with the rail work. */
static void energy_with_friction(void **st)
{
  (void)st;
  fpm_params p;
  servo_base(&p);
  p.friction_viscous = 5.0;
  p.friction_coulomb = 2.0;
  p.friction_velocity = 1e-2;
  p.loop_delay = 1.5e-4;
  p.tau_a = 1e-4;
  p.tau_v = 3e-5;
  for (int form = 0; form < 2; form++) {
    p.formulation = (fpm_formulation)form;
    simrun r = sim_run(&p);
    int ce = sim_col(&r, "energy"), cw = sim_col(&r, "work"), cr = sim_col(&r, "rail_work");
    double e0 = fpm_sim_row(r.s, 0)[ce], emax = 0.0, bal = 0.0, bal_no_rail = 0.0, prev = 0.0;
    int monotone = 1;
    for (int k = 0; k < fpm_sim_nrows(r.s); k++) {
      const double *row = fpm_sim_row(r.s, k);
      emax = fmax(emax, fabs(row[ce]));
      bal = fmax(bal, fabs(row[ce] - e0 - row[cw] - row[cr]));
      bal_no_rail = fmax(bal_no_rail, fabs(row[ce] - e0 - row[cw]));
      monotone &= row[cr] <= prev + 1e-15;
      prev = row[cr];
    }
    double wr = fpm_sim_row(r.s, fpm_sim_nrows(r.s) - 1)[cr];
    print_message("form %d: rail work %.4e J, |E - E0 - W - W_rail|/Emax %.3e, without "
                  "W_rail %.3e\n",
                  form, wr, bal / emax, bal_no_rail / emax);
    assert_true(wr < -1e-4 * emax);
    assert_true(monotone);
    assert_true(bal / emax < 1e-7);         /* as in test_energy.c */
    assert_true(bal_no_rail / emax > 1e-3); /* the friction's work matters */
    sim_done(&r);
  }
}

/* The eigenvalue with the largest real part of the closed loop. */
static double max_real(const fpm_params *p, double *freq)
{
  fpm_model *m;
  fpm_stability *s = malloc(sizeof *s);
  fpm_error e;
  assert_int_equal(fpm_model_create(p, &m, &e), FPM_OK);
  assert_int_equal(fpm_stability_margins(m, NULL, 0, s, &e), FPM_OK);
  double best = -INFINITY;
  for (int k = 0; k < s->neig; k++)
    if (s->eig_re[k] > best) {
      best = s->eig_re[k];
      *freq = fabs(s->eig_im[k]) / (2.0 * FPM_PI);
    }
  free(s);
  fpm_model_free(m);
  return best;
}

/* Growth rate of the oscillation of F_1 over [t0, t1]: the slope of log
 * of its peaks after removing the slow part (a 1 ms moving average). */
static double growth_rate(const simrun *r, double t0, double t1)
{
  const int n = fpm_sim_nrows(r->s), c = sim_col(r, "F1"), w = 25;
  double *hp = calloc((size_t)n, sizeof *hp), sx = 0, sy = 0, sxx = 0, sxy = 0;
  int np = 0;
  for (int i = w; i < n - w; i++) {
    double avg = 0.0;
    for (int j = i - w; j <= i + w; j++)
      avg += fpm_sim_row(r->s, j)[c];
    hp[i] = fpm_sim_row(r->s, i)[c] - avg / (2 * w + 1);
  }
  for (int i = w + 1; i < n - w - 1; i++) {
    double t = fpm_sim_row(r->s, i)[0], a = fabs(hp[i]);
    if (t < t0 || t > t1 || a < fabs(hp[i - 1]) || a < fabs(hp[i + 1])) continue;
    double y = log(a);
    sx += t;
    sy += y;
    sxx += t * t;
    sxy += t * y;
    np++;
  }
  free(hp);
  assert_true(np > 20);
  return (np * sxy - sx * sy) / (np * sxx - sx * sx);
}

static void delay_limits_damping(void **st)
{
  (void)st;
  fpm_params p;
  double f;
  servo_base(&p);
  p.tau_a = 1e-4;
  /* With T = 0 the derivative loop has phase to spare at any k_d. */
  for (double kd = 500; kd <= 20000; kd *= 2) {
    p.kd = kd;
    assert_true(max_real(&p, &f) < 0.0);
  }
  p.loop_delay = 1.5e-4;
  p.kd = 500;
  double re500 = max_real(&p, &f);
  p.kd = 2400;
  double re2400 = max_real(&p, &f);
  print_message("T = 150 us, tau_a = 100 us: max Re lambda %.1f 1/s at k_d = 500, %.1f 1/s "
                "(%.0f Hz) at k_d = 2400\n",
                re500, re2400, f);
  assert_true(re500 < 0.0);
  assert_true(re2400 > 0.0);
  /* The simulation grows at that rate (output every 20 µs for the peaks). */
  p.output_dt = 2e-5;
  p.horizon = 0.03;
  p.v_max = 1e6; /* no voltage clamp: the linear loop */
  simrun r = sim_run(&p);
  double g = growth_rate(&r, 0.012, 0.03);
  sim_done(&r);
  print_message("simulated growth rate %.1f 1/s, predicted %.1f 1/s\n", g, re2400);
  assert_true(fabs(g / re2400 - 1.0) < 0.1);
}

/* Slider i's error ρ_d − ρ at the last sample. */
static double last_slider_error(const simrun *r, int i)
{
  char name[8];
  double rd[3], rdd[3];
  fpm_error e;
  const double *row = fpm_sim_row(r->s, fpm_sim_nrows(r->s) - 1);
  snprintf(name, sizeof name, "rho%d", i + 1);
  assert_int_equal(fpm_model_desired_sliders(r->m, row[0], rd, rdd, &e), FPM_OK);
  return rd[i] - row[sim_col(r, name)];
}

static void drag_static_error(void **st)
{
  (void)st;
  fpm_params p;
  servo_base(&p);
  p.modes = 1;
  p.kp = 4e4; /* slowest pole ≈ −105 1/s: settled to 1e-5 in 0.15 s */
  p.kd = 400;
  p.horizon = 0.15;
  const double Fd[3] = {1.0, -0.5, 2.0};
  memcpy(p.slider_disturbance, Fd, sizeof Fd);
  simrun r = sim_run(&p);
  for (int i = 0; i < 3; i++) {
    double e = last_slider_error(&r, i), want = -Fd[i] / p.kp;
    print_message("k_i = 0: slider %d static error %.6e m, -F_d/k_p = %.6e m\n", i + 1, e, want);
    assert_true(fabs(e / want - 1.0) < 1e-3);
  }
  sim_done(&r);
}

static void integral_removes_drag(void **st)
{
  (void)st;
  fpm_params p;
  servo_base(&p);
  p.modes = 1;
  p.kp = 4e4;
  p.kd = 400;
  p.ki = 8e5; /* slowest pole near −k_i/k_p = −20 1/s */
  p.horizon = 0.2;
  p.slider_disturbance[0] = p.slider_disturbance[1] = p.slider_disturbance[2] = 1.0;
  double f, lam = max_real(&p, &f);
  simrun r = sim_run(&p);
  /* the decay rate of slider 1's error over the last 80 ms */
  const int n = fpm_sim_nrows(r.s), c = sim_col(&r, "rho1");
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int np = 0;
  for (int k = 0; k < n; k++) {
    const double *row = fpm_sim_row(r.s, k);
    if (row[0] < 0.12) continue;
    double rd[3], rdd[3];
    fpm_error e;
    assert_int_equal(fpm_model_desired_sliders(r.m, row[0], rd, rdd, &e), FPM_OK);
    double y = log(fabs(rd[0] - row[c]));
    sx += row[0];
    sy += y;
    sxx += row[0] * row[0];
    sxy += row[0] * y;
    np++;
  }
  double rate = (np * sxy - sx * sy) / (np * sxx - sx * sx);
  double e_end = last_slider_error(&r, 0);
  print_message("k_i = %g: error %.3e m at %g s (F_d/k_p = %.3e m), decay %.3f 1/s, slowest "
                "pole %.3f 1/s\n",
                p.ki, e_end, p.horizon, 1.0 / p.kp, rate, lam);
  assert_true(fabs(e_end) < 0.05 / p.kp);
  assert_true(fabs(rate / lam - 1.0) < 0.01);
  sim_done(&r);
}

/* Every term on: the two formulations agree as in test_formulations.c. */
static void formulations_agree(void **st)
{
  (void)st;
  fpm_params p;
  servo_base(&p);
  p.ki = 2e5;
  p.tau_f = 3e-5;
  p.force_max = 40.0;
  p.force_unlimited = 0;
  p.loop_delay = 1.5e-4;
  p.pade_order = 3;
  p.tau_a = 1e-4;
  p.friction_viscous = 3.0;
  p.friction_coulomb = 1.0;
  p.friction_velocity = 1e-2;
  p.slider_disturbance[1] = 0.5;
  p.tau_v = 3e-5;
  p.rtol = 1e-11;
  p.atol = 1e-15;
  fpm_params q = p;
  q.formulation = FPM_FORM_MULTIPLIERS;
  simrun a = sim_run(&p), b = sim_run(&q);
  double d = sim_pose_diff(&a, &b), dF = sim_coldiff(&a, &b, "F1");
  print_message("every servo term on: embedded vs multipliers %.3e m, F1 %.3e N; force "
                "clamped: %d\n",
                d, dF, fpm_sim_get_summary(a.s)->force_saturated);
  assert_true(fpm_sim_get_summary(a.s)->force_saturated);
  assert_true(d < 1e-11); /* measured 1.1e-14 */
  sim_done(&a);
  sim_done(&b);
}

/* The sampled controller: the command is a staircase held between the
 * application instants, and the column Fcmd shows it. */
static void sampled_holds(void **st)
{
  (void)st;
  fpm_params p;
  servo_base(&p);
  p.sample_rate = 2000.0; /* hold 500 µs; output every 100 µs */
  p.loop_delay = 2.5e-4;
  simrun r = sim_run(&p);
  int c = sim_col(&r, "Fcmd1"), changes = 0;
  for (int k = 1; k < fpm_sim_nrows(r.s); k++) {
    const double *a = fpm_sim_row(r.s, k - 1), *b = fpm_sim_row(r.s, k);
    if (a[c] != b[c]) {
      changes++;
      /* a change lands only at t_k + T = k/f_s + 250 µs */
      double ph = fmod(b[0] - 2.5e-4 + 1e-9, 5e-4);
      assert_true(ph < 1e-4 + 2e-9);
    }
  }
  print_message("sampled at 2 kHz: %d changes of the held command in %d samples\n", changes,
                fpm_sim_nrows(r.s));
  assert_true(changes > 30 && changes <= 60);
  sim_done(&r);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(delay_limit),           cmocka_unit_test(filter_limit),
    cmocka_unit_test(current_loop_limit),    cmocka_unit_test(amplifier_limit),
    cmocka_unit_test(pade_orders),           cmocka_unit_test(sampled_converges),
    cmocka_unit_test(sampled_holds),         cmocka_unit_test(energy_with_friction),
    cmocka_unit_test(delay_limits_damping),  cmocka_unit_test(drag_static_error),
    cmocka_unit_test(integral_removes_drag), cmocka_unit_test(formulations_agree),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
