/* samples.c — the output table: one row per output sample (the state,
 * inputs, energy, constraint residuals and link forces), the running
 * summary over the samples (peaks, energy balance, constraint residuals),
 * the settling bookkeeping (settling.h) and the KS peak aggregates
 * (peaks.h).
 *
 * The integrating thread captures what a sample needs from CVODES: the
 * state interpolated to the output time, the quadratures, the clamps'
 * pattern, the sampled controller's hold and, with sensitivities, the state
 * sensitivities (fpm_sample_in).  Everything after that is a function of
 * the capture alone, so it can run beside the integration: with
 * fpm_sim_set_sample_thread a second thread makes the rows, in order, from
 * a queue that also carries the roots of the settling band (fpm_samples_band:
 * the crossings, and with sensitivities the error extrema and the settling
 * entry's gradient, fpm_sens_on_root), so that the bookkeeping sees the
 * events and samples in the order of t, as on one thread.  The worker has
 * its own references and primal workspace (fpm_rhs_ctx, with the design
 * directions of the tangents), so a row and its gradient terms are the
 * same bits on either thread, and the integration is the same bits with
 * or without the worker (the workspace is a cache of exact values).  A row
 * sink (fpm_sim_set_row_sink: the result file being written) is fed on
 * the thread that makes the rows.
 *
 * A sample that fails (a slider off its rail, a non-finite value) ends
 * the run.  On the worker the integration stops at its next output time;
 * the failure reported is the first in t, whichever thread met it.
 */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/clock.h"
#include "flexpm/cpus.h"
#include "sensitivity.h"
#include "sim_struct.h"

/* What a sample or a band crossing needs from the integrating thread. */
typedef struct {
  int band;   /* 1: a crossing of the settling band (dir), 0: a sample */
  int dir[6]; /* the band roots' directions (and the error extrema's, with sensitivities) */
  double t;
  double y[FPM_NY_MAX];
  int held; /* the sampled controller's hold, when it has one */
  double hold[3];
  fpm_clamps lock;
  double work, rail_work; /* the quadratures of the input and rail work */
  double *yS;             /* with sensitivities: theirs at t (fpm_sens_get), ns · ny */
} fpm_sample_in;

/* The queue between the integrating thread and the worker: a ring of
 * captures with one writer and one reader.  The worker sleeps when it has
 * caught up and is woken only when a batch is waiting, or at the end: on
 * this VM a wake-up costs the integrating thread several microseconds, more
 * than a row.  head and tail are sequentially consistent, so that either
 * the writer sees the worker asleep or the worker sees the new head. */
#define QUEUE_LEN 128
#define QUEUE_BATCH 64
struct fpm_sample_thread {
  pthread_t thread;
  pthread_mutex_t mu; /* guards the sleeps and wake-ups only */
  pthread_cond_t ready, room;
  fpm_sample_in slot[QUEUE_LEN];
  atomic_long head, tail; /* captures pushed, consumed: head − tail ≤ QUEUE_LEN */
  atomic_int sleeping, full, closing, failed;
  double t_end;  /* the last END_SAMPLES output times start here */
  fpm_status st; /* the worker's first failure, with err */
  fpm_error err;
  fpm_rhs_ctx ctx; /* the worker's references and primal workspace */
  double *yS;      /* the slots' sensitivities, QUEUE_LEN · ns · ny */
  int yS_len;      /* ns · ny of yS */
};

static const char *const fixed_cols[] = {
  "t",     "xp",    "yp", "phi", "ex", "ey", "ephi", "rho1", "rho2", "rho3", "beta1",
  "beta2", "beta3", "w1", "w2",  "w3", "F1", "F2",   "F3",   "V1",   "V2",   "V3"};
#define NFIXED ((int)(sizeof fixed_cols / sizeof fixed_cols[0]))
/* After the η columns: energy T + V, input work, constraint residuals, and
 * the axial force of each link at C_i (tension positive). */
static const char *const tail_cols[] = {"energy", "work", "res_pos", "res_vel", "N1", "N2", "N3"};
#define NTAIL 7

fpm_status fpm_samples_columns(fpm_sim *s, fpm_error *err)
{
  const int r = s->m->r;
  /* The servo as built adds the command the current loop tracks (clamped,
   * or held by the sampled controller) and the work of the rail forces. */
  const int extended = fpm_model_servo_extended(s->m), rail = fpm_model_has_rail_forces(s->m);
  s->ncols = NFIXED + 3 * r + NTAIL + 3 * extended + rail;
  s->colnames = calloc((size_t)s->ncols, sizeof(char *));
  if (!s->colnames) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  int c = 0;
  for (int k = 0; k < NFIXED; k++)
    s->colnames[c++] = strdup(fixed_cols[k]);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < r; j++) {
      char buf[16];
      snprintf(buf, sizeof buf, "eta%d_%d", i + 1, j + 1);
      s->colnames[c++] = strdup(buf);
    }
  for (int k = 0; k < NTAIL; k++)
    s->colnames[c++] = strdup(tail_cols[k]);
  for (int i = 0; i < 3 * extended; i++) {
    char buf[16];
    snprintf(buf, sizeof buf, "Fcmd%d", i + 1);
    s->colnames[c++] = strdup(buf);
  }
  if (rail) s->colnames[c++] = strdup("rail_work");
  for (int k = 0; k < s->ncols; k++)
    if (!s->colnames[k]) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  return FPM_OK;
}

static double *new_row(fpm_sim *s)
{
  if (s->nrows == s->cap) {
    int cap = s->cap ? 2 * s->cap : 1024;
    double *p = realloc(s->rows, sizeof(double) * (size_t)cap * (size_t)s->ncols);
    if (!p) return NULL;
    s->rows = p;
    s->cap = cap;
  }
  return s->rows + (size_t)s->nrows++ * (size_t)s->ncols;
}

/* The full state (with the output's β) and the inputs of a sample. */
static fpm_status sample_state(fpm_sim *s, fpm_rhs_ctx *ctx, double t, const double *y, double *q,
                               double *qd, fpm_inputs *u, fpm_error *err)
{
  const fpm_model *m = s->m;
  fpm_status st = s->ops->full_state(m, y, q, qd, FPM_WITH_ANGLES, err);
  if (st == FPM_OK) st = fpm_reference_at(m, t, &ctx->ref, err);
  if (st == FPM_OK)
    fpm_servo_eval_clamped(m, ctx->ref.rho, ctx->ref.rhod, q, qd, y + ctx->nmech, ctx->hold,
                           ctx->lock, u, NULL);
  if (st != FPM_OK) err->t = t;
  return st;
}

/* The largest position and velocity constraint residuals, |g| and |G q̇|. */
static void constraint_residuals(const fpm_model *m, const double *q, const double *qd,
                                 double *gmax, double *gvmax)
{
  const int n = m->n;
  double g[6], gv[6], G[6 * FPM_NQ_MAX];
  fpm_model_constraints(m, q, g);
  fpm_model_constraint_jacobian(m, q, G);
  for (int k = 0; k < 6; k++) {
    gv[k] = 0.0;
    for (int c = 0; c < n; c++)
      gv[k] += G[k * n + c] * qd[c];
  }
  *gmax = *gvmax = 0.0;
  for (int k = 0; k < 6; k++) {
    *gmax = fmax(*gmax, fabs(g[k]));
    *gvmax = fmax(*gvmax, fabs(gv[k]));
  }
}

/* The row's columns from t to the modal coordinates (recorder.c's order);
 * e the tracking error, w the tip deflections.  Returns the columns. */
static int motion_columns(const fpm_model *m, double t, const double *q, const fpm_inputs *u,
                          double *row, double e[3], double w[3])
{
  const int r = m->r, n = m->n;
  int c = 0;
  fpm_tracking_error(m, t, q + 6, NULL, e, NULL);
  row[c++] = t;
  for (int k = 0; k < 3; k++)
    row[c++] = q[6 + k];
  for (int k = 0; k < 3; k++)
    row[c++] = e[k];
  for (int i = 0; i < 3; i++)
    row[c++] = q[FPM_Q_RHO(i)];
  for (int i = 0; i < 3; i++)
    row[c++] = q[FPM_Q_BETA(i)];
  for (int i = 0; i < 3; i++) {
    w[i] = 0.0;
    for (int j = 0; j < r; j++)
      w[i] += q[FPM_Q_ETA(r, i, j)];
  }
  for (int i = 0; i < 3; i++)
    row[c++] = w[i];
  for (int i = 0; i < 3; i++)
    row[c++] = u->F[i];
  for (int i = 0; i < 3; i++)
    row[c++] = u->V[i];
  for (int k = 9; k < n; k++)
    row[c++] = q[k];
  return c;
}

/* The sample's part of the running summary, and the rail check. */
static fpm_status summarize(fpm_sim *s, double t, const double *q, const fpm_inputs *u,
                            const double w[3], double energy, const fpm_sample_in *in, double gmax,
                            double gvmax, fpm_error *err)
{
  const fpm_model *m = s->m;
  fpm_summary *S = &s->sum;
  if (s->nrows == 1) S->energy_initial = energy;
  S->max_energy_balance =
    fmax(S->max_energy_balance, fabs(energy - S->energy_initial - in->work - in->rail_work));
  S->max_constraint_pos = fmax(S->max_constraint_pos, gmax);
  S->max_constraint_vel = fmax(S->max_constraint_vel, gvmax);
  for (int i = 0; i < 3; i++) {
    S->max_abs_w = fmax(S->max_abs_w, fabs(w[i]));
    S->max_abs_F = fmax(S->max_abs_F, fabs(u->F[i]));
    S->max_abs_V = fmax(S->max_abs_V, fabs(u->V[i]));
    S->voltage_saturated |= u->saturated[i];
    S->force_saturated |= u->force_saturated[i];
    if (!(q[FPM_Q_RHO(i)] >= 0.0 && q[FPM_Q_RHO(i)] <= m->p.rail_stroke))
      return fpm_error_set(err, FPM_ERR_STROKE, t, i + 1,
                           "chain %d: slider left its rail at t = %.9g s "
                           "(rho = %.6g m outside [0, %g] m); if the motion grows, check "
                           "the closed loop with `flexpm modes`",
                           i + 1, t, q[FPM_Q_RHO(i)], m->p.rail_stroke);
  }
  return FPM_OK;
}

/* One sample's row and its part of the running summary, from what the
 * integrating thread captured (in), with ctx's references and primal
 * workspace: the run's own ctx on the integrating thread, the worker's on
 * the second. */
static fpm_status sample_row(fpm_sim *s, fpm_rhs_ctx *ctx, const fpm_sample_in *in, fpm_error *err)
{
  const fpm_model *m = s->m;
  const double t = in->t, *y = in->y;
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX], e[3], w[3], gmax, gvmax, lam[6], P[3];
  fpm_inputs u;
  fpm_status st = sample_state(s, ctx, t, y, q, qd, &u, err);
  if (st != FPM_OK) return st;
  double *row = new_row(s);
  if (!row) return fpm_error_set(err, FPM_ERR_NOMEM, t, 0, "out of memory storing the trajectory");
  int c = motion_columns(m, t, q, &u, row, e, w);
  constraint_residuals(m, q, qd, &gmax, &gvmax);
  double energy = fpm_model_kinetic_energy(m, q, qd) + fpm_model_strain_energy(m, q);
  row[c++] = energy;
  row[c++] = in->work;
  row[c++] = gmax;
  row[c++] = gvmax;
  if ((st = s->ops->constraint_forces(ctx, t, y, lam, err)) != FPM_OK) {
    err->t = t;
    return st;
  }
  for (int i = 0; i < 3; i++) {
    /* λ_i is the force of the platform on the link tip: along b_i it is the
     * link's axial force (tension > 0); P_i = −λ_i·b_i is its compression. */
    double N = lam[2 * i] * cos(q[FPM_Q_BETA(i)]) + lam[2 * i + 1] * sin(q[FPM_Q_BETA(i)]);
    row[c++] = N;
    P[i] = -N;
  }
  if (fpm_model_servo_extended(m))
    for (int i = 0; i < 3; i++)
      row[c++] = u.F_bar[i];
  if (s->nquad > FPM_QUAD_RAIL) row[c++] = in->rail_work;
  if ((st = summarize(s, t, q, &u, w, energy, in, gmax, gvmax, err))) return st;
  for (int k = 0; k < c; k++)
    if (!isfinite(row[k]))
      return fpm_error_set(err, FPM_ERR_NUMERIC, t, 0,
                           "non-finite value in column %s at t = %.9g s", s->colnames[k], t);
  if (s->sink) s->sink(s->sink_ctx, row, c);
  fpm_settling_check(&s->settle, t, e[0], e[1], m->R * e[2]);
  if (!s->sens) {
    fpm_peaks_add(&s->peaks, m, q, &u, NULL);
    fpm_peaks_add_compression(&s->peaks, P, NULL);
    return FPM_OK;
  }
  return fpm_sens_on_sample(s, ctx, t, y, in->yS, q, qd, &u, lam, err);
}

static void capture(fpm_sim *s, double t, const double *y, fpm_sample_in *in)
{
  in->band = 0;
  in->t = t;
  memcpy(in->y, y, sizeof(double) * (size_t)s->ny);
  if (s->sens) fpm_sens_get(s, t, in->yS);
  in->held = s->ctx.hold != NULL;
  if (in->held) memcpy(in->hold, s->ctx.hold, sizeof in->hold);
  in->lock = s->lock;
  in->work = in->rail_work = 0.0;
  if (t > 0.0) { /* before the first step CVODES has no quadrature to give */
    sunrealtype tq;
    CVodeGetQuad(s->cv, &tq, s->yq);
    in->work = NV_Ith_S(s->yq, FPM_QUAD_WORK);
    if (s->nquad > FPM_QUAD_RAIL) in->rail_work = NV_Ith_S(s->yq, FPM_QUAD_RAIL);
  }
}

/* A root of the band's functions at t: its directions (3, or 6 with
 * sensitivities) and, for the settling entry's gradient, y and yS. */
static void capture_band(fpm_sim *s, double t, const int *dir, fpm_sample_in *in)
{
  in->band = 1;
  in->t = t;
  memcpy(in->dir, dir, sizeof(int) * (size_t)s->root_clamp);
  if (s->sens) {
    memcpy(in->y, N_VGetArrayPointer(s->y), sizeof(double) * (size_t)s->ny);
    fpm_sens_get(s, t, in->yS);
  }
}

/* A capture made into the table and the bookkeeping, with ctx: the run's
 * own on the integrating thread, the worker's on the second. */
static fpm_status consume(fpm_sim *s, fpm_rhs_ctx *ctx, const fpm_sample_in *in, fpm_error *err)
{
  if (!in->band) return sample_row(s, ctx, in, err);
  fpm_settling_event(&s->settle, in->t, in->dir);
  if (s->sens) fpm_sens_on_root(s, in->t, in->y, in->yS, in->dir);
  return FPM_OK;
}

/* ---- the worker -------------------------------------------------------- */

/* At the end of a run the integrating thread waits for the worker.  The
 * worker makes a row in about 9 us (the sample and its CSV text), the
 * integration one in about 13, so a worker woken for a batch of 64 is
 * still 0 to 64 rows behind at the end: 0.2 to 0.55 ms of waiting,
 * measured.  Over the last END_SAMPLES output times (t_end on) a sleeping
 * worker is woken at once and then spins (pause) rather than sleeps, for
 * at most SPIN_S at a time, and is one row behind at the end. */
#define END_SAMPLES 160
#define SPIN_S 2e-3
static int spin_for(fpm_sample_thread *w, long k)
{
  const double t0 = fpm_clock_monotonic();
  for (int n = 1; k == atomic_load(&w->head) && !atomic_load(&w->closing); n++) {
    if (n % 64 == 0 && fpm_clock_monotonic() - t0 > SPIN_S) return 0;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  return 1;
}

static void *worker(void *arg)
{
  fpm_sim *s = arg;
  fpm_sample_thread *w = s->thr;
  int ending = 0; /* past t_end */
  for (long k = 0;; k++) {
    if (k == atomic_load(&w->head) && !(ending && spin_for(w, k))) {
      pthread_mutex_lock(&w->mu);
      atomic_store(&w->sleeping, 1);
      while (k == atomic_load(&w->head) && !atomic_load(&w->closing))
        pthread_cond_wait(&w->ready, &w->mu);
      atomic_store(&w->sleeping, 0);
      pthread_mutex_unlock(&w->mu);
    }
    if (k == atomic_load(&w->head)) break; /* closing, and nothing left */
    const fpm_sample_in *in = &w->slot[k % QUEUE_LEN];
    ending |= in->t >= w->t_end;
    /* the worker's primal (the constraint forces) reads the capture's hold
     * and clamps' pattern */
    w->ctx.hold = in->held ? in->hold : NULL;
    w->ctx.lock = &in->lock;
    if (w->st == FPM_OK && (w->st = consume(s, &w->ctx, in, &w->err)) != FPM_OK)
      atomic_store(&w->failed, 1);
    atomic_store(&w->tail, k + 1);
    if (atomic_load(&w->full)) {
      pthread_mutex_lock(&w->mu);
      pthread_cond_signal(&w->room);
      pthread_mutex_unlock(&w->mu);
    }
  }
  return NULL;
}

/* The next free slot, waiting for room; published by push. */
static fpm_sample_in *next_slot(fpm_sample_thread *w)
{
  long k = atomic_load_explicit(&w->head, memory_order_relaxed); /* written here only */
  if (k - atomic_load(&w->tail) == QUEUE_LEN) {
    pthread_mutex_lock(&w->mu);
    atomic_store(&w->full, 1);
    while (k - atomic_load(&w->tail) == QUEUE_LEN)
      pthread_cond_wait(&w->room, &w->mu);
    atomic_store(&w->full, 0);
    pthread_mutex_unlock(&w->mu);
  }
  return &w->slot[k % QUEUE_LEN]; /* the worker reads no slot at or past head */
}

static void wake(fpm_sample_thread *w)
{
  pthread_mutex_lock(&w->mu);
  pthread_cond_signal(&w->ready);
  pthread_mutex_unlock(&w->mu);
}

static void push(fpm_sample_thread *w, double t)
{
  long k = atomic_load_explicit(&w->head, memory_order_relaxed) + 1;
  atomic_store(&w->head, k);
  if (atomic_load(&w->sleeping) && (k - atomic_load(&w->tail) >= QUEUE_BATCH || t >= w->t_end))
    wake(w);
}

/* ---- the run's side ---------------------------------------------------- */

void fpm_sim_set_sample_thread(fpm_sim *s, int on)
{
  s->sample_thread = on != 0;
}

void fpm_sim_set_row_sink(fpm_sim *s, fpm_row_sink sink, void *ctx)
{
  s->sink = sink;
  s->sink_ctx = ctx;
}

/* The sensitivities' storage of the captures: one for the integrating
 * thread's own, QUEUE_LEN for the worker's slots. */
static fpm_status sens_storage(fpm_sim *s, fpm_sample_thread *w, fpm_error *err)
{
  const int len = fpm_sim_sens_nparams(s) * s->ny;
  if (len > s->yS_len) {
    double *p = realloc(s->yS_own, sizeof(double) * (size_t)len);
    if (!p) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    s->yS_own = p;
    s->yS_len = len;
  }
  if (w && len > w->yS_len) {
    double *p = realloc(w->yS, sizeof(double) * (size_t)len * QUEUE_LEN);
    if (!p) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    w->yS = p;
    w->yS_len = len;
  }
  for (int k = 0; w && k < QUEUE_LEN; k++)
    w->slot[k].yS = w->yS ? w->yS + (size_t)k * (size_t)w->yS_len : NULL;
  return FPM_OK;
}

fpm_status fpm_samples_begin(fpm_sim *s, fpm_error *err)
{
  fpm_status st = sens_storage(s, NULL, err);
  if (st != FPM_OK || !s->sample_thread || fpm_cpus_available() < 2) return st;
  fpm_sample_thread *w = s->thr;
  if (!w) {
    if (!(w = calloc(1, sizeof *w)))
      return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    if ((st = fpm_rhs_ctx_init(&w->ctx, s->m, s->ops, err)) != FPM_OK) {
      free(w);
      return st;
    }
    w->ctx.sim = s;
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->ready, NULL);
    pthread_cond_init(&w->room, NULL);
    s->thr = w;
  }
  atomic_store(&w->head, 0);
  atomic_store(&w->tail, 0);
  atomic_store(&w->sleeping, 0);
  atomic_store(&w->full, 0);
  atomic_store(&w->closing, 0);
  atomic_store(&w->failed, 0);
  w->t_end = s->m->p.horizon - END_SAMPLES * s->m->p.output_dt;
  w->st = FPM_OK;
  fpm_error_clear(&w->err);
  w->ctx.work_at.valid = 0;
  w->ctx.ref.valid = 0;
  if ((st = sens_storage(s, w, err)) != FPM_OK) return st;
  if (pthread_create(&w->thread, NULL, worker, s) != 0) {
    s->thr_running = 0; /* the samples stay on this thread */
    return FPM_OK;
  }
  s->thr_running = 1;
  return FPM_OK;
}

fpm_status fpm_samples_record(fpm_sim *s, double t, const double *y, fpm_error *err)
{
  if (!s->thr_running) {
    fpm_sample_in in;
    in.yS = s->yS_own;
    capture(s, t, y, &in);
    return consume(s, &s->ctx, &in, err);
  }
  fpm_sample_in *in = next_slot(s->thr);
  capture(s, t, y, in);
  push(s->thr, t);
  /* a failed sample ends the run: the worker's status and message */
  return atomic_load(&s->thr->failed) ? fpm_samples_end(s, FPM_OK, err) : FPM_OK;
}

void fpm_samples_band(fpm_sim *s, double t, const int *dir)
{
  if (!s->thr_running) {
    fpm_sample_in in;
    in.yS = s->yS_own;
    capture_band(s, t, dir, &in);
    fpm_error unused; /* a band root cannot fail */
    consume(s, &s->ctx, &in, &unused);
    return;
  }
  fpm_sample_in *in = next_slot(s->thr);
  capture_band(s, t, dir, in);
  push(s->thr, t);
}

fpm_status fpm_samples_end(fpm_sim *s, fpm_status st, fpm_error *err)
{
  if (!s->thr_running) return st;
  fpm_sample_thread *w = s->thr;
  atomic_store(&w->closing, 1);
  wake(w);
  pthread_join(w->thread, NULL);
  s->thr_running = 0;
  if (w->st == FPM_OK) return st;
  /* Everything the integration did was captured before its own failure,
   * so the worker's is the earlier one. */
  *err = w->err;
  return w->st;
}

void fpm_samples_free(fpm_sim *s)
{
  free(s->yS_own);
  s->yS_own = NULL;
  fpm_sample_thread *w = s->thr;
  if (!w) return;
  pthread_mutex_destroy(&w->mu);
  pthread_cond_destroy(&w->ready);
  pthread_cond_destroy(&w->room);
  fpm_rhs_ctx_free(&w->ctx);
  free(w->yS);
  free(w);
  s->thr = NULL;
}
