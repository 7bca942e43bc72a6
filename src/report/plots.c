/* plots.c — the figures of a move and of an optimization (plots.h). */
#include "plots.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/model.h"
#include "flexpm/sim.h"

static fpm_status nomem(fpm_error *err)
{
  return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
}

/* Run k's style: the last run (the optimum, the design) solid, the others
 * dashed and dotted. */
static fpm_fig_style style_of(int k, int n)
{
  if (k == n - 1) return FPM_FIG_SOLID;
  return k % 2 ? FPM_FIG_DOTTED : FPM_FIG_DASHED;
}

/* Add column NAME of every run (time in ms on x, value × scale on y). */
static fpm_status add_runs(fpm_figure *f, const fpm_run_ref *runs, int n, const char *name,
                           double scale, const char *suffix, fpm_error *err)
{
  for (int k = 0; k < n; k++) {
    const fpm_trace *t = runs[k].t;
    int ct = fpm_trace_col(t, "t"), c = fpm_trace_col(t, name);
    if (ct < 0 || c < 0) continue;
    double *x = malloc((size_t)t->nrows * sizeof *x), *y = malloc((size_t)t->nrows * sizeof *y);
    if (!x || !y) {
      free(x);
      free(y);
      return nomem(err);
    }
    fpm_trace_column(t, ct, 1e3, x);
    fpm_trace_column(t, c, scale, y);
    char label[256];
    snprintf(label, sizeof label, "%s%s", runs[k].label, suffix);
    fpm_status st = fpm_figure_add_line(f, label, x, y, t->nrows, style_of(k, n), err);
    free(x);
    free(y);
    if (st) return st;
  }
  return FPM_OK;
}

/* One figure of column NAME over all runs, with optional ±band lines. */
static fpm_status column_figure(fpm_doc *d, const char *fig, const char *title, const char *ylabel,
                                const fpm_run_ref *runs, int n, const char *name, double scale,
                                double band, const char *caption, fpm_error *err)
{
  fpm_figure *f;
  fpm_status st = fpm_figure_create(title, "t [ms]", ylabel, &f, err);
  if (st) return st;
  st = add_runs(f, runs, n, name, scale, "", err);
  if (st == FPM_OK && band > 0) st = fpm_figure_add_hline(f, band, "settling band", err);
  if (st == FPM_OK && band > 0) st = fpm_figure_add_hline(f, -band, "", err);
  if (st == FPM_OK) st = fpm_doc_figure(d, fig, f, caption, err);
  fpm_figure_free(f);
  return st;
}

fpm_status fpm_plot_errors(fpm_doc *d, const fpm_run_ref *runs, int n, double band, fpm_error *err)
{
  fpm_status st =
    column_figure(d, "error_x", "Platform error in x", "e_x [µm]", runs, n, "ex", 1e6, 1e6 * band,
                  "Platform position error e_x = x_desired − x (Figs. 4, 5), "
                  "with the settling band.",
                  err);
  if (st == FPM_OK)
    st =
      column_figure(d, "error_y", "Platform error in y", "e_y [µm]", runs, n, "ey", 1e6, 1e6 * band,
                    "Platform position error e_y (Fig. 6), with the settling band.", err);
  if (st == FPM_OK)
    st = column_figure(d, "error_phi", "Platform orientation error", "e_φ [mrad]", runs, n, "ephi",
                       1e3, 0, "Platform orientation error e_φ (Fig. 7).", err);
  return st;
}

fpm_status fpm_plot_tip(fpm_doc *d, const fpm_run_ref *runs, int n, fpm_error *err)
{
  return column_figure(d, "tip", "Tip deflection of link 1", "w_1(l) [mm]", runs, n, "w1", 1e3, 0,
                       "Transverse deflection of the tip of link 1 (Fig. 8).", err);
}

fpm_status fpm_plot_modal(fpm_doc *d, const fpm_run_ref *run, fpm_error *err)
{
  fpm_figure *f;
  char name[32], label[64];
  fpm_status st = fpm_figure_create("Modal coordinates of link 1", "t [ms]", "η_1j [µm]", &f, err);
  int added = 0;
  for (int j = 1; st == FPM_OK && j <= 8; j++) {
    snprintf(name, sizeof name, "eta1_%d", j);
    if (fpm_trace_col(run->t, name) < 0) break;
    fpm_run_ref one = {run->t, ""};
    snprintf(label, sizeof label, "mode %d", j);
    one.label = label;
    st = add_runs(f, &one, 1, name, 1e6, "", err);
    added++;
  }
  if (st == FPM_OK && added) {
    char caption[256];
    snprintf(caption, sizeof caption, "Modal coordinates η_1j of link 1, %s (Fig. 9).", run->label);
    st = fpm_doc_figure(d, "modal", f, caption, err);
  }
  fpm_figure_free(f);
  return st;
}

fpm_status fpm_plot_inputs(fpm_doc *d, const fpm_run_ref *runs, int n, fpm_error *err)
{
  fpm_status st = column_figure(d, "force", "Actuator force, chain 1", "F_1 [N]", runs, n, "F1",
                                1.0, 0, "Force of the linear actuator of chain 1 (Fig. 10).", err);
  int has_v = 0;
  for (int k = 0; k < n; k++) {
    int c = fpm_trace_col(runs[k].t, "V1");
    for (int r = 0; c >= 0 && r < runs[k].t->nrows; r++)
      has_v |= runs[k].t->v[(size_t)r * runs[k].t->ncols + c] != 0.0;
  }
  if (st == FPM_OK && has_v)
    st = column_figure(d, "voltage", "PZT voltage, link 1", "V_1 [V]", runs, n, "V1", 1.0, 0,
                       "Voltage applied to the PZT patch of link 1 (Fig. 10).", err);
  return st;
}

/* ---- Eq. (34) ------------------------------------------------------------ */

/* g_j of a patch of the chosen length centred at x, normalized by its
 * largest magnitude along the link. */
static void eq34_curve(const fpm_model *m, int j, double len, double l, double *xc, double *g,
                       int n)
{
  double gmax = 0.0;
  for (int i = 0; i < n; i++) {
    xc[i] = len / 2 + (l - len) * i / (n - 1);
    g[i] = fpm_model_sign_condition(m, j, xc[i] - len / 2, xc[i] + len / 2);
    gmax = fmax(gmax, fabs(g[i]));
  }
  for (int i = 0; i < n; i++) {
    g[i] = gmax > 0 ? g[i] / gmax : 0.0;
    xc[i] *= 1e3;
  }
}

fpm_status fpm_plot_eq34(fpm_doc *d, const fpm_params *p, fpm_error *err)
{
  enum { N = 201 };
  if (p->modes < 1 || !p->pzt_enabled) return FPM_OK;
  fpm_model *m;
  fpm_figure *f = NULL;
  double xc[N], g[N], len = p->a2 - p->a1;
  fpm_status st = fpm_model_create(p, &m, err);
  if (st == FPM_OK)
    st = fpm_figure_create("Eq. (34) sign condition along the link", "patch centre [mm]",
                           "normalized margin (> 0: damped)", &f, err);
  for (int j = 1; st == FPM_OK && j <= p->modes; j++) {
    char label[32];
    eq34_curve(m, j, len, p->link_length, xc, g, N);
    snprintf(label, sizeof label, "mode %d", j);
    st = fpm_figure_add_line(f, label, xc, g, N,
                             j == 1     ? FPM_FIG_SOLID
                               : j == 2 ? FPM_FIG_DASHED
                                        : FPM_FIG_DOTTED,
                             err);
  }
  if (st == FPM_OK) st = fpm_figure_add_hline(f, 0.0, "", err);
  if (st == FPM_OK) st = fpm_figure_add_band(f, 1e3 * p->a1, 1e3 * p->a2, "the patch", err);
  if (st == FPM_OK) {
    char caption[512];
    snprintf(caption, sizeof caption,
             "Eq. (34) margin (ψ_j(a2) − ψ_j(a1))(ψ'_j(a2) − ψ'_j(a1)) of a %.0f mm patch as a "
             "function of where its centre is, normalized per mode; the band is the patch at "
             "%.1f … %.1f mm. The L-type feedback damps mode j (in the pinned-free shapes) where "
             "the curve is positive.",
             1e3 * len, 1e3 * p->a1, 1e3 * p->a2);
    st = fpm_doc_figure(d, "eq34", f, caption, err);
  }
  fpm_figure_free(f);
  fpm_model_free(m);
  return st;
}

/* ---- convergence ------------------------------------------------------------ */

fpm_status fpm_plot_history(fpm_doc *d, const double *f, const double *viol, int n, double ctol,
                            fpm_error *err)
{
  if (n < 1) {
    fpm_doc_para(d, "No evaluations are recorded: no convergence history.");
    return FPM_OK;
  }
  double *k = malloc((size_t)n * sizeof *k), *best = malloc((size_t)n * sizeof *best);
  double *v = malloc((size_t)n * sizeof *v);
  fpm_figure *fo = NULL, *fv = NULL;
  fpm_status st = k && best && v ? FPM_OK : nomem(err);
  double b = NAN;
  for (int i = 0; st == FPM_OK && i < n; i++) {
    k[i] = i + 1;
    /* The best feasible objective so far (a failed point is NaN). */
    if (isfinite(f[i]) && viol[i] <= ctol && !(f[i] >= b)) b = f[i];
    best[i] = b;
    v[i] = isfinite(viol[i]) ? fmax(viol[i], 1e-9) : NAN;
  }
  if (st == FPM_OK)
    st = fpm_figure_create("Objective per evaluation", "evaluation", "objective", &fo, err);
  if (st == FPM_OK) st = fpm_figure_add_line(fo, "objective", k, f, n, FPM_FIG_POINTS, err);
  int any_feasible = 0;
  double lo = INFINITY, hi = 0.0;
  for (int i = 0; i < n && st == FPM_OK; i++) {
    any_feasible |= isfinite(best[i]);
    if (isfinite(f[i])) lo = fmin(lo, f[i]), hi = fmax(hi, f[i]);
  }
  /* Objectives of far-off (infeasible) points would flatten the rest. */
  if (st == FPM_OK) fpm_figure_set_log(fo, 0, lo > 0 && hi / lo > 100);
  if (st == FPM_OK && any_feasible)
    st = fpm_figure_add_line(fo, "best feasible so far", k, best, n, FPM_FIG_SOLID, err);
  if (st == FPM_OK)
    st = fpm_doc_figure(d, "history_objective", fo,
                        "The optimizer's convergence: the objective of every evaluation (study.db) "
                        "and the best feasible one so far.",
                        err);
  if (st == FPM_OK)
    st = fpm_figure_create("Constraint violation per evaluation", "evaluation",
                           "largest scaled violation", &fv, err);
  if (st == FPM_OK) fpm_figure_set_log(fv, 0, 1);
  if (st == FPM_OK) st = fpm_figure_add_line(fv, "max violation", k, v, n, FPM_FIG_POINTS, err);
  if (st == FPM_OK)
    st = fpm_doc_figure(
      d, "history_violation", fv,
      "The largest constraint violation of every evaluation, scaled as the "
      "optimizer sees it (violations of 1e-9 and below, feasible points among them, are "
      "drawn at 1e-9).",
      err);
  fpm_figure_free(fo);
  fpm_figure_free(fv);
  free(k);
  free(best);
  free(v);
  return st;
}

/* ---- the servo as built (docs/servo.md) ------------------------------------- */

/* Column c of t as steps held from one output sample to the next, over
 * t ≤ tmax [ms on x]. */
static int staircase(const fpm_trace *t, int ct, int c, double tmax, double *x, double *y)
{
  int n = 0;
  for (int r = 0; r < t->nrows; r++) {
    double tr = t->v[(size_t)r * t->ncols + ct], v = t->v[(size_t)r * t->ncols + c];
    if (tr > tmax) break;
    if (n > 0) {
      x[n] = 1e3 * tr;
      y[n] = y[n - 1];
      n++;
    }
    x[n] = 1e3 * tr;
    y[n] = v;
    n++;
  }
  return n;
}

fpm_status fpm_plot_held_force(fpm_doc *d, const fpm_run_ref *run, double sample_rate, double tmax,
                               fpm_error *err)
{
  const fpm_trace *t = run->t;
  int ct = fpm_trace_col(t, "t"), cc = fpm_trace_col(t, "Fcmd1"), cf = fpm_trace_col(t, "F1");
  if (ct < 0 || cc < 0 || cf < 0) return FPM_OK;
  double *x = malloc(2 * (size_t)t->nrows * sizeof *x),
         *y = malloc(2 * (size_t)t->nrows * sizeof *y);
  fpm_figure *f = NULL;
  fpm_status st = x && y
    ? fpm_figure_create(sample_rate > 0 ? "Held force command, chain 1" : "Force command, chain 1",
                        "t [ms]", "force [N]", &f, err)
    : nomem(err);
  int n = st == FPM_OK ? staircase(t, ct, cc, tmax, x, y) : 0;
  if (st == FPM_OK)
    st = fpm_figure_add_line(f, sample_rate > 0 ? "held command" : "command", x, y, n,
                             FPM_FIG_SOLID, err);
  for (int r = 0, k = 0; st == FPM_OK && r < t->nrows; r++) {
    double tr = t->v[(size_t)r * t->ncols + ct];
    if (tr > tmax) break;
    x[k] = 1e3 * tr;
    y[k] = t->v[(size_t)r * t->ncols + cf];
    n = ++k;
  }
  if (st == FPM_OK)
    st = fpm_figure_add_line(f, "applied force (current loop)", x, y, n, FPM_FIG_DASHED, err);
  if (st == FPM_OK) {
    char caption[512];
    if (sample_rate > 0)
      snprintf(caption, sizeof caption,
               "The force command of chain 1 as the %g Hz controller holds it (zero-order hold, "
               "drawn as held between output samples: it changes every %g µs), and the force the "
               "current loop applies (docs/servo.md §4). Output every simulation.output_dt.",
               sample_rate, 1e6 / sample_rate);
    else
      snprintf(caption, sizeof caption,
               "The force command of chain 1 after the loop delay and the drive's clamp, and the "
               "force the current loop applies (docs/servo.md §1).");
    st = fpm_doc_figure(d, "held_force", f, caption, err);
  }
  fpm_figure_free(f);
  free(x);
  free(y);
  return st;
}

fpm_status fpm_plot_loop(fpm_doc *d, const fpm_params *p, fpm_error *err)
{
  enum { NF = 600 };
  double f[NF], mag[NF], ph[NF];
  fpm_loop_margins mg;
  fpm_model *m = NULL;
  fpm_figure *fm = NULL, *fp = NULL;
  for (int k = 0; k < NF; k++)
    f[k] = pow(10.0, -1.0 + 5.3 * k / (NF - 1)); /* 0.1 Hz … 20 kHz */
  fpm_status st = fpm_model_create(p, &m, err);
  if (st == FPM_OK) st = fpm_loop_response(m, 0, NF, f, mag, ph, &mg, err);
  if (st == FPM_OK)
    st = fpm_figure_create("Open position loop of chain 1 (links locked): gain", "f [Hz]",
                           "|L| [dB]", &fm, err);
  if (st == FPM_OK) fpm_figure_set_log(fm, 1, 0);
  if (st == FPM_OK) st = fpm_figure_add_line(fm, "|L(j2πf)|", f, mag, NF, FPM_FIG_SOLID, err);
  if (st == FPM_OK) st = fpm_figure_add_hline(fm, 0.0, "0 dB", err);
  if (st == FPM_OK)
    st = fpm_figure_create("Open position loop of chain 1 (links locked): phase", "f [Hz]",
                           "∠L [deg]", &fp, err);
  if (st == FPM_OK) fpm_figure_set_log(fp, 1, 0);
  if (st == FPM_OK) st = fpm_figure_add_line(fp, "∠L(j2πf)", f, ph, NF, FPM_FIG_SOLID, err);
  if (st == FPM_OK) st = fpm_figure_add_hline(fp, -180.0, "−180°", err);
  char caption[768];
  snprintf(caption, sizeof caption,
           "Frequency response of the open position loop of chain 1 at the design: the links "
           "locked, chains 2 and 3 closed by their servos, chain 1 broken where its force acts on "
           "its slider (from the linearization at the home pose of docs/servo.md §5). Gain "
           "crossover %.4g Hz, phase margin %.3g°; phase crossover %.4g Hz, gain margin %.3g dB "
           "(and %.3g dB at %.4g Hz below the crossover).",
           mg.gain_crossover_hz, mg.phase_margin_deg, mg.phase_crossover_hz, mg.gain_margin_db,
           mg.lower_gain_margin_db, mg.lower_phase_crossover_hz);
  if (st == FPM_OK) st = fpm_doc_figure(d, "loop_gain", fm, caption, err);
  if (st == FPM_OK) st = fpm_doc_figure(d, "loop_phase", fp, caption, err);
  if (st == FPM_OK) {
    static const char *const head[] = {"margin", "value", "at"};
    char v[3][32], at[3][32];
    snprintf(v[0], 32, "%.3g°", mg.phase_margin_deg);
    snprintf(at[0], 32, "%.4g Hz", mg.gain_crossover_hz);
    snprintf(v[1], 32, "%.3g dB", mg.gain_margin_db);
    snprintf(at[1], 32, "%.4g Hz", mg.phase_crossover_hz);
    snprintf(v[2], 32, "%.3g dB", mg.lower_gain_margin_db);
    snprintf(at[2], 32, "%.4g Hz", mg.lower_phase_crossover_hz);
    static const char *const what[] = {"phase margin (gain crossover)",
                                       "gain margin (phase crossover above it)",
                                       "gain reduction margin (phase crossover below it)"};
    fpm_doc_table(d, 3, head);
    for (int i = 0; i < 3; i++)
      fpm_doc_row(d, (const char *const[]){what[i], v[i], at[i]});
    fpm_doc_table_end(d);
  }
  fpm_figure_free(fm);
  fpm_figure_free(fp);
  fpm_model_free(m);
  return st;
}
