/* sweep_run.c — evaluate a sweep (flexpm/sweep.h): every point simulated
 * (and its study re-optimized, with the optimum simulated again), each
 * point recorded in sweep.db as it finishes, then sweep.csv and
 * sweep.json written atomically.
 *
 * The rows of sweep.csv and the whole of sweep.json depend only on the
 * sweep, never on timing or on how the points were shared out, so a run on
 * several MPI ranks writes the same bytes as a serial one (wall times and
 * dates go to sweep.db only).
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "flexpm/clock.h"
#include "flexpm/cpus.h"
#include "flexpm/csv.h"
#include "flexpm/design.h"
#include "flexpm/files.h"
#include "flexpm/recorder.h"
#include "flexpm/results.h"
#include "flexpm/run.h"
#include "flexpm/sim.h"
#include "fpm_version.h"
#include "flexpm/json.h"
#include "flexpm/yaml_read.h"
#include "sweep_impl.h"
#include "sweep_point.h"

/* ---- the columns ------------------------------------------------------------ */

/* Metric columns: the metrics with Eq. (34) margins up to the largest r of
 * any point, then the closed-loop damping and the step count. */
static int metric_columns(const fpm_sweep *sw, const char *prefix, const char **names, char *buf,
                          size_t *used, size_t size)
{
  int n = 0;
  for (int id = 0; id < FPM_NMETRICS; id++) {
    if (id >= FPM_M_EQ34_MARGIN + sw->max_modes) break;
    int w = snprintf(buf + *used, size - *used, "%s%s", prefix, fpm_metric_name((fpm_metric_id)id));
    names[n++] = buf + *used;
    *used += (size_t)w + 1;
  }
  static const char *const extra[] = {"min_damping_ratio", "closed_loop_stable", "steps"};
  for (int i = 0; i < 3; i++) {
    int w = snprintf(buf + *used, size - *used, "%s%s", prefix, extra[i]);
    names[n++] = buf + *used;
    *used += (size_t)w + 1;
  }
  return n;
}

static void sweep_columns(const fpm_sweep *sw, const fpm_problem_def *pb, fpm_sweep_columns_t *c)
{
  size_t used = 0;
  c->nplain = metric_columns(sw, "", c->name, c->buf, &used, sizeof c->buf);
  c->n = c->nplain;
  c->nvars = 0;
  if (!pb) return;
  static const char *const head[] = {"objective", "feasible", "evaluations"};
  for (int i = 0; i < 3; i++)
    c->name[c->n++] = head[i];
  c->nvars = pb->nvars;
  for (int k = 0; k < pb->nvars; k++) {
    int w = snprintf(c->buf + used, sizeof c->buf - used, "opt.%s",
                     fpm_design_info_of((fpm_design_id)pb->var[k].design)->name);
    c->name[c->n++] = c->buf + used;
    used += (size_t)w + 1;
  }
  c->n += metric_columns(sw, "opt.", c->name + c->n, c->buf, &used, sizeof c->buf);
}

/* ---- one point ---------------------------------------------------------------- */

/* Simulate the config CFG and fill the metric columns at V. */
static fpm_status simulate_into(const fpm_sweep *sw, const fpm_config *cfg, double *v,
                                fpm_error *err)
{
  fpm_model *m = NULL;
  fpm_sim *s = NULL;
  fpm_modes lk, cl;
  fpm_status st = fpm_model_create(fpm_config_params(cfg), &m, err);
  if (st == FPM_OK) st = fpm_sim_create(m, &s, err);
  if (st == FPM_OK) fpm_sim_set_sample_thread(s, 1); /* where a second CPU is free */
  if (st == FPM_OK) st = fpm_sim_run(s, err);
  if (st == FPM_OK) st = fpm_linearize_modes(m, &lk, &cl, err);
  if (st == FPM_OK) {
    int n = 0;
    for (int id = 0; id < FPM_M_EQ34_MARGIN + sw->max_modes && id < FPM_NMETRICS; id++) {
      const fpm_metric *M = fpm_sim_get_metric(s, (fpm_metric_id)id);
      v[n++] = M->defined ? M->value : NAN;
    }
    double zmin = NAN;
    for (int k = 0; k < cl.nmodes; k++)
      zmin = k == 0 || cl.damping_ratio[k] < zmin ? cl.damping_ratio[k] : zmin;
    v[n++] = zmin;
    v[n++] = cl.stable;
    v[n++] = (double)fpm_sim_get_stats(s)->steps;
  }
  fpm_sim_free(s);
  fpm_model_free(m);
  return st;
}

/* Where point K's study goes, below the sweep's folder. */
static void point_dir(int k, char buf[32])
{
  snprintf(buf, 32, "points/%04d", k + 1);
}

/* The --set that puts the sweep's system under its study (caller frees). */
static char *system_set(const fpm_sweep *sw)
{
  return fpm_path_printf("study.system=%s", sw->system_path);
}

/* Re-optimize the sweep's study at point K into DIR/points/NNNN and fill
 * the optimization columns from the optimum simulated again. */
static fpm_status reoptimize(const fpm_sweep *sw, int k, const char *outdir, const double *x0,
                             const fpm_sweep_columns_t *c, const fpm_sweep_hooks *h,
                             fpm_sweep_row *row, fpm_error *err)
{
  int ns = 0;
  char pdir[32], *sysset = NULL, *dir = NULL, *design = NULL;
  const char **sets = fpm_sweep_study_sets(sw, k, &ns, &sysset);
  point_dir(k, pdir);
  if (sets && sysset) dir = fpm_path_printf("%s/%s", outdir, pdir);
  if (dir) design = fpm_path_printf("%s/design.yaml", dir);
  if (!design) {
    free(sets);
    free(sysset);
    free(dir);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  fpm_study *st = NULL;
  fpm_study_outcome out;
  fpm_status s = fpm_study_load(sw->study_path, sets, ns, &st, err);
  if (s == FPM_OK) {
    fpm_study_run_opts o = {.outdir = dir,
                            .study_path = sw->study_path,
                            .sets = sets,
                            .nsets = ns,
                            .x0 = x0,
                            .ranks = 1,
                            .tick = h ? h->tick : NULL,
                            .tick_ud = h ? h->ud : NULL};
    s = fpm_study_run(st, &o, &out, err);
  }
  double *v = row->v + c->nplain;
  if (s == FPM_OK) {
    v[0] = out.f_best;
    v[1] = out.feasible;
    v[2] = out.evaluations;
    snprintf(row->solver, sizeof row->solver, "%s", out.solver_status);
    fpm_config *cfg;
    s = fpm_config_load(design, NULL, 0, &cfg, err);
    if (s == FPM_OK) {
      const fpm_problem_def *pb = fpm_study_problem(st);
      for (int i = 0; i < pb->nvars; i++)
        v[3 + i] = row->x[i] =
          fpm_design_get(fpm_config_params(cfg), (fpm_design_id)pb->var[i].design);
      s = simulate_into(sw, cfg, v + 3 + pb->nvars, err);
      fpm_config_free(cfg);
    }
  }
  fpm_study_free(st);
  free(sets);
  free(sysset);
  free(dir);
  free(design);
  return s;
}

/* Evaluate point k (re-optimizing into OUTDIR/points/NNNN, starting from
 * x0 when not NULL) into *out, which is written only at the end; a failure
 * is recorded in the row, not returned. */
static void eval_point(const fpm_sweep *sw, int k, const char *outdir, const double *x0,
                       const fpm_sweep_columns_t *c, const fpm_sweep_hooks *h, fpm_sweep_row *out)
{
  /* Filled here and copied at the end: a checkpoint taken from a tick
   * meanwhile sees the row as not done. */
  fpm_sweep_row row;
  fpm_config *cfg = NULL;
  fpm_error e;
  double t0 = fpm_clock_monotonic();
  memset(&row, 0, sizeof row);
  row.k = k;
  for (int i = 0; i < c->n; i++)
    row.v[i] = NAN;
  fpm_status s = fpm_sweep_point_config(sw, k, &cfg, &e);
  if (s == FPM_OK) s = simulate_into(sw, cfg, row.v, &e);
  fpm_config_free(cfg);
  if (s == FPM_OK && sw->study_path) s = reoptimize(sw, k, outdir, x0, c, h, &row, &e);
  row.failed = s != FPM_OK;
  if (row.failed) snprintf(row.msg, sizeof row.msg, "%s", e.msg);
  row.wall_s = fpm_clock_monotonic() - t0;
  row.done = 1;
  *out = row;
}

/* ---- the outputs ----------------------------------------------------------------- */

static void put_number(FILE *f, double x)
{
  char b[40];
  if (isfinite(x)) fputs(fpm_num_text(x, b, sizeof b), f);
}

static void write_csv(FILE *f, const fpm_sweep *sw, const fpm_sweep_columns_t *c,
                      const fpm_sweep_row *rows, int n)
{
  fputs("point", f);
  for (int a = 0; a < sw->naxes; a++) {
    fputc(',', f);
    fpm_csv_put_field(f, sw->ax[a].name);
  }
  fputs(",status", f);
  for (int i = 0; i < c->n; i++)
    fprintf(f, ",%s", c->name[i]);
  fputs(c->nplain < c->n ? ",solver,message\n" : ",message\n", f);
  for (int r = 0; r < n; r++) {
    const fpm_sweep_row *row = &rows[r];
    if (!row->done) continue;
    fprintf(f, "%d", row->k + 1);
    for (int a = 0; a < sw->naxes; a++) {
      fputc(',', f);
      fpm_csv_put_field(f, sw->pt[row->k].label[a]);
    }
    fputs(row->failed ? ",failed" : ",ok", f);
    for (int i = 0; i < c->n; i++) {
      fputc(',', f);
      put_number(f, row->v[i]);
    }
    if (c->nplain < c->n) {
      fputc(',', f);
      fpm_csv_put_field(f, row->solver);
    }
    fputc(',', f);
    fpm_csv_put_field(f, row->msg);
    fputc('\n', f);
  }
}

/* Every point as its labels and the --set list that makes its config from
 * the system config (and, re-optimized, the folder of its study): enough
 * for a report to simulate any point again. */
static cJSON *points_json(const fpm_sweep *sw)
{
  cJSON *pts = cJSON_CreateArray();
  char dir[64];
  for (int k = 0; k < sw->npoints; k++) {
    cJSON *p = cJSON_CreateObject(), *labels = cJSON_AddArrayToObject(p, "labels");
    cJSON *sets = cJSON_AddArrayToObject(p, "sets");
    const char *const *ps;
    int np = fpm_sweep_point_sets(sw, k, &ps);
    cJSON_AddNumberToObject(p, "point", k + 1);
    for (int a = 0; a < sw->naxes; a++)
      cJSON_AddItemToArray(labels, cJSON_CreateString(fpm_sweep_point_label(sw, k, a)));
    for (int i = 0; i < np; i++)
      cJSON_AddItemToArray(sets, cJSON_CreateString(ps[i]));
    if (sw->study_path) {
      point_dir(k, dir);
      cJSON_AddStringToObject(p, "dir", dir); /* relative to the sweep's folder */
    }
    cJSON_AddItemToArray(pts, p);
  }
  return pts;
}

/* How the re-optimizations start (sweep_units.c), in words, for sweep.json. */
static void start_text(const fpm_sweep *sw, const fpm_sweep_plan *p, char *buf, size_t size)
{
  const fpm_sweep_axis *ax = &sw->ax[sw->naxes - 1];
  if (!sw->warm_start)
    snprintf(buf, size, "every point from the study's own start (warm_start: none)");
  else if (sw->lhs)
    snprintf(buf, size,
             "every point from the study's own start (the samples of a Latin "
             "hypercube are not neighbours)");
  else if (!p->chained)
    snprintf(buf, size,
             "every point from the study's own start (the last axis, %s, is "
             "categorical)",
             ax->name);
  else
    snprintf(buf, size,
             "along %s, cut into %d segment%s: the first point of each from the "
             "study's own start, every other from the previous point's optimum%s",
             ax->name, p->segments, p->segments > 1 ? "s" : "",
             ax->rigid ? "; the rigid case from the study's own start" : "");
}

static cJSON *sweep_json(const fpm_sweep_ctx *x, const fpm_sweep_outcome *out)
{
  const fpm_sweep *sw = x->sw;
  const fpm_sweep_columns_t *c = &x->c;
  cJSON *j = cJSON_CreateObject();
  cJSON_AddStringToObject(j, "flexpm_version", FPM_VERSION);
  cJSON_AddStringToObject(j, "sweep", sw->name);
  cJSON_AddStringToObject(j, "system", sw->system_path);
  cJSON_AddStringToObject(j, "design", sw->lhs ? "latin_hypercube" : "full_factorial");
  if (sw->lhs) {
    cJSON_AddNumberToObject(j, "samples", (double)sw->samples);
    cJSON_AddNumberToObject(j, "seed", (double)sw->seed);
  }
  if (sw->study_path) {
    char start[512];
    start_text(sw, &x->plan, start, sizeof start);
    cJSON_AddStringToObject(j, "reoptimize", sw->study_path);
    cJSON_AddBoolToObject(j, "warm_start", sw->warm_start);
    if (x->plan.chained) {
      cJSON_AddStringToObject(j, "chained_axis", sw->ax[sw->naxes - 1].name);
      cJSON_AddNumberToObject(j, "segments", x->plan.segments);
    } else {
      cJSON_AddNullToObject(j, "chained_axis");
    }
    cJSON_AddStringToObject(j, "start", start);
  }
  cJSON *axes = cJSON_AddArrayToObject(j, "axes");
  for (int a = 0; a < sw->naxes; a++) {
    cJSON *ax = cJSON_CreateObject();
    cJSON_AddStringToObject(ax, "name", sw->ax[a].name);
    cJSON_AddStringToObject(ax, "key", sw->ax[a].key);
    cJSON_AddItemToArray(axes, ax);
  }
  cJSON *st = cJSON_AddObjectToObject(j, "status");
  cJSON_AddNumberToObject(st, "points", sw->npoints);
  cJSON_AddNumberToObject(st, "evaluated", out->points);
  cJSON_AddNumberToObject(st, "failed", out->failed);
  cJSON_AddBoolToObject(st, "interrupted", out->interrupted);
  cJSON *cols = cJSON_AddArrayToObject(j, "metric_columns");
  for (int i = 0; i < c->n; i++)
    cJSON_AddItemToArray(cols, cJSON_CreateString(c->name[i]));
  cJSON_AddItemToObject(j, "points", points_json(sw));
  cJSON_AddStringToObject(j, "source", sw->source);
  return j;
}

static fpm_status write_outputs(const fpm_sweep_ctx *x, const fpm_sweep_outcome *out,
                                fpm_error *err)
{
  const char *dir = x->o->outdir;
  fpm_atomic_file *af[2] = {NULL, NULL};
  FILE *f[2];
  fpm_status s = fpm_atomic_open_in(dir, "sweep.csv", &af[0], &f[0], err);
  if (s == FPM_OK) s = fpm_atomic_open_in(dir, "sweep.json", &af[1], &f[1], err);
  if (s != FPM_OK) {
    if (af[0]) fpm_atomic_abort(af[0]);
    return s;
  }
  write_csv(f[0], x->sw, &x->c, x->rows, x->sw->npoints);
  cJSON *j = sweep_json(x, out);
  fpm_sweep_spec_json(&x->sw->spec, &x->c, x->rows, x->sw->npoints, j);
  char *text = fpm_json_print(j, 1);
  cJSON_Delete(j);
  if (text) {
    fputs(text, f[1]);
    fputc('\n', f[1]);
    cJSON_free(text);
  }
  if (!text) {
    fpm_atomic_abort(af[0]);
    fpm_atomic_abort(af[1]);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory writing sweep.json");
  }
  return fpm_atomic_commit_all(af, 2, err);
}

/* ---- recording -------------------------------------------------------------------- */

static fpm_status record_row(const fpm_sweep_ctx *x, const fpm_sweep_row *row, fpm_error *err)
{
  const fpm_sweep *sw = x->sw;
  const fpm_sweep_columns_t *c = &x->c;
  double v[FPM_SWEEP_MAX_AXES];
  for (int a = 0; a < sw->naxes; a++)
    v[a] = sw->pt[row->k].value[a];
  /* f: the objective of a re-optimized point, else the settling time. */
  double f = c->nplain < c->n ? row->v[c->nplain] : row->v[FPM_M_SETTLING_TIME];
  fpm_case cs = {row->k + 1,
                 sw->naxes,
                 c->n,
                 v,
                 f,
                 row->v,
                 NULL,
                 NULL,
                 0.0,
                 row->wall_s,
                 row->failed ? FPM_EVAL_FAILED : FPM_EVAL_OK,
                 row->failed ? row->msg : NULL,
                 NULL};
  return fpm_recorder_store(x->rec, &cs, err);
}

static fpm_status set_meta_num(fpm_recorder *rec, const char *key, double v, fpm_error *err)
{
  char b[40];
  return fpm_recorder_set_meta(rec, key, fpm_num_text(v, b, sizeof b), err);
}

static fpm_status record_meta(const fpm_sweep_ctx *x, fpm_error *err)
{
  const fpm_sweep *sw = x->sw;
  char when[32];
  fpm_clock_utc(time(NULL), FPM_CLOCK_ISO, when, sizeof when);
  cJSON *cols = cJSON_CreateArray();
  for (int i = 0; i < x->c.n; i++)
    cJSON_AddItemToArray(cols, cJSON_CreateString(x->c.name[i]));
  char *ctext = cJSON_PrintUnformatted(cols);
  cJSON_Delete(cols);
  fpm_recorder *rec = x->rec;
  fpm_status s = fpm_recorder_set_meta(rec, "flexpm_version", FPM_VERSION, err);
  if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "kind", "sweep", err);
  if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "sweep", sw->name, err);
  if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "source", sw->source, err);
  if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "columns", ctext ? ctext : "[]", err);
  if (s == FPM_OK) s = fpm_recorder_set_meta(rec, "start_time", when, err);
  if (s == FPM_OK) s = set_meta_num(rec, "ranks", x->o->ranks, err);
  if (s == FPM_OK) s = set_meta_num(rec, "units", x->plan.nunits, err);
  /* The segments a serial re-run needs (--set sweep.segments=K) to give
   * these bytes again. */
  if (s == FPM_OK && x->plan.chained) s = set_meta_num(rec, "segments", x->plan.segments, err);
  if (s == FPM_OK && x->o->startup_s > 0)
    s = set_meta_num(rec, "mpi_startup_s", x->o->startup_s, err);
  /* The CPUs rank 0 may use: with 2 or more its simulations make their
   * output samples on a second one (a rank bound to a core has 1). */
  if (s == FPM_OK) s = set_meta_num(rec, "rank_cpus", fpm_cpus_available(), err);
  free(ctext);
  return s;
}

/* ---- the run ------------------------------------------------------------------------ */

/* The parallel efficiency of a run on `ranks` ranks (or, with threads
 * inside the ranks, that many threads in all) that took wall_s and would
 * take serial_s on one (fpm_sweep_finish: wall_s without rank 0's waits
 * for the others, with the points' time on rank 0's main thread replaced
 * by their time on all ranks and threads): serial_s over ranks × wall_s.
 * A serial run gives 1. */
static double run_efficiency(double serial_s, double wall_s, int ranks)
{
  if (!(wall_s > 0) || ranks < 1) return NAN;
  return serial_s / (ranks * wall_s);
}

/* The work so far projected to the whole sweep, against what more ranks
 * save: a sweep whose work W gains less than the start-up S from R ranks
 * (W (1 − 1/R) < S) is too small for them. */
static void small_note(const fpm_sweep_ctx *x, char *buf, size_t size)
{
  const fpm_sweep_run_opts *o = x->o;
  int done = x->out->points;
  buf[0] = 0;
  if (o->ranks <= 1 || done == 0) return;
  double work = x->all_s / done * x->sw->npoints;
  if (work * (1.0 - 1.0 / o->ranks) < o->startup_s)
    snprintf(buf, size,
             " | too small to gain from %d ranks: about %.1f s of work, %.2f s of "
             "MPI start-up",
             o->ranks, work, o->startup_s);
}

static void progress(const fpm_sweep_ctx *x)
{
  const fpm_sweep_run_opts *o = x->o;
  if (!o->progress) return;
  int done = x->out->points, n = x->sw->npoints;
  char note[160];
  double el = fpm_clock_monotonic() - x->t0, left = done ? el / done * (n - done) : NAN;
  small_note(x, note, sizeof note);
  fprintf(o->progress,
          "%sflexpm sweep %s: point %d/%d (%d failed) | %.1f s | about %.0f s left%s%s",
          o->progress_tty ? "\r" : "", x->sw->name, done, n, x->out->failed, el, left, note,
          o->progress_tty ? "   " : "\n");
  fflush(o->progress);
}

/* The columns of the sweep (loading its study, if any, for the names of the
 * variables). */
static fpm_status layout(const fpm_sweep *sw, fpm_sweep_columns_t *c, fpm_error *err)
{
  const fpm_problem_def *pb = NULL;
  fpm_study *st = NULL;
  if (sw->study_path) {
    /* The study at the sweep's system names the variables' columns. */
    char *sysset = system_set(sw);
    const char **sets = malloc((size_t)(1 + sw->nstudy_sets) * sizeof *sets);
    if (!sets || !sysset) {
      free(sets);
      free(sysset);
      return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    }
    sets[0] = sysset;
    memcpy(sets + 1, sw->study_sets, (size_t)sw->nstudy_sets * sizeof *sets);
    fpm_status s = fpm_study_load(sw->study_path, sets, 1 + sw->nstudy_sets, &st, err);
    free(sets);
    free(sysset);
    if (s) return s;
    pb = fpm_study_problem(st);
  }
  sweep_columns(sw, pb, c);
  fpm_study_free(st);
  return FPM_OK;
}

static fpm_status open_db(fpm_sweep_ctx *x, fpm_error *err)
{
  const char *outdir = x->o->outdir;
  char *dbpath = NULL;
  fpm_status s = fpm_results_mkdir(outdir, err);
  if (s == FPM_OK && !(dbpath = fpm_path_printf("%s/sweep.db", outdir)))
    s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  struct stat sb;
  if (s == FPM_OK && stat(dbpath, &sb) == 0 && sb.st_size > 0)
    s = fpm_error_set(err, FPM_ERR_IO, -1, 0,
                      "'%s' holds a sweep already (its sweep.db exists): a sweep is not "
                      "continued; run it into another -o, or remove that directory to run it "
                      "again",
                      outdir);
  if (s == FPM_OK) s = fpm_recorder_open(dbpath, 0, x->sw->naxes, x->c.n, &x->rec, err);
  if (s == FPM_OK) s = record_meta(x, err);
  free(dbpath);
  return s;
}

fpm_status fpm_sweep_ctx_open(fpm_sweep_ctx *x, const fpm_sweep *sw, const fpm_sweep_run_opts *o,
                              fpm_sweep_outcome *out, int rank0, fpm_error *err)
{
  memset(x, 0, sizeof *x);
  memset(out, 0, sizeof *out);
  x->sw = sw;
  x->o = o;
  x->out = out;
  x->err = err;
  x->t0 = fpm_clock_monotonic();
  x->ck.last = x->t0;
  fpm_sweep_costs_init(&x->costs);
  fpm_status s = fpm_sweep_plan_make(sw, o->ranks, &x->plan, err);
  if (s == FPM_OK) s = layout(sw, &x->c, err);
  if (s == FPM_OK && !(x->rows = calloc((size_t)sw->npoints, sizeof *x->rows)))
    s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (s == FPM_OK && rank0) s = open_db(x, err);
  out->units = x->plan.nunits;
  out->segments = x->plan.segments;
  out->segments_given = x->plan.segments_given;
  return s;
}

void fpm_sweep_ctx_close(fpm_sweep_ctx *x)
{
  fpm_recorder_close(x->rec);
  free(x->rows);
  fpm_sweep_plan_free(&x->plan);
  x->rec = NULL;
  x->rows = NULL;
}

static void checkpoint(fpm_sweep_ctx *x)
{
  double now = fpm_clock_monotonic();
  if (x->out->points >= x->sw->npoints || now - x->ck.last < fmax(0.5, 10.0 * x->ck.cost)) return;
  fpm_sweep_outcome part = *x->out;
  fpm_error e; /* best effort: the final write reports what fails */
  part.interrupted = 1;
  write_outputs(x, &part, &e);
  x->ck.last = fpm_clock_monotonic();
  x->ck.cost = x->ck.last - now;
}

void fpm_sweep_take_row(fpm_sweep_ctx *x, const fpm_sweep_row *row, int own)
{
  x->rows[row->k] = *row;
  x->out->points++;
  x->out->failed += row->failed;
  x->all_s += row->wall_s;
  if (own) x->own_s += row->wall_s;
  fpm_sweep_costs_add(&x->costs, x->sw, &x->plan, row);
  if (x->st == FPM_OK) x->st = record_row(x, row, x->err);
  if (x->st == FPM_OK) checkpoint(x);
  progress(x);
}

fpm_status fpm_sweep_finish(fpm_sweep_ctx *x)
{
  const fpm_sweep_run_opts *o = x->o;
  fpm_sweep_outcome *out = x->out;
  char when[32], note[160];
  fpm_error e2; /* best effort: sweep.csv and sweep.json are what counts */
  if (o->progress && o->progress_tty) fputc('\n', o->progress);
  out->interrupted = out->points < x->sw->npoints;
  out->wall_s = fpm_clock_monotonic() - x->t0;
  out->serial_s = out->wall_s - x->idle_s - x->own_s + x->all_s;
  out->efficiency =
    run_efficiency(out->serial_s, out->wall_s, x->workers > 0 ? x->workers : o->ranks);
  small_note(x, note, sizeof note);
  out->too_small = note[0] != 0;
  fpm_clock_utc(time(NULL), FPM_CLOCK_ISO, when, sizeof when);
  fpm_recorder_set_meta(x->rec, out->interrupted ? "interrupt_time" : "end_time", when, &e2);
  set_meta_num(x->rec, "wall_s", out->wall_s, &e2);
  set_meta_num(x->rec, "serial_estimate_s", out->serial_s, &e2);
  set_meta_num(x->rec, "rank0_wait_s", x->idle_s, &e2);
  if (isfinite(out->efficiency)) set_meta_num(x->rec, "parallel_efficiency", out->efficiency, &e2);
  out->threads = x->threads > 1 ? x->threads : 1;
  set_meta_num(x->rec, "threads", out->threads, &e2);
  return write_outputs(x, out, x->err);
}

int fpm_sweep_eval_unit(const fpm_sweep *sw, const fpm_sweep_plan *p, int u, const char *outdir,
                        const fpm_sweep_columns_t *c, fpm_sweep_row *rows, const fpm_sweep_hooks *h,
                        volatile sig_atomic_t *stop)
{
  int first = p->unit[u].first, count = p->unit[u].count, n = 0;
  for (int k = first; k < first + count; k++, n++) {
    if (stop && *stop) break;
    if (h && h->before) h->before(k, k == first + count - 1, h->ud);
    /* Warm start: the previous point's optimum, when it has one. */
    const double *x0 = k > first && !rows[k - 1].failed ? rows[k - 1].x : NULL;
    eval_point(sw, k, outdir, x0, c, h, &rows[k]);
    if (h && h->after) h->after(&rows[k], h->ud);
  }
  return n;
}

static void after_point(fpm_sweep_row *row, void *ud)
{
  fpm_sweep_take_row(ud, row, 1);
}

fpm_status fpm_sweep_run(const fpm_sweep *sw, const fpm_sweep_run_opts *o, fpm_sweep_outcome *out,
                         fpm_error *err)
{
#if FPM_HAVE_MPI
  if (o->ranks > 1) return fpm_sweep_run_mpi(sw, o, out, err);
#endif
  if (o->ranks > 1)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "flexpm was built without MPI (meson -Dmpi)");
  fpm_sweep_ctx x;
  fpm_status s = fpm_sweep_ctx_open(&x, sw, o, out, 1, err);
  fpm_sweep_hooks h = {NULL, after_point, NULL, &x};
  int threads = s == FPM_OK ? fpm_sweep_threads_wanted(&x) : 1;
  if (threads > 1) fpm_sweep_run_threads(&x, threads);
  for (int u = 0; threads <= 1 && s == FPM_OK && x.st == FPM_OK && u < x.plan.nunits; u++)
    fpm_sweep_eval_unit(sw, &x.plan, u, o->outdir, &x.c, x.rows, &h, o->interrupt);
  if (s == FPM_OK) s = x.st;
  if (s == FPM_OK) s = fpm_sweep_finish(&x);
  fpm_sweep_ctx_close(&x);
  return s;
}
