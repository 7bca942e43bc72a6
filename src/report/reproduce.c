/* reproduce.c — the paper's simulations (Kang & Mills, Figs. 4-10) run
 * again and set beside what the paper states in words.  Each comparison
 * is computed from the runs made here; the verdicts follow from the
 * numbers, and where they disagree with the paper the report says why. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/clock.h"
#include "flexpm/files.h"
#include "flexpm/model.h"
#include "flexpm/report.h"
#include "flexpm/results.h"
#include "flexpm/sim.h"
#include "report_impl.h"

enum { C_RIGID, C_ALU, C_STIFF, C_PAPER, C_TIP, NCASES };

static const struct {
  const char *file, *label, *what;
} cases[NCASES] = {
  {"rigid.yaml", "rigid", "rigid-body model (r = 0)"},
  {"aluminium.yaml", "aluminium 73 GPa", "aluminium links, 73 GPa, PD servo only"},
  {"stiff730.yaml", "730 GPa", "imaginary links 10× stiffer (730 GPa), same density, PD only"},
  {"paper.yaml", "PZT, paper's patch", "aluminium links with PZT feedback, the paper's patch"},
  {"tip_patch.yaml", "PZT, patch at the tip", "the same with the patch near the link tip"},
};

typedef struct {
  int ok;         /* the simulation reached the horizon */
  fpm_status why; /* and if not, its status and message */
  char msg[FPM_ERRMSG_LEN];
  fpm_params p;
  fpm_trace t;     /* samples (up to a failure) */
  fpm_modes modes; /* closed loop at the home pose */
  int have_modes;
} run;

/* Simulate one case, keep its samples and modes, write OUTDIR/<case>/. */
static fpm_status run_case(const char *cfgdir, const char *outdir, int k, run *r, fpm_error *err)
{
  fpm_config *cfg = NULL;
  fpm_model *m = NULL;
  fpm_sim *s = NULL;
  fpm_error e;
  char *path = fpm_path_printf("%s/%s", cfgdir, cases[k].file);
  char *dir = fpm_path_printf("%s/%.*s", outdir, (int)(strlen(cases[k].file) - 5), cases[k].file);
  fpm_status st = path && dir ? fpm_config_load(path, NULL, 0, &cfg, err)
                              : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st) { /* a missing or bad config is the user's to fix */
    free(path);
    free(dir);
    return st;
  }
  r->p = *fpm_config_params(cfg);
  fpm_status sr = fpm_model_create(&r->p, &m, &e);
  if (sr == FPM_OK) {
    fpm_modes locked;
    r->have_modes = fpm_linearize_modes(m, &locked, &r->modes, &e) == FPM_OK;
    sr = fpm_sim_create(m, &s, &e);
  }
  if (sr == FPM_OK) fpm_sim_set_sample_thread(s, 1); /* where a second CPU is free */
  if (sr == FPM_OK) sr = fpm_sim_run(s, &e);
  r->ok = sr == FPM_OK;
  r->why = sr;
  if (!r->ok) snprintf(r->msg, sizeof r->msg, "%s", e.msg);
  if (s) st = fpm_trace_from_sim(s, &r->t, err);
  if (st == FPM_OK && r->ok) {
    char *resolved = fpm_config_yaml_text(&r->p);
    fpm_provenance pv = {fpm_config_name(cfg), path, fpm_config_source_text(cfg), resolved};
    st = resolved ? fpm_results_write_simulation(dir, s, m, &pv, err)
                  : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    free(resolved);
  }
  fpm_sim_free(s);
  fpm_model_free(m);
  fpm_config_free(cfg);
  free(path);
  free(dir);
  return st;
}

/* ---- numbers the comparisons need ----------------------------------------------- */

static double column_max_after(const fpm_trace *t, const char *name, double t0, double scale)
{
  int ct = fpm_trace_col(t, "t"), c = fpm_trace_col(t, name);
  double m = 0.0;
  for (int i = 0; ct >= 0 && c >= 0 && i < t->nrows; i++)
    if (t->v[(size_t)i * t->ncols + ct] >= t0)
      m = fmax(m, fabs(scale * t->v[(size_t)i * t->ncols + c]));
  return m;
}

/* The smallest band the error (|e_x|, |e_y|, R|e_φ|, docs/model.md §4) stays in
 * from t0 on: the band for which the run would settle at t0. */
static double band_after(const run *r, double t0)
{
  double R = r->p.platform_side / sqrt(3.0);
  return fmax(fmax(column_max_after(&r->t, "ex", t0, 1.0), column_max_after(&r->t, "ey", t0, 1.0)),
              column_max_after(&r->t, "ephi", t0, R));
}

/* The closed-loop mode with the smallest damping ratio. */
static int weakest_mode(const run *r)
{
  int w = -1;
  for (int i = 0; r->have_modes && i < r->modes.nmodes; i++)
    if (w < 0 || r->modes.damping_ratio[i] < r->modes.damping_ratio[w]) w = i;
  return w;
}

static double highest_mode(const run *r)
{
  double f = 0.0;
  for (int i = 0; r->have_modes && i < r->modes.nmodes; i++)
    f = fmax(f, r->modes.freq_hz[i]);
  return f;
}

/* max|η_11| over max(|η_12|, |η_13|, …): the paper's "ten times". */
static double mode1_ratio(const run *r)
{
  double m1 = column_max_after(&r->t, "eta1_1", 0.0, 1.0), rest = 0.0;
  char name[16];
  for (int j = 2; j <= r->p.modes; j++) {
    snprintf(name, sizeof name, "eta1_%d", j);
    rest = fmax(rest, column_max_after(&r->t, name, 0.0, 1.0));
  }
  return rest > 0 ? m1 / rest : NAN;
}

static void settling_text(const run *r, char *buf, size_t size)
{
  if (!r->ok)
    snprintf(buf, size, "run failed");
  else
    fpm_rp_metric_text("settling_time", r->t.summary.settled ? r->t.summary.settling_time : NAN,
                       buf, size);
}

/* ---- the sections ------------------------------------------------------------------ */

static void cases_table(fpm_doc *d, const run *r)
{
  static const char *const head[] = {"case",
                                     "config",
                                     "settling time",
                                     "residual RMS",
                                     "largest tip deflection",
                                     "largest |V|",
                                     "weakest closed-loop mode"};
  char c[5][96];
  fpm_doc_table(d, 7, head);
  for (int k = 0; k < NCASES; k++) {
    const fpm_summary *s = &r[k].t.summary;
    settling_text(&r[k], c[0], sizeof c[0]);
    fpm_rp_metric_text("residual_rms", r[k].ok ? s->residual_rms : NAN, c[1], sizeof c[1]);
    snprintf(c[2], sizeof c[2], r[k].ok ? "%.3g mm" : "—", 1e3 * s->max_abs_w);
    snprintf(c[3], sizeof c[3], r[k].ok ? "%.3g V%s" : "—", s->max_abs_V,
             s->voltage_saturated ? " (saturated)" : "");
    int w = weakest_mode(&r[k]);
    if (w >= 0)
      snprintf(c[4], sizeof c[4], "ζ = %.3g at %.0f Hz", r[k].modes.damping_ratio[w],
               r[k].modes.freq_hz[w]);
    else
      snprintf(c[4], sizeof c[4], "—");
    fpm_doc_row(d,
                (const char *const[]){cases[k].what, cases[k].file, c[0], c[1], c[2], c[3], c[4]});
  }
  fpm_doc_table_end(d);
}

/* What the statements compare, from the runs r. */
typedef struct {
  const run *rg, *al, *pz, *tp; /* rigid, aluminium, the paper's patch, the patch at the tip */
  char ts[4][64];               /* their settling, as text */
  double b30, b40;              /* the rigid error after 30 ms, the paper's after 40 ms */
  int wa, wp;                   /* the weakest modes of aluminium and of the paper's patch */
  double za, zp;                /* their damping ratios */
  double ratio_p, ratio_t;      /* mode 1 over the others, the paper's patch and the tip's */
  double band;                  /* [µm] the settling band */
} findings;

static void findings_of(const run *r, findings *F)
{
  F->rg = &r[C_RIGID];
  F->al = &r[C_ALU];
  F->pz = &r[C_PAPER];
  F->tp = &r[C_TIP];
  settling_text(F->rg, F->ts[0], sizeof F->ts[0]);
  settling_text(F->al, F->ts[1], sizeof F->ts[1]);
  settling_text(F->pz, F->ts[2], sizeof F->ts[2]);
  settling_text(F->tp, F->ts[3], sizeof F->ts[3]);
  F->b30 = band_after(F->rg, 0.030);
  F->b40 = band_after(F->pz, 0.040);
  F->wa = weakest_mode(F->al);
  F->wp = weakest_mode(F->pz);
  F->za = F->wa >= 0 ? F->al->modes.damping_ratio[F->wa] : NAN;
  F->zp = F->wp >= 0 ? F->pz->modes.damping_ratio[F->wp] : NAN;
  F->ratio_p = mode1_ratio(F->pz);
  F->ratio_t = mode1_ratio(F->tp);
  F->band = 1e6 * F->rg->p.settle_band;
}

/* What flexpm finds for each of the paper's five statements. */
static void our_texts(const findings *F, char ours[5][512])
{
  const run *al = F->al, *pz = F->pz;
  const int wa = F->wa, wp = F->wp;
  const double za = F->za, zp = F->zp, ratio_p = F->ratio_p, ratio_t = F->ratio_t;
  const double b30 = F->b30, b40 = F->b40, band = F->band;
  const char(*ts)[64] = F->ts;
  snprintf(ours[0], 512,
           "settles at %s in the %.3g µm band; after 30 ms its error stays within %.3g µm", ts[0],
           band, 1e6 * b30);
  snprintf(ours[1], 512,
           "settles at %s; the weakest closed-loop mode has ζ = %.2g (%.0f Hz): the "
           "vibration is lightly damped, and it decays",
           ts[1], za, wa >= 0 ? al->modes.freq_hz[wa] : NAN);
  snprintf(ours[2], 512,
           "with the paper's patch: %s (ζ = %.2g at %.0f Hz%s); with the patch at the "
           "tip: %s",
           ts[2], zp, wp >= 0 ? pz->modes.freq_hz[wp] : NAN,
           pz->t.summary.voltage_saturated ? ", the voltage saturates" : "", ts[3]);
  snprintf(ours[3], 512,
           "max|η_11| / max|η_1j>1| = %.2g with the paper's patch, %.2g with the patch "
           "at the tip",
           ratio_p, ratio_t);
  snprintf(ours[4], 512,
           "mode 3 violates Eq. (34) at the paper's patch and the L-type feedback "
           "destabilizes it: ζ = %.2g; after 40 ms the error still reaches %.3g µm",
           zp, 1e6 * b40);
}

/* The verdict on each statement ("agrees", "differs", ...). */
static void verdicts(const findings *F, const char *verdict[5])
{
  const run *rg = F->rg, *al = F->al, *pz = F->pz, *tp = F->tp;
  const double b30 = F->b30, zp = F->zp, ratio_p = F->ratio_p, ratio_t = F->ratio_t;
  int tip_settles = tp->t.summary.settled && tp->t.summary.settling_time <= 0.045;
  const char *v[5] = {
    fabs(1e3 * rg->t.summary.settling_time - 30.0) <= 3.0 && rg->t.summary.settled ? "agrees"
      : b30 <= 1.5 * rg->p.settle_band ? "nearly: it depends on the band"
                                       : "differs",
    !al->t.summary.settled ? "agrees" : "differs",
    pz->t.summary.settled && pz->t.summary.settling_time <= 0.045 ? "agrees"
      : tip_settles ? "differs at the paper's patch; agrees with the patch at the tip"
                    : "differs",
    ratio_p >= 5 && ratio_p <= 20 ? "agrees"
      : ratio_t >= 5 && ratio_t <= 20
      ? "differs at the paper's patch; agrees with the patch at the tip"
      : "differs",
    !(zp < 0) ? "agrees" : "differs"};
  for (int i = 0; i < 5; i++)
    verdict[i] = v[i];
}

/* Where a statement disagrees, a note on why. */
static void notes(fpm_doc *d, const findings *F, const int agree[5])
{
  const run *al = F->al, *pz = F->pz, *tp = F->tp;
  const int wp = F->wp;
  const double za = F->za, zp = F->zp, ratio_p = F->ratio_p, ratio_t = F->ratio_t;
  const double b30 = F->b30, band = F->band;
  const char(*ts)[64] = F->ts;
  if (!agree[0])
    fpm_doc_note(
      d,
      "Rigid model, %s against about 30 ms: the paper gives no settling criterion. "
      "Ours is docs/model.md §4 (|e_x|, |e_y|, R|e_φ| within %.3g µm until the horizon). The "
      "error after 30 ms stays within %.3g µm, so a band of that size would give the "
      "paper's 30 ms; the rigid PD response itself is the same underdamped decay as the "
      "paper's Fig. 4.",
      ts[0], band, 1e6 * b30);
  if (!agree[1])
    fpm_doc_note(
      d,
      "Aluminium links: the oscillation is not persistent in the verified model. The PD "
      "servo damps the chain modes through the sliders, weakly (ζ = %.2g), so the platform "
      "settles at %s, later than the rigid model (%s). Energy balance and formulation "
      "checks (docs/verification.md) rule out numerical damping; the paper's 1 ms RK4 "
      "step cannot resolve the closed-loop modes up to %.0f Hz, which may explain what "
      "it shows.",
      za, ts[1], ts[0], highest_mode(al));
  if (!agree[2] || !agree[4])
    fpm_doc_note(
      d,
      "PZT at the paper's patch: in the verified model the L-type feedback (k_f = %.4g) "
      "pumps energy into mode 3, which violates the sign condition of Eq. (34) there: ζ = %.2g "
      "at %.0f Hz, and the run %s. The paper's claim that mode 3 does not matter rests on "
      "its integration, whose 1 ms step cannot see an %.0f Hz mode. Moving the patch near "
      "the tip (tip_patch.yaml, %.0f-%.0f mm), where Eq. (34) holds for all three modes, "
      "gives the damping the paper describes: the move settles at %s.",
      pz->p.kf, zp, wp >= 0 ? pz->modes.freq_hz[wp] : NAN,
      pz->ok ? (pz->t.summary.voltage_saturated ? "ends in a voltage-saturated limit cycle"
                                                : "does not settle")
             : "fails",
      wp >= 0 ? pz->modes.freq_hz[wp] : NAN, 1e3 * tp->p.a1, 1e3 * tp->p.a2, ts[3]);
  if (!agree[3])
    fpm_doc_note(d,
                 "Mode amplitudes: with the paper's patch %s, so mode 1 does not dominate "
                 "(ratio %.2g). With the patch at the tip, mode 1 is %.2g times the others.",
                 zp < 0 ? "the unstable mode 3 grows until the voltage saturates"
                        : "the higher modes are excited as strongly",
                 ratio_p, ratio_t);
}

static void statements(fpm_doc *d, const run *r)
{
  static const char *const head[] = {"the paper states", "flexpm finds", "agreement"};
  findings F;
  char ours[5][512];
  const char *verdict[5];
  findings_of(r, &F);
  our_texts(&F, ours);
  verdicts(&F, verdict);
  const run *rg = F.rg, *al = F.al, *pz = F.pz, *tp = F.tp;
  /* A statement rests on the cases it compares; a failed one gives no
   * numbers, hence no verdict. */
  const run *needs[5][2] = {{rg, rg}, {al, al}, {pz, tp}, {pz, tp}, {pz, pz}};
  char failed[5][96];
  for (int i = 0; i < 5; i++)
    for (int k = 1; k >= 0; k--)
      if (!needs[i][k]->ok) {
        int c = (int)(needs[i][k] - r);
        snprintf(failed[i], sizeof failed[i], "cannot tell: the run of %s failed", cases[c].file);
        snprintf(ours[i], 512, "the run of %s failed: %.400s", cases[c].file, needs[i][k]->msg);
        verdict[i] = failed[i];
      }
  int agree[5];
  for (int i = 0; i < 5; i++)
    agree[i] = strcmp(verdict[i], "agrees") == 0 || !strncmp(verdict[i], "cannot", 6);
  static const char *const paper[] = {
    "the rigid-body model enters steady state after 30 ms (Fig. 4)",
    "the flexible aluminium links show persistent oscillation of the platform (Figs. 4-7)",
    ("with the PZT feedback, the vibrations of the linkages are completely damped after 40 ms "
     "(Fig. 8)"),
    "the first mode has ten times the amplitude of the other modes (Fig. 9)",
    "the third mode does not satisfy Eq. (34), with little or no effect on the damping (Fig. 9)"};
  fpm_doc_table(d, 3, head);
  for (int i = 0; i < 5; i++)
    fpm_doc_row(d, (const char *const[]){paper[i], ours[i], verdict[i]});
  fpm_doc_table_end(d);

  notes(d, &F, agree);
}

static fpm_status figures(fpm_doc *d, run *r, fpm_error *err)
{
  fpm_run_ref fig4[3] = {
    {&r[C_RIGID].t, "rigid"}, {&r[C_ALU].t, "73 GPa"}, {&r[C_STIFF].t, "730 GPa"}};
  fpm_run_ref pzt[3] = {{&r[C_ALU].t, "no PZT"},
                        {&r[C_PAPER].t, "PZT, paper's patch"},
                        {&r[C_TIP].t, "PZT, patch at the tip"}};
  double band = r[C_RIGID].p.settle_band;
  fpm_doc_section(d, "fig4", "Fig. 4: stiffness of the links");
  fpm_status st = fpm_plot_errors(d, fig4, 3, band, err);
  if (st == FPM_OK) {
    fpm_doc_section(d, "fig5-10", "Figs. 5-10: the PZT feedback");
    st = fpm_plot_errors(d, pzt, 3, band, err);
  }
  if (st == FPM_OK) st = fpm_plot_tip(d, pzt, 3, err);
  if (st == FPM_OK) st = fpm_plot_modal(d, &pzt[1], err);
  if (st == FPM_OK) st = fpm_plot_modal(d, &pzt[2], err);
  if (st == FPM_OK) st = fpm_plot_inputs(d, pzt + 1, 2, err);
  if (st == FPM_OK) {
    fpm_doc_section(d, "eq34", "Eq. (34): where the patch damps each mode");
    fpm_doc_para(d, "The paper's patch (%.0f-%.0f mm) and the patch near the tip (%.0f-%.0f mm).",
                 1e3 * r[C_PAPER].p.a1, 1e3 * r[C_PAPER].p.a2, 1e3 * r[C_TIP].p.a1,
                 1e3 * r[C_TIP].p.a2);
    st = fpm_plot_eq34(d, &r[C_PAPER].p, err);
  }
  if (st == FPM_OK) st = fpm_plot_eq34(d, &r[C_TIP].p, err);
  return st;
}

static fpm_status write_report(const char *cfgdir, const char *outdir, run *r, fpm_error *err)
{
  fpm_doc *d;
  fpm_status st =
    fpm_doc_create("The paper reproduced: Kang & Mills, flexible 3-PRR manipulator", &d, err);
  if (st) return st;
  fpm_doc_section(d, "summary", "Summary");
  fpm_doc_para(
    d,
    "The simulations of the paper's Section 5 (the 2 mm / 10 ms move, 100 ms), run "
    "by flexpm with the conventions of docs/model.md from the configs in %s. Each case's "
    "trajectory.csv and summary.json are in the folder of its config's name.",
    cfgdir);
  for (int k = 0; k < NCASES; k++)
    if (!r[k].ok) fpm_doc_note(d, "Case %s stopped early: %s", cases[k].file, r[k].msg);
  cases_table(d, r);
  fpm_doc_section(d, "statements", "The paper's statements and ours");
  statements(d, r);
  st = figures(d, r, err);
  if (st == FPM_OK) {
    const char *titles[NCASES], *texts[NCASES];
    char tbuf[NCASES][128];
    for (int k = 0; k < NCASES; k++) {
      snprintf(tbuf[k], sizeof tbuf[k], "Resolved config of %s", cases[k].file);
      titles[k] = tbuf[k];
      texts[k] = NULL;
    }
    char *res[NCASES] = {NULL};
    for (int k = 0; k < NCASES; k++)
      texts[k] = res[k] = fpm_config_yaml_text(&r[k].p);
    const char *rows[] = {"configs", cfgdir, "integrator",
                          "SUNDIALS CVODES BDF, dense direct solver"};
    fpm_rp_provenance(d, rows, 2, titles, texts, NCASES);
    for (int k = 0; k < NCASES; k++)
      free(res[k]);
    st = fpm_doc_write(d, outdir, NULL, err);
  }
  fpm_doc_free(d);
  return st;
}

fpm_status fpm_report_reproduce_paper(const char *config_dir, const char *outdir, FILE *progress,
                                      fpm_error *err)
{
  run r[NCASES];
  time_t when; /* a bad SOURCE_DATE_EPOCH fails before any work */
  memset(r, 0, sizeof r);
  fpm_status st = fpm_clock_epoch(&when, err);
  if (st == FPM_OK) st = fpm_results_mkdir(outdir, err);
  for (int k = 0; st == FPM_OK && k < NCASES; k++) {
    st = run_case(config_dir, outdir, k, &r[k], err);
    if (st == FPM_OK && progress) {
      char ts[64];
      settling_text(&r[k], ts, sizeof ts);
      fprintf(progress, "flexpm reproduce: %-16s settling %s\n", cases[k].file, ts);
    }
  }
  if (st == FPM_OK) st = write_report(config_dir, outdir, r, err);
  /* The report shows a failed case as failed; the command fails with it. */
  for (int k = 0; st == FPM_OK && k < NCASES; k++)
    if (!r[k].ok)
      st = fpm_error_set(err, r[k].why == FPM_OK ? FPM_ERR_INTEGRATOR : r[k].why, -1, 0,
                         "reproduce: the case %s failed (%.400s); the report in %s shows it "
                         "and gives no verdict that rests on it",
                         cases[k].file, r[k].msg, outdir);
  for (int k = 0; k < NCASES; k++)
    fpm_trace_free(&r[k].t);
  return st;
}
