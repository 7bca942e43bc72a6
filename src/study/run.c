/* run.c — an optimization study end to end (flexpm/run.h): the recorded
 * evaluation loop around fpm_optimize, the progress line, and the result
 * files design.yaml and optimum.json.
 *
 * Resuming relies on the optimizers being deterministic: given the same
 * answers they ask the same questions.  Every evaluation is looked up in
 * study.db first (bit-exact design vector), so a resumed study replays the
 * recorded part of its path from the database and computes only the rest.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <time.h>

#include "flexpm/json.h"
#include "flexpm/numbers.h"
#include "flexpm/clock.h"
#include "flexpm/cpus.h"
#include "flexpm/study_eval.h"
#include "flexpm/files.h"
#include "flexpm/recorder.h"
#include "flexpm/results.h"
#include "flexpm/run.h"
#include "fpm_version.h"
#include "cases_json.h"
#include "cases_mpi.h"
#include "cases_threads.h"
#include "gain_limits.h"
#include "prices.h"
#include "run_mpi.h"
#include "starts_threads.h"
#if FPM_HAVE_MPI
#include <mpi.h>

#include "flexpm/mpi_work.h"
#endif

typedef struct runner runner;

/* One thread's evaluations: the runner's own evaluator (lane 0, the
 * calling thread) or a helper's, and the start it is running. */
typedef struct {
  runner *R;
  fpm_study_eval *ev;
  int k;    /* the start (fpm_opt_problem.start) */
  long seq; /* its evaluations so far */
} lane;

struct runner {
  fpm_study_eval *ev;
  fpm_recorder *rec;
  const fpm_study_run_opts *o;
  const char *name;
  const fpm_study *study;
  fpm_opt_problem prob;
  long evals, fresh, failed;
  int have_best;
  double best_f, best_viol, t0;
  fpm_error rec_err; /* a recording failure stops the study */
  int rec_failed;
  double ctol;
  double forwarded_s; /* the time of the evaluations other ranks made */
  double waited_s;    /* rank 0: idle, waiting for the other ranks */
  int have_base;      /* the baseline evaluated for the results (write_results) */
  double f0, *c0;
  cJSON *m0, *cases0;
  /* Fault injection for the tests of interruption and resume: after this
   * many computed evaluations, raise signal fault_sig (0: never). */
  long fault_after;
  int fault_sig;
  int cases_mpi;                  /* the cases of each evaluation are shared over the ranks */
  fpm_case_threads *case_threads; /* or over the threads of this process */
#if FPM_HAVE_MPI
  fpm_study_mpi *mpi;        /* a multistart study shared over MPI ranks, or NULL */
  fpm_opt_scheduler mpi_sch; /* its scheduler (the lanes call it under mu) */
#endif
  int requesters; /* under MPI, rank 0: the other ranks' lanes, which ask for starts */
  /* The starts on threads of this process (starts_threads.h): what the
   * lanes share is under mu. */
  lane lanes[FPM_MAX_THREADS];
  int nlanes;
  pthread_mutex_t mu;
  fpm_start_order *order; /* the evaluations' serial numbering, or NULL */
  int start_threads;      /* the threads the starts ran on (1: this one) */
};

static void progress(runner *R, double f, const double *c, int status)
{
  if (status == FPM_EVAL_OK) {
    /* Best so far by the optimizer's own rule, with the study's ctol. */
    double v = fpm_opt_violation(&R->prob, c);
    if (!R->have_best || fpm_opt_better(v, f, R->best_viol, R->best_f, R->ctol)) {
      R->have_best = 1;
      R->best_f = f;
      R->best_viol = v;
    }
  }
  if (!R->o->progress) return;
  fprintf(R->o->progress,
          "%sflexpm optimize %s: evaluation %ld (%ld new, %ld failed) | best f %.6g | "
          "max violation %.2e | %.1f s%s",
          R->o->progress_tty ? "\r" : "", R->name, R->evals, R->fresh, R->failed,
          R->have_best ? R->best_f : NAN, R->have_best ? R->best_viol : NAN,
          fpm_clock_monotonic() - R->t0, R->o->progress_tty ? "   " : "\n");
  fflush(R->o->progress);
}

static double norm2(const double *v, int n)
{
  double s = 0.0;
  for (int k = 0; k < n; k++)
    s += v[k] * v[k];
  return sqrt(s);
}

_Static_assert((int)FPM_CASE_OK == (int)FPM_EVAL_OK && (int)FPM_CASE_FAILED == (int)FPM_EVAL_FAILED,
               "study.db stores the optimizer's evaluation statuses");

/* 1 if all of v (n) are finite. */
static int all_finite(const double *v, int n)
{
  for (int k = 0; v && k < n; k++)
    if (!isfinite(v[k])) return 0;
  return 1;
}

/* A recorded evaluation replayed must be one this study could have made:
 * a valid one has finite numbers (the recorder has checked its checksum). */
static int replay_ok(runner *R, int status, const double *f, const double *grad, const double *c,
                     const double *cjac)
{
  const int n = R->prob.n, m = R->prob.m;
  if (status != FPM_EVAL_OK ||
      (isfinite(*f) && all_finite(c, m) && all_finite(grad, n) && all_finite(cjac, m * n)))
    return 1;
  fpm_error_set(&R->rec_err, FPM_ERR_CONFIG, -1, 0,
                "%s/study.db: row %ld is a valid evaluation with a non-finite objective, "
                "constraint or gradient: the database is damaged or was edited; it cannot be "
                "replayed (start the study afresh in another directory)",
                R->o->outdir, fpm_recorder_last_row(R->rec));
  return 0;
}

/* Note evaluation of L's start (threads: for the serial numbering). */
static void note_order(lane *L, long row)
{
  runner *R = L->R;
  if (R->order && fpm_start_order_add(R->order, L->k, L->seq, row) != 0) {
    fpm_error_set(&R->rec_err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    R->rec_failed = 1;
  }
  L->seq++;
}

/* Under R->mu: 1 if the study stops; else the others' news (on the
 * calling thread) and the lookup in study.db (*found: answered there). */
static int eval_begin(lane *L, const double *x, double *f, double *grad, double *c, double *cjac,
                      int *found, int *status)
{
  runner *R = L->R;
  if ((R->o->interrupt && *R->o->interrupt) || R->rec_failed) return 1;
  if (L == &R->lanes[0]) {
#if FPM_HAVE_MPI
    if (R->mpi && R->rec) fpm_study_mpi_service(R->mpi); /* rank 0: the others' news */
#endif
    if (R->o->tick) R->o->tick(R->o->tick_ud);
  }
  if (R->rec &&
      (fpm_recorder_lookup(R->rec, x, grad != NULL, found, f, c, grad, cjac, status, &R->rec_err) !=
         FPM_OK ||
       (*found && !replay_ok(R, *status, f, grad, c, cjac)))) {
    R->rec_failed = 1;
    return 1;
  }
  if (*found) {
    R->evals++;
    note_order(L, fpm_recorder_last_row(R->rec));
    if (*status != FPM_EVAL_OK) R->failed++;
    progress(R, *f, c, *status);
  }
  return 0;
}

/* Under R->mu: record a computed evaluation (rank 0 or serial: study.db;
 * another rank: forwarded to rank 0); 0, or 1 if the study stops. */
static int eval_record(lane *L, fpm_case *cs)
{
  runner *R = L->R;
  cs->iteration = ++R->evals;
  if (R->o->ranks > 1 && L != &R->lanes[0]) /* another thread's: as another rank's */
    R->forwarded_s += cs->wall_s;
  if (R->rec && fpm_recorder_store(R->rec, cs, &R->rec_err) != FPM_OK) {
    R->rec_failed = 1;
    return 1;
  }
#if FPM_HAVE_MPI
  if (!R->rec && R->mpi) fpm_study_mpi_forward(R->mpi, cs); /* to rank 0 */
#endif
  note_order(L, R->rec ? fpm_recorder_last_stored(R->rec) : 0);
  R->fresh++;
  if (cs->status != FPM_EVAL_OK) R->failed++;
  progress(R, cs->f, cs->c, cs->status);
  return 0;
}

/* Compute the evaluation on L's evaluator (no lock held) and record it. */
static int eval_compute(lane *L, const double *x, double *f, double *grad, double *c, double *cjac)
{
  runner *R = L->R;
  const int n = R->prob.n, m = R->prob.m;
  double t = fpm_clock_monotonic();
  int status = fpm_study_evaluate(x, f, grad, c, cjac, L->ev);
  fpm_case cs = {.n = n,
                 .m = m,
                 .x = x,
                 .f = *f,
                 .c = c,
                 .grad = grad,
                 .cjac = cjac,
                 .grad_norm = grad ? norm2(grad, n) : 0.0,
                 .wall_s = fpm_clock_monotonic() - t,
                 .status = status}; /* .iteration when recorded */
  char *cases = NULL;               /* a robust study: every case of this evaluation */
  if (fpm_study_eval_robust(L->ev)) {
    cJSON *snap = fpm_cases_snapshot(L->ev);
    cases = fpm_json_print(snap, 0);
    cJSON_Delete(snap);
    cs.scenarios = cases;
  }
  if (status != FPM_EVAL_OK) {
    /* Nothing of a failed point is valid: record why, pass no numbers on. */
    *f = NAN;
    for (int j = 0; j < m; j++)
      c[j] = NAN;
    cs.f = NAN;
    cs.grad = cs.cjac = NULL;
    cs.grad_norm = 0.0;
    cs.note = fpm_study_eval_error(L->ev)->msg;
  }
  pthread_mutex_lock(&R->mu);
  int stop = eval_record(L, &cs);
  int fault = !stop && R->fault_after && R->fresh == R->fault_after;
  pthread_mutex_unlock(&R->mu);
  free(cases);
  if (fault) kill(getpid(), R->fault_sig); /* (to the calling thread: helpers block signals) */
  return stop ? FPM_EVAL_STOP : status;
}

/* The optimizer's evaluation: from study.db when recorded, else computed
 * and recorded (one transaction) before the optimizer sees it. */
static int run_eval(const double *x, double *f, double *grad, double *c, double *cjac, void *ud)
{
  lane *L = ud;
  int found = 0, status = FPM_EVAL_OK;
  pthread_mutex_lock(&L->R->mu);
  int stop = eval_begin(L, x, f, grad, c, cjac, &found, &status);
  pthread_mutex_unlock(&L->R->mu);
  if (stop) return FPM_EVAL_STOP;
  return found ? status : eval_compute(L, x, f, grad, c, cjac);
}

/* The start the lane's evaluations that follow belong to. */
static void lane_start(int k, void *ud)
{
  lane *L = ud;
  L->k = k;
  L->seq = 0;
}

/* ---- provenance in study.db -------------------------------------------- */

static char *settings_json(const fpm_opt_settings *s)
{
  cJSON *j = cJSON_CreateObject();
  cJSON_AddStringToObject(j, "algorithm", s->algorithm);
  cJSON_AddStringToObject(j, "local_algorithm", s->local_algorithm);
  cJSON_AddNumberToObject(j, "xtol_rel", s->xtol_rel);
  cJSON_AddNumberToObject(j, "ftol_rel", s->ftol_rel);
  cJSON_AddNumberToObject(j, "ctol", s->ctol);
  cJSON_AddNumberToObject(j, "max_evals", s->max_evals);
  cJSON_AddNumberToObject(j, "multistart", s->multistart);
  cJSON_AddNumberToObject(j, "seed", s->seed);
  char *text = fpm_json_print(j, 0);
  cJSON_Delete(j);
  return text;
}

static fpm_status record_meta(fpm_recorder *rec, const fpm_study *st, const fpm_study_run_opts *o,
                              fpm_error *err)
{
  char when[32], *opt = settings_json(fpm_study_optimizer(st));
  cJSON *sets = cJSON_CreateArray();
  for (int k = 0; k < o->nsets; k++)
    cJSON_AddItemToArray(sets, cJSON_CreateString(o->sets[k]));
  char *sets_text = cJSON_PrintUnformatted(sets);
  cJSON_Delete(sets);
  fpm_clock_utc(time(NULL), FPM_CLOCK_ISO, when, sizeof when);
  fpm_status s =
    opt && sets_text ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (s == FPM_OK && !o->resume) {
    char *cwd = getcwd(NULL, 0);
    const char *kv[][2] = {{"study_path", o->study_path ? o->study_path : ""},
                           {"sets", sets_text},
                           {"cwd", cwd ? cwd : ""},
                           {"study_source", fpm_study_source_text(st)},
                           {"flexpm_version", FPM_VERSION},
                           {"optimizer", opt},
                           {"start_time", when}};
    for (size_t k = 0; s == FPM_OK && k < sizeof kv / sizeof kv[0]; k++)
      s = fpm_recorder_set_meta(rec, kv[k][0], kv[k][1], err);
    free(cwd);
  } else if (s == FPM_OK) {
    /* The same study must continue: its files may not have changed. */
    char *was = fpm_recorder_get_meta(rec, "study_source");
    if (!was || strcmp(was, fpm_study_source_text(st)) != 0)
      s = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                        "cannot resume: the study's files or --set options differ from those "
                        "recorded in %s/study.db",
                        o->outdir);
    free(was);
    if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "resume_time", when, err);
  }
  free(opt);
  free(sets_text);
  return s;
}

/* ---- results ----------------------------------------------------------- */

/* The metrics of the last evaluation: a nominal study's; the worst case's
 * of a robust study that minimizes the worst, the mean over the cases of
 * one that minimizes the mean. */
static cJSON *metrics_json(const fpm_study_eval *ev, const fpm_study *st)
{
  const fpm_metric *m[FPM_NMETRICS];
  int worst = 0;
  fpm_study_eval_worst(ev, &worst);
  int by_case = fpm_study_eval_robust(ev) && fpm_study_aggregate(st) == FPM_AGG_WORST;
  for (int id = 0; id < FPM_NMETRICS; id++)
    m[id] = by_case ? fpm_study_eval_case_metric(ev, worst, id) : fpm_study_eval_metric(ev, id);
  return fpm_metric_set_json(m);
}

/* Evaluate x for the report (values only, not recorded); a robust study's
 * cases into *cases (when not NULL). */
static int report_eval(runner *R, const fpm_study *st, const double *x, double *f, double *c,
                       cJSON **metrics, cJSON **cases)
{
  int rc = fpm_study_evaluate(x, f, NULL, c, NULL, R->ev);
  *metrics = rc == FPM_EVAL_OK ? metrics_json(R->ev, st) : cJSON_CreateNull();
  if (cases) *cases = fpm_study_eval_robust(R->ev) ? fpm_cases_snapshot(R->ev) : NULL;
  return rc;
}

/* The baseline of the results: the system config's design (the paper's,
 * for the shipped studies), which need not be where the optimizer
 * started.  Evaluated once, by write_results or, under MPI, by rank 0
 * while it waits for the other ranks' last starts. */
static void baseline(runner *R, const fpm_study *st, double *xb)
{
  const fpm_problem_def *pb = fpm_study_problem(st);
  for (int k = 0; k < R->prob.n; k++)
    xb[k] =
      fpm_design_get(fpm_config_params(fpm_study_system(st)), (fpm_design_id)pb->var[k].design);
  if (R->have_base || !(R->c0 = calloc((size_t)R->prob.m + 1, sizeof(double)))) return;
  report_eval(R, st, xb, &R->f0, R->c0, &R->m0, &R->cases0);
  R->have_base = 1;
}

static cJSON *variables_json(const runner *R, const fpm_problem_def *pb, const double *xb,
                             const double *x)
{
  cJSON *a = cJSON_CreateArray();
  for (int k = 0; k < R->prob.n; k++) {
    const fpm_design_info *di = fpm_design_info_of(pb->var[k].design);
    cJSON *v = cJSON_CreateObject();
    cJSON_AddStringToObject(v, "name", di->name);
    cJSON_AddStringToObject(v, "unit", di->unit);
    cJSON_AddNumberToObject(v, "lower", R->prob.lb[k]);
    cJSON_AddNumberToObject(v, "upper", R->prob.ub[k]);
    cJSON_AddNumberToObject(v, "baseline", xb[k]);
    cJSON_AddNumberToObject(v, "start", R->prob.x0[k]);
    cJSON_AddNumberToObject(v, "optimum", x[k]);
    double tol = 1e-6 * (R->prob.ub[k] - R->prob.lb[k]);
    cJSON_AddStringToObject(v, "at_bound",
                            x[k] <= R->prob.lb[k] + tol     ? "lower"
                              : x[k] >= R->prob.ub[k] - tol ? "upper"
                                                            : "none");
    cJSON_AddItemToArray(a, v);
  }
  return a;
}

static cJSON *constraints_json(const runner *R, const double *c, const double *c0)
{
  cJSON *a = cJSON_CreateArray();
  for (int j = 0; j < R->prob.m; j++) {
    cJSON *v = cJSON_CreateObject();
    cJSON_AddStringToObject(v, "name", fpm_study_eval_con_name(R->ev, j));
    if (fpm_study_eval_robust(R->ev))
      cJSON_AddStringToObject(v, "scenario",
                              fpm_study_eval_case_name(R->ev, fpm_study_eval_con_case(R->ev, j)));
    cJSON_AddNumberToObject(v, "limit", fpm_study_eval_con_limit(R->ev, j));
    cJSON_AddNumberToObject(v, "g", c[j]); /* g ≤ 0 is satisfied (evaluate.c) */
    cJSON_AddNumberToObject(v, "margin", -c[j]);
    cJSON_AddNumberToObject(v, "scaled_margin", -c[j] / R->prob.c_scale[j]);
    cJSON_AddNumberToObject(v, "scale", R->prob.c_scale[j]);
    cJSON_AddNumberToObject(v, "baseline_g", c0[j]);
    /* Within the optimizer's constraint tolerance, in scaled units. */
    cJSON_AddBoolToObject(v, "satisfied", c[j] / R->prob.c_scale[j] <= R->ctol);
    cJSON_AddBoolToObject(v, "active", fabs(c[j] / R->prob.c_scale[j]) < 1e-3);
    cJSON_AddItemToArray(a, v);
  }
  return a;
}

/* The prices of the active limits (prices.c), from the optimum evaluated
 * once more with gradients (after the values above: a sensitivity run
 * takes other steps, and the reported metrics stay the plain run's). */
static fpm_status add_prices(runner *R, const fpm_opt_result *res, cJSON *j, fpm_error *err)
{
  const int n = R->prob.n, m = R->prob.m;
  double f, g[FPM_OPT_MAX_VARS], *c = calloc((size_t)m + 1, sizeof *c);
  double *J = calloc((size_t)m * (size_t)n + 1, sizeof *J);
  fpm_status st = c && J ? FPM_OK : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (st == FPM_OK && fpm_study_evaluate(res->x, &f, g, c, J, R->ev) != FPM_EVAL_OK)
    st = fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "the optimum's gradients: %s",
                       fpm_study_eval_error(R->ev)->msg);
  if (st == FPM_OK) st = fpm_study_prices(R->ev, &R->prob, res, g, J, j, err);
  free(c);
  free(J);
  return st;
}

/* optimum.json's status and objective (the optimum's f1, the baseline's f0). */
static void status_json(const runner *R, const fpm_problem_def *pb, const fpm_opt_result *res,
                        double f1, double f0, cJSON *j)
{
  cJSON *s = cJSON_AddObjectToObject(j, "status");
  cJSON_AddStringToObject(s, "solver", res->solver_status);
  cJSON_AddBoolToObject(s, "feasible", res->feasible);
  cJSON_AddBoolToObject(s, "interrupted", res->interrupted);
  cJSON_AddNumberToObject(s, "evaluations", (double)R->evals);
  cJSON_AddNumberToObject(s, "failed_evaluations", (double)R->failed);
  cJSON_AddNumberToObject(s, "best_start", res->best_start);
  cJSON_AddNumberToObject(s, "max_violation", res->max_violation);
  cJSON *o = cJSON_AddObjectToObject(j, "objective");
  cJSON_AddNumberToObject(o, "optimum", f1);
  cJSON_AddNumberToObject(o, "baseline", f0);
  cJSON *terms = cJSON_AddArrayToObject(o, "terms");
  for (int t = 0; t < pb->nterms; t++) {
    cJSON *x = cJSON_CreateObject();
    cJSON_AddStringToObject(x, "metric", fpm_metric_name(pb->term[t].metric));
    cJSON_AddNumberToObject(x, "weight", pb->term[t].weight);
    cJSON_AddNumberToObject(x, "scale", pb->term[t].scale);
    cJSON_AddItemToArray(terms, x);
  }
}

/* optimum.json's text: the optimum re-evaluated (and, for a robust study,
 * the start over the cases) beside the baseline; *ok1 whether the optimum
 * re-evaluated.  NULL when out of memory. */
static char *optimum_text(runner *R, const fpm_study *st, const fpm_opt_result *res,
                          fpm_study_outcome *out, int *ok1)
{
  const fpm_problem_def *pb = fpm_study_problem(st);
  double f1, *c1 = calloc((size_t)R->prob.m + 1, sizeof(double));
  double xb[FPM_OPT_MAX_VARS];
  cJSON *m1;
  baseline(R, st, xb);
  *ok1 = 0;
  if (!R->have_base || !c1) {
    free(c1);
    return NULL;
  }
  double f0 = R->f0, *c0 = R->c0;
  cJSON *m0 = R->m0, *cases0 = R->cases0; /* given to the document below */
  R->m0 = R->cases0 = NULL;
  cJSON *cases_start = NULL, *cases1 = NULL, *ms = NULL;
  int robust = fpm_study_eval_robust(R->ev);
  if (robust) { /* the start (a nominal optimum, say) over the cases */
    double fs;
    report_eval(R, st, R->prob.x0, &fs, c1, &ms, &cases_start);
    cJSON_Delete(ms);
  }
  *ok1 = report_eval(R, st, res->x, &f1, c1, &m1, &cases1) == FPM_EVAL_OK;
  out->f_baseline = f0;
  out->f_best = f1;
  cJSON *j = cJSON_CreateObject();
  cJSON_AddStringToObject(j, "flexpm_version", FPM_VERSION);
  cJSON_AddStringToObject(j, "study", R->name);
  cJSON_AddStringToObject(j, "problem", pb->name);
  status_json(R, pb, res, f1, f0, j);
  cJSON_AddItemToObject(j, "variables", variables_json(R, pb, xb, res->x));
  cJSON_AddItemToObject(j, "constraints", constraints_json(R, c1, c0));
  if (robust) fpm_cases_json(st, R->ev, res->x, cases0, cases_start, cases1, j);
  cJSON_Delete(cases0);
  cJSON_Delete(cases_start);
  cJSON_Delete(cases1);
  /* On the servo as built (docs/servo.md §7): what holds each variable. */
  if (*ok1 && fpm_params_servo_extended(fpm_config_params(fpm_study_system(st))))
    cJSON_AddItemToObject(j, "limits", fpm_limits_json(R->ev, &R->prob, res->x));
  fpm_error pe; /* prices that cannot be had are said so; the optimum stands */
  if (*ok1 && add_prices(R, res, j, &pe) != FPM_OK)
    cJSON_AddStringToObject(cJSON_GetObjectItem(j, "status"), "prices", pe.msg);
  cJSON *mt = cJSON_AddObjectToObject(j, "metrics");
  cJSON_AddItemToObject(mt, "baseline", m0);
  cJSON_AddItemToObject(mt, "optimum", m1);
  char *opt = settings_json(fpm_study_optimizer(st));
  cJSON_AddItemToObject(j, "optimizer", cJSON_Parse(opt ? opt : "{}"));
  free(opt);
  cJSON_AddStringToObject(j, "config_source", fpm_study_source_text(st));
  char *text = fpm_json_print(j, 1);
  cJSON_Delete(j);
  free(c1);
  return text;
}

/* design.yaml (the optimum as a complete config) and optimum.json (text),
 * both or neither (atomic.c). */
static fpm_status write_files(const runner *R, const fpm_opt_result *res, const char *text,
                              fpm_error *err)
{
  fpm_atomic_file *files[2] = {NULL, NULL};
  FILE *fy, *fj;
  fpm_status st = fpm_atomic_open_in(R->o->outdir, "design.yaml", &files[0], &fy, err);
  if (st == FPM_OK &&
      (st = fpm_atomic_open_in(R->o->outdir, "optimum.json", &files[1], &fj, err)) == FPM_OK) {
    fpm_params p;
    fpm_study_eval_params(R->ev, res->x, &p);
    fprintf(fy,
            "# design.yaml — the optimum of study %s (flexpm %s): a complete config;\n"
            "# re-simulate it with: flexpm simulate design.yaml\n",
            R->name, FPM_VERSION);
    if (fpm_config_write_yaml(&p, fy) != 0)
      st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot write %s/design.yaml", R->o->outdir);
    fputs(text, fj);
    fputc('\n', fj);
  }
  if (st == FPM_OK) return fpm_atomic_commit_all(files, 2, err);
  for (int k = 0; k < 2; k++)
    fpm_atomic_abort(files[k]);
  return st;
}

static fpm_status write_results(runner *R, const fpm_study *st, const fpm_opt_result *res,
                                fpm_study_outcome *out, fpm_error *err)
{
  int ok1;
  char *text = optimum_text(R, st, res, out, &ok1);
  fpm_status s = text ? write_files(R, res, text, err)
                      : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  free(text);
  if (s == FPM_OK && !ok1)
    s = fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "the optimum could not be re-evaluated: %s",
                      fpm_study_eval_error(R->ev)->msg);
  return s;
}

/* ---- the run ------------------------------------------------------------ */

/* The time on one rank, estimated as the run's wall time without rank 0's
 * waits for the others and with every rank's evaluations added to its own
 * (sweeps use the same rule, sweep_point.h); the parallel efficiency is
 * that over ranks × wall time, 1 for a serial run.  With threads inside
 * the ranks, rank 0's other threads' evaluations count as another rank's
 * and the efficiency is over every thread of every rank.  Unknown (NaN, not
 * recorded) when the cases of a robust study are shared over the ranks:
 * their times stay on the ranks (cases_mpi.c). */
static double serial_estimate(const runner *R, double wall_s)
{
  return wall_s - R->waited_s + R->forwarded_s;
}

static double efficiency(const runner *R, double wall_s)
{
  int ranks = R->o->ranks > 1 ? R->o->ranks : 1;
  if (!(wall_s > 0) || R->cases_mpi) return NAN;
  if (ranks > 1 && R->requesters > 0) /* threads inside the ranks: every one of them */
    ranks = (R->start_threads > 1 ? R->start_threads : 1) + R->requesters;
  return serial_estimate(R, wall_s) / (ranks * wall_s);
}

static void set_num(fpm_recorder *rec, const char *key, double v, fpm_error *err)
{
  char b[40];
  if (isfinite(v)) fpm_recorder_set_meta(rec, key, fpm_num_text(v, b, sizeof b), err);
}

/* The run's times into study.db (best effort: the results are written). */
static void record_times(const runner *R, const fpm_study_outcome *out, fpm_error *err)
{
  set_num(R->rec, "ranks", R->o->ranks > 1 ? R->o->ranks : 1, err);
  set_num(R->rec, "wall_s", out->wall_s, err);
  if (isfinite(out->efficiency)) {
    set_num(R->rec, "serial_estimate_s", serial_estimate(R, out->wall_s), err);
    set_num(R->rec, "rank0_wait_s", R->waited_s, err);
  }
  set_num(R->rec, "parallel_efficiency", out->efficiency, err);
  if (R->o->startup_s > 0) set_num(R->rec, "mpi_startup_s", R->o->startup_s, err);
  set_num(R->rec, "rank_cpus", fpm_cpus_available(), err); /* as in sweep.db */
  set_num(R->rec, "case_threads", fpm_cases_threads_count(R->case_threads), err);
  set_num(R->rec, "start_threads", R->start_threads > 1 ? R->start_threads : 1, err);
}

/* FLEXPM_FAULT="N:KILL", "N:INT" or "N:TERM" makes the process receive
 * that signal right after its N-th computed (and recorded) evaluation: the
 * tests of resume and of a clean interrupt use it (docs/reliability.md). */
static fpm_status fault_injection(runner *R, fpm_error *err)
{
  const char *f = getenv("FLEXPM_FAULT");
  char kind[8] = "", tail;
  long n = 0;
  if (!f || !strncmp(f, "report:", 7)) return FPM_OK; /* the CLI's (cmd_report.c) */
  if (sscanf(f, "%ld:%7[A-Z]%c", &n, kind, &tail) != 2 || n < 1 ||
      (strcmp(kind, "KILL") != 0 && strcmp(kind, "INT") != 0 && strcmp(kind, "TERM") != 0))
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "FLEXPM_FAULT = '%.40s': expected N:KILL, N:INT or N:TERM with N >= 1 "
                         "(the signal after the N-th new evaluation), or report:INT or "
                         "report:TERM (as the report starts): faults for the tests; unset it "
                         "for a normal run",
                         f);
  R->fault_after = n;
  R->fault_sig = !strcmp(kind, "KILL") ? SIGKILL : !strcmp(kind, "TERM") ? SIGTERM : SIGINT;
  return FPM_OK;
}

/* Rank 0 or the calling thread, waiting for the others' last starts. */
static void idle_baseline(void *ud)
{
  runner *R = ud;
  double xb[FPM_OPT_MAX_VARS];
  baseline(R, R->study, xb);
}

/* ---- the starts on threads of this process (starts_threads.h) ---------- */

/* The threads of this process for its starts: on one process, as
 * fpm_starts_threads_wanted says; under mpirun, where the ranks share the
 * starts, those for this rank's share, if every thread may call MPI. */
static int lanes_wanted(const runner *R, const fpm_study *st)
{
  const int ranks = R->o->ranks;
  if (ranks <= 1) return fpm_starts_threads_wanted(st, 1);
#if FPM_HAVE_MPI
  if (!fpm_mpi_threads_ok() || fpm_starts_threads_wanted(st, 1) < 2) return 1;
  return fpm_cpus_threads((fpm_study_optimizer(st)->multistart + ranks - 1) / ranks);
#else
  return 1;
#endif
}

/* Lane 0 is the runner's evaluator; a multistart study that may use more
 * CPUs gets one more evaluator a thread (fewer if one cannot be made).
 * Their samples stay on their own thread unless there is a CPU for each. */
static void attach_lanes(runner *R, const fpm_study *st)
{
  int want = lanes_wanted(R, st);
  fpm_error e2;
  /* (Under mpirun study.db holds the evaluations as they arrive.) */
  if (want < 2 || (R->o->ranks <= 1 && !(R->order = fpm_start_order_new()))) return;
  while (R->nlanes < want) {
    fpm_study_eval *ev = NULL;
    if (fpm_study_eval_create(st, &ev, &e2) != FPM_OK) break;
    R->lanes[R->nlanes++] = (lane){R, ev, 0, 0};
  }
  int samples = fpm_cpus_available() >= 2 * R->nlanes;
  for (int i = 0; R->nlanes > 1 && i < R->nlanes; i++)
    fpm_study_eval_set_sample_thread(R->lanes[i].ev, samples);
  if (R->nlanes == 1) {
    fpm_start_order_free(R->order);
    R->order = NULL;
  }
}

/* Lane 0: the runner's own evaluator, on the calling thread. */
static void lane0(runner *R)
{
  R->lanes[0] = (lane){R, R->ev, 0, 0};
  R->nlanes = 1;
}

static void release_lanes(runner *R)
{
  for (int i = 1; i < R->nlanes; i++)
    fpm_study_eval_free(R->lanes[i].ev);
  if (R->nlanes > 1) fpm_study_eval_set_sample_thread(R->ev, 1);
  R->nlanes = 1;
  fpm_start_order_free(R->order);
  R->order = NULL;
}

/* Each lane's copy of p, evaluating on its own evaluator. */
static void lane_problems(runner *R, const fpm_opt_problem *p, fpm_opt_problem *pl,
                          const fpm_opt_problem **pp)
{
  R->start_threads = R->nlanes;
  for (int i = 0; i < R->nlanes; i++) {
    pl[i] = *p;
    pl[i].ud = &R->lanes[i];
    pp[i] = &pl[i];
  }
}

/* The starts on the lanes' threads, then study.db numbered as a serial
 * run numbers it. */
static fpm_status optimize_threads(runner *R, const fpm_opt_problem *p, const fpm_opt_settings *s,
                                   fpm_opt_result *res, fpm_error *err)
{
  fpm_opt_problem pl[FPM_MAX_THREADS];
  const fpm_opt_problem *pp[FPM_MAX_THREADS];
  long first = R->evals + 1;
  lane_problems(R, p, pl, pp);
  fpm_status st =
    fpm_optimize_threads(pp, R->nlanes, s, R->rec ? idle_baseline : NULL, R, res, err);
  if (R->rec && !R->rec_failed &&
      fpm_start_order_apply(R->order, first, R->rec, &R->rec_err) != FPM_OK)
    R->rec_failed = 1;
  return st;
}

#if FPM_HAVE_MPI
/* rank 0: an evaluation another rank made, recorded as if made here. */
static void record_forwarded(const fpm_case *c, void *ud)
{
  runner *R = ud;
  fpm_case cs = *c;
  cs.iteration = ++R->evals;
  R->fresh++;
  R->forwarded_s += c->wall_s;
  if (!R->rec_failed && fpm_recorder_store(R->rec, &cs, &R->rec_err) != FPM_OK) R->rec_failed = 1;
  if (c->status != FPM_EVAL_OK) R->failed++;
  progress(R, c->f, c->c, c->status);
}

/* The ranks' scheduler for the lanes of this rank: its next start (with
 * the others' news, on rank 0) under the runner's lock, and its combine,
 * which the calling lane makes once the others are done. */
static int ranks_next_start(void *ud)
{
  runner *R = ud;
  pthread_mutex_lock(&R->mu);
  int k = R->mpi_sch.next_start(R->mpi_sch.ud);
  pthread_mutex_unlock(&R->mu);
  return k;
}

static void ranks_combine(fpm_opt_start *all, int nstarts, void *ud)
{
  runner *R = ud;
  R->mpi_sch.combine(all, nstarts, R->mpi_sch.ud);
}

/* The starts shared over the ranks, and over this rank's lanes. */
static fpm_status optimize_ranks(runner *R, const fpm_opt_problem *p, const fpm_opt_settings *s,
                                 fpm_opt_result *res, fpm_error *err)
{
  R->mpi_sch = fpm_study_mpi_scheduler(R->mpi);
  if (R->nlanes <= 1) return fpm_optimize_scheduled(p, s, &R->mpi_sch, res, err);
  fpm_opt_problem pl[FPM_MAX_THREADS];
  const fpm_opt_problem *pp[FPM_MAX_THREADS];
  const fpm_opt_scheduler outer = {ranks_next_start, ranks_combine, R};
  lane_problems(R, p, pl, pp);
  return fpm_optimize_threads_scheduled(pp, R->nlanes, s, &outer, R->rec ? idle_baseline : NULL, R,
                                        res, err);
}

/* The optimizer, with the starts shared over the ranks when asked. */
static fpm_status optimize(runner *R, const fpm_opt_problem *p, const fpm_opt_settings *s,
                           fpm_opt_result *res, fpm_error *err)
{
  if (R->o->ranks <= 1 || R->cases_mpi)
    return R->nlanes > 1 ? optimize_threads(R, p, s, res, err) : fpm_optimize(p, s, res, err);
  R->mpi = fpm_study_mpi_create(p->n, p->m, s->multistart, R->requesters, record_forwarded,
                                R->rec ? idle_baseline : NULL, R);
  if (!R->mpi) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  fpm_status st = optimize_ranks(R, p, s, res, err);
  R->waited_s += fpm_study_mpi_waited(R->mpi);
  fpm_study_mpi_free(R->mpi);
  R->mpi = NULL;
  return st;
}
#else
static fpm_status optimize(runner *R, const fpm_opt_problem *p, const fpm_opt_settings *s,
                           fpm_opt_result *res, fpm_error *err)
{
  if (R->o->ranks > 1)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "flexpm was built without MPI (meson -Dmpi)");
  if (R->nlanes > 1) return optimize_threads(R, p, s, res, err);
  return fpm_optimize(p, s, res, err);
}
#endif

/* Under MPI: whether every rank could start (rank 0 made the results
 * directory and study.db, every rank its evaluator), before any waits for
 * another; the largest status of all. */
static fpm_status all_started(const fpm_study_run_opts *o, fpm_status s)
{
#if FPM_HAVE_MPI
  if (o->ranks > 1) return fpm_study_mpi_agree(s);
#else
  (void)o;
#endif
  return s;
}

/* Under MPI: rank 0 learns how many lanes the other ranks have (each asks
 * for starts on its own); collective, after all_started. */
static void count_requesters(runner *R)
{
#if FPM_HAVE_MPI
  if (R->o->ranks <= 1) return;
  int rank, mine;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  mine = rank == 0 ? 0 : R->nlanes;
  MPI_Reduce(&mine, &R->requesters, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
#else
  (void)R;
#endif
}

/* A rank other than 0: its share of the starts, nothing written. */
static fpm_status run_worker(runner *R, const fpm_study *st, fpm_study_outcome *out, fpm_error *err)
{
  fpm_opt_result res;
  fpm_status s = fpm_study_eval_create(st, &R->ev, err);
  lane0(R);
  if (s == FPM_OK) attach_lanes(R, st);
  fpm_status all = all_started(R->o, s);
  count_requesters(R);
  if (s == FPM_OK && all != FPM_OK) s = all; /* rank 0 says why */
  if (s == FPM_OK) {
    fpm_study_eval_problem(R->ev, &R->prob);
    for (int k = 0; R->o->x0 && k < R->prob.n; k++)
      R->prob.x0[k] = fmin(fmax(R->o->x0[k], R->prob.lb[k]), R->prob.ub[k]);
    fpm_opt_problem p = R->prob;
    p.eval = run_eval;
    p.ud = &R->lanes[0];
    p.start = lane_start;
    /* The best start is rank 0's to report; a worker's own "no valid
     * point" is not an error. */
    s = optimize(R, &p, fpm_study_optimizer(st), &res, err);
    if (s == FPM_ERR_NUMERIC) s = FPM_OK;
  }
  release_lanes(R);
  out->evaluations = (int)R->evals;
  out->new_evaluations = (int)R->fresh;
  fpm_study_eval_free(R->ev);
  return s;
}

#if FPM_HAVE_MPI
/* A rank's threads for its share of the cases, if it has more than one
 * CPU (without them, its share runs on the calling thread). */
static void share_threads(runner *R, const fpm_study *st)
{
  int n = fpm_cases_threads_share_wanted(st, R->o->ranks);
  fpm_error e2;
  if (n > 1) R->case_threads = fpm_cases_threads_pool(R->ev, n, &e2);
  fpm_cases_mpi_set_threads(R->case_threads);
}

/* A rank other than 0 of a robust study whose cases are shared: it
 * evaluates its cases of every evaluation rank 0 makes. */
static fpm_status serve_cases(runner *R, const fpm_study *st, fpm_error *err)
{
  fpm_status s = fpm_study_eval_create(st, &R->ev, err);
  if (!fpm_cases_mpi_all_ok(s == FPM_OK))
    s = s != FPM_OK
      ? s
      : fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0, "rank 0 could not set up the study");
  else {
    share_threads(R, st);
    s = fpm_cases_mpi_serve(R->ev, err);
  }
  fpm_cases_mpi_set_threads(NULL);
  fpm_cases_threads_release(R->ev, R->case_threads);
  fpm_study_eval_free(R->ev);
  return s;
}

/* rank 0 of such a run: the other ranks set up the same cases. */
static fpm_status share_cases(runner *R, fpm_status s, fpm_error *err)
{
  if (!fpm_cases_mpi_all_ok(s == FPM_OK))
    return s != FPM_OK ? s
                       : fpm_error_set(err, FPM_ERR_NUMERIC, -1, 0,
                                       "another MPI rank could not set up the study's cases");
  fpm_cases_mpi_attach(R->ev, R->o->ranks);
  share_threads(R, R->study);
  return FPM_OK;
}
#endif

static int is_worker(const fpm_study_run_opts *o)
{
#if FPM_HAVE_MPI
  int rank = 0;
  if (o->ranks > 1) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank != 0;
#else
  (void)o;
  return 0;
#endif
}

/* Rank 0's (or a serial run's) set-up: the evaluator, its threads or
 * lanes, the results directory and study.db with its meta table; then
 * every rank learns whether all started.  *dbpath is the caller's. */
static fpm_status prepare(runner *R, const fpm_study *st, int cases_mpi, char **dbpath,
                          fpm_error *err)
{
  const fpm_study_run_opts *o = R->o;
  fpm_status s = fpm_study_eval_create(st, &R->ev, err);
#if FPM_HAVE_MPI
  if (cases_mpi && (s = share_cases(R, s, err)) != FPM_OK) cases_mpi = 0;
#endif
  R->cases_mpi = cases_mpi;
  int nct = s == FPM_OK && !cases_mpi ? fpm_cases_threads_wanted(st, o->ranks) : 1;
  if (nct > 1) {
    fpm_error e2; /* without the helpers, the cases run on this thread alone */
    R->case_threads = fpm_cases_threads_attach(R->ev, nct, &e2);
  }
  lane0(R);
  if (s == FPM_OK && !cases_mpi && !R->case_threads) attach_lanes(R, st);
  if (s == FPM_OK) s = fpm_results_mkdir(o->outdir, err);
  if (s == FPM_OK && !(*dbpath = fpm_path_printf("%s/study.db", o->outdir)))
    s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (s == FPM_OK) {
    fpm_study_eval_problem(R->ev, &R->prob);
    for (int k = 0; o->x0 && k < R->prob.n; k++)
      R->prob.x0[k] = fmin(fmax(o->x0[k], R->prob.lb[k]), R->prob.ub[k]);
    s = fpm_recorder_open(*dbpath, o->resume, R->prob.n, R->prob.m, &R->rec, err);
  }
  if (s == FPM_OK) s = record_meta(R->rec, st, o, err);
  if (!cases_mpi) { /* (the cases' own protocol ends its ranks: cases_mpi.c) */
    fpm_status all = all_started(o, s);
    count_requesters(R);
    if (s == FPM_OK && all != FPM_OK)
      s = fpm_error_set(err, all, -1, 0, "another rank could not start the study");
  }
  return s;
}

/* The outcome of a run that ended with status s, and its end in study.db. */
static void outcome(runner *R, fpm_status s, const fpm_opt_result *res, fpm_study_outcome *out)
{
  char when[32];
  out->wall_s = fpm_clock_monotonic() - R->t0;
  out->efficiency = efficiency(R, out->wall_s);
  if (R->rec) {
    fpm_clock_utc(time(NULL), FPM_CLOCK_ISO, when, sizeof when);
    fpm_error e2;
    fpm_recorder_set_meta(R->rec, res->interrupted ? "interrupt_time" : "end_time", when, &e2);
    record_times(R, out, &e2);
  }
  out->evaluations = (int)R->evals;
  out->new_evaluations = (int)R->fresh;
  out->failed = (int)R->failed;
  out->threads = R->start_threads > 1 ? R->start_threads : fpm_cases_threads_count(R->case_threads);
  if (s == FPM_OK) {
    out->interrupted = res->interrupted;
    out->feasible = res->feasible;
    snprintf(out->solver_status, sizeof out->solver_status, "%s", res->solver_status);
  }
}

static void runner_free(runner *R)
{
  fpm_recorder_close(R->rec);
#if FPM_HAVE_MPI
  if (R->cases_mpi) fpm_cases_mpi_release(R->ev);
  fpm_cases_mpi_set_threads(NULL);
#endif
  fpm_cases_threads_release(R->ev, R->case_threads);
  fpm_study_eval_free(R->ev);
  free(R->c0);
  cJSON_Delete(R->m0);
  cJSON_Delete(R->cases0);
}

fpm_status fpm_study_run(const fpm_study *st, const fpm_study_run_opts *o, fpm_study_outcome *out,
                         fpm_error *err)
{
  runner R;
  char *dbpath = NULL;
  fpm_opt_result res;
  memset(&R, 0, sizeof R);
  memset(&res, 0, sizeof res);
  memset(out, 0, sizeof *out);
  pthread_mutex_t unlocked = PTHREAD_MUTEX_INITIALIZER;
  R.mu = unlocked;
  R.o = o;
  R.study = st;
  R.name = fpm_study_name(st);
  R.t0 = fpm_clock_monotonic();
  R.ctol = fpm_study_optimizer(st)->ctol;
  fpm_status fs = fault_injection(&R, err);
  if (fs != FPM_OK) return fs;
  int cases_mpi = 0; /* a robust study's cases shared over the ranks */
#if FPM_HAVE_MPI
  cases_mpi = fpm_cases_mpi_wanted(st, o->ranks);
  if (cases_mpi && is_worker(o)) return serve_cases(&R, st, err);
#endif
  if (is_worker(o)) return run_worker(&R, st, out, err);
  fpm_status s = prepare(&R, st, cases_mpi, &dbpath, err);
  if (s == FPM_OK) {
    fpm_opt_problem p = R.prob;
    p.eval = run_eval;
    p.ud = &R.lanes[0];
    p.start = lane_start;
    s = optimize(&R, &p, fpm_study_optimizer(st), &res, err);
    release_lanes(&R);
    if (o->progress && o->progress_tty) fputc('\n', o->progress);
  }
  /* A failure of study.db ends the optimizer with a stop; its cause is
   * what the user must see, not the optimizer's "no valid evaluation". */
  if (R.rec_failed) s = fpm_error_set(err, R.rec_err.status, -1, 0, "%s", R.rec_err.msg);
  if (s == FPM_OK) s = write_results(&R, st, &res, out, err);
  outcome(&R, s, &res, out);
  runner_free(&R);
  free(dbpath);
  return s;
}

fpm_status fpm_study_resume_args_read(const char *outdir, fpm_study_resume_args *a, fpm_error *err)
{
  char *sets = NULL, *dbpath = fpm_path_printf("%s/study.db", outdir);
  memset(a, 0, sizeof *a);
  if (!dbpath) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  fpm_status s = fpm_recorder_read_meta(dbpath, "study_path", &a->study_path, err);
  if (s == FPM_OK) s = fpm_recorder_read_meta(dbpath, "sets", &sets, err);
  if (s == FPM_OK) s = fpm_recorder_read_meta(dbpath, "cwd", &a->cwd, err);
  if (s == FPM_OK && a->cwd && !a->cwd[0]) {
    free(a->cwd);
    a->cwd = NULL;
  }
  if (s != FPM_OK) {
    free(sets);
    free(dbpath);
    fpm_study_resume_args_free(a);
    return s;
  }
  cJSON *j = sets ? cJSON_Parse(sets) : NULL;
  free(sets);
  if (!a->study_path || !a->study_path[0] || !cJSON_IsArray(j)) {
    cJSON_Delete(j);
    fpm_study_resume_args_free(a);
    s = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                      "%s holds no study to resume (its meta rows study_path and sets are "
                      "missing or damaged)",
                      dbpath);
    free(dbpath);
    return s;
  }
  /* Every value read back is checked as a config is: a list of strings. */
  a->nsets = cJSON_GetArraySize(j);
  a->sets = calloc((size_t)a->nsets + 1, sizeof(char *));
  if (!a->sets) s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  for (int k = 0; s == FPM_OK && k < a->nsets; k++) {
    const char *v = cJSON_GetStringValue(cJSON_GetArrayItem(j, k));
    if (!v)
      s = fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                        "%s: meta row 'sets', item %d: expected a string (a --set option), "
                        "got another JSON value: the database is damaged",
                        dbpath, k + 1);
    else if (!(a->sets[k] = strdup(v)))
      s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  cJSON_Delete(j);
  free(dbpath);
  if (s != FPM_OK) fpm_study_resume_args_free(a);
  return s;
}

void fpm_study_resume_args_free(fpm_study_resume_args *a)
{
  for (int k = 0; a->sets && k < a->nsets; k++)
    free(a->sets[k]);
  free(a->sets);
  free(a->study_path);
  free(a->cwd);
  memset(a, 0, sizeof *a);
}
