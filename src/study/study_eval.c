/* study_eval.c — a study's design problem over its cases
 * (flexpm/study_eval.h).
 *
 * With f_s the objective of case s (evaluate.c) and S cases:
 *
 *   worst:  f = f_max + ln Σ_s exp(ρ (f_s − f_max)) / ρ,   w_s = exp(ρ (f_s − f_max)) / Σ
 *   mean:   f = Σ_s f_s / S,                                w_s = 1 / S
 *
 * and ∇f = Σ_s w_s ∇f_s, exact.  The KS aggregate lies in
 * [f_max, f_max + ln(S)/ρ] and is smooth where the worst case changes,
 * where the plain maximum has a kink.  The constraints are every case's,
 * stacked case after case; one that does not depend on the move
 * (fpm_design_eval_con_static) is kept for the first of the cases that
 * agree in what it depends on.
 */
#include "flexpm/study_eval.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One case's answers at the last evaluation. */
typedef struct {
  fpm_design_eval *ev;
  int m; /* its constraints */
  int status;
  double f, *grad, *c, *cjac;
  fpm_metric metrics[FPM_NMETRICS];
  double w;                 /* weight in the aggregate */
  char msg[FPM_ERRMSG_LEN]; /* why it failed */
} case_slot;

typedef struct {
  int s, j; /* case, its constraint */
  char name[96];
} row_def;

struct fpm_study_eval {
  int robust, ncases, n, m;
  const fpm_study *st;
  case_slot *cs;
  row_def *row;
  fpm_aggregate agg;
  double rho;
  fpm_metric metrics[FPM_NMETRICS]; /* aggregated */
  fpm_study_cases_fn runner;
  void *runner_ud;
  fpm_error err;
};

static fpm_status nomem(fpm_error *err)
{
  return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

/* ---- set-up ------------------------------------------------------------ */

static fpm_status add_case(fpm_study_eval *ev, int s, const fpm_params *base, const double *factor,
                           fpm_error *err)
{
  case_slot *c = &ev->cs[s];
  fpm_status st = fpm_design_eval_create(base, fpm_study_problem(ev->st), &c->ev, err);
  if (st != FPM_OK) {
    if (ev->robust)
      fpm_error_set(err, st, -1, 0, "case '%s': %.*s", fpm_study_case_at(ev->st, s)->name,
                    FPM_ERRMSG_LEN - 80, err->msg);
    return st;
  }
  fpm_design_eval_set_factors(c->ev, factor);
  c->m = fpm_design_eval_ncons(c->ev);
  c->grad = calloc((size_t)ev->n + 1, sizeof *c->grad);
  c->c = calloc((size_t)c->m + 1, sizeof *c->c);
  c->cjac = calloc((size_t)c->m * (size_t)ev->n + 1, sizeof *c->cjac);
  return c->grad && c->c && c->cjac ? FPM_OK : nomem(err);
}

/* 1 if cases s and t have the same link modes and design factors (the
 * rows of fpm_design_eval_con_static 2). */
static int same_design(const fpm_study_case *a, const fpm_study_case *b, int n)
{
  const fpm_params *p = &a->params, *q = &b->params;
  return p->link_length == q->link_length && p->modes == q->modes && p->gamma == q->gamma &&
    !memcmp(a->factor, b->factor, (size_t)n * sizeof *a->factor);
}

/* 1 if an earlier case has kept row j of case s (static level LEVEL). */
static int shared(const fpm_study_eval *ev, int s, int level)
{
  const fpm_study_case *c = fpm_study_case_at(ev->st, s);
  for (int t = 0; t < s; t++) {
    const fpm_study_case *d = fpm_study_case_at(ev->st, t);
    if (level == 1 ? !strcmp(d->group, c->group) : same_design(c, d, ev->n)) return 1;
  }
  return 0;
}

static fpm_status layout_rows(fpm_study_eval *ev, fpm_error *err)
{
  int total = 0;
  for (int s = 0; s < ev->ncases; s++)
    total += ev->cs[s].m;
  if (!(ev->row = calloc((size_t)total + 1, sizeof *ev->row))) return nomem(err);
  for (int s = 0; s < ev->ncases; s++) {
    int skip[3] = {0, ev->robust && shared(ev, s, 1), ev->robust && shared(ev, s, 2)};
    for (int j = 0; j < ev->cs[s].m; j++) {
      if (skip[fpm_design_eval_con_static(ev->cs[s].ev, j)]) continue;
      row_def *r = &ev->row[ev->m++];
      r->s = s;
      r->j = j;
      if (ev->robust)
        snprintf(r->name, sizeof r->name, "%s@%s", fpm_design_eval_con_name(ev->cs[s].ev, j),
                 fpm_study_case_at(ev->st, s)->name);
      else
        snprintf(r->name, sizeof r->name, "%s", fpm_design_eval_con_name(ev->cs[s].ev, j));
    }
  }
  if (ev->m > FPM_OPT_MAX_CONS)
    return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                         "the study has %d constraints over its %d cases: at most %d (fewer "
                         "scenarios or samples, or cases that share their home pose and "
                         "machine, which share their static constraints)",
                         ev->m, ev->ncases, FPM_OPT_MAX_CONS);
  return FPM_OK;
}

fpm_status fpm_study_eval_create(const fpm_study *st, fpm_study_eval **out, fpm_error *err)
{
  fpm_study_eval *ev = calloc(1, sizeof *ev);
  *out = NULL;
  if (!ev) return nomem(err);
  ev->st = st;
  ev->robust = fpm_study_ncases(st) > 0;
  ev->ncases = ev->robust ? fpm_study_ncases(st) : 1;
  ev->n = fpm_study_problem(st)->nvars;
  ev->agg = fpm_study_aggregate(st);
  ev->rho = fpm_study_ks_rho(st);
  fpm_status s = (ev->cs = calloc((size_t)ev->ncases, sizeof *ev->cs)) ? FPM_OK : nomem(err);
  for (int k = 0; s == FPM_OK && k < ev->ncases; k++) {
    const fpm_study_case *c = ev->robust ? fpm_study_case_at(st, k) : NULL;
    s = add_case(ev, k, c ? &c->params : fpm_config_params(fpm_study_system(st)),
                 c ? c->factor : NULL, err);
  }
  if (s == FPM_OK) s = layout_rows(ev, err);
  if (s != FPM_OK) {
    fpm_study_eval_free(ev);
    return s;
  }
  *out = ev;
  return FPM_OK;
}

void fpm_study_eval_free(fpm_study_eval *ev)
{
  if (!ev) return;
  for (int s = 0; ev->cs && s < ev->ncases; s++) {
    fpm_design_eval_free(ev->cs[s].ev);
    free(ev->cs[s].grad);
    free(ev->cs[s].c);
    free(ev->cs[s].cjac);
  }
  free(ev->cs);
  free(ev->row);
  free(ev);
}

void fpm_study_eval_problem(fpm_study_eval *ev, fpm_opt_problem *p)
{
  fpm_design_eval_problem(ev->cs[0].ev, p); /* variables, bounds, start, scales */
  p->m = ev->m;
  for (int j = 0; j < ev->m; j++) {
    fpm_opt_problem q;
    fpm_design_eval_problem(ev->cs[ev->row[j].s].ev, &q);
    p->c_scale[j] = q.c_scale[ev->row[j].j];
  }
  p->eval = fpm_study_evaluate;
  p->ud = ev;
}

void fpm_study_eval_set_sample_thread(fpm_study_eval *ev, int on)
{
  for (int s = 0; s < ev->ncases; s++)
    fpm_design_eval_set_sample_thread(ev->cs[s].ev, on);
}

/* ---- one evaluation ---------------------------------------------------- */

void fpm_study_eval_case(fpm_study_eval *ev, int s, const double *x, int want_grad)
{
  case_slot *c = &ev->cs[s];
  c->status = fpm_design_evaluate(x, &c->f, want_grad ? c->grad : NULL, c->c,
                                  want_grad ? c->cjac : NULL, c->ev);
  c->msg[0] = '\0';
  if (c->status == FPM_EVAL_OK)
    for (int id = 0; id < FPM_NMETRICS; id++)
      c->metrics[id] = *fpm_design_eval_metric(c->ev, id);
  else
    snprintf(c->msg, sizeof c->msg, "%s", fpm_design_eval_error(c->ev)->msg);
}

/* The weights of the aggregate; returns f. */
static double weights(fpm_study_eval *ev)
{
  int S = ev->ncases;
  if (S == 1) {
    ev->cs[0].w = 1.0;
    return ev->cs[0].f;
  }
  if (ev->agg == FPM_AGG_MEAN) {
    double f = 0.0;
    for (int s = 0; s < S; s++) {
      ev->cs[s].w = 1.0 / S;
      f += ev->cs[s].f / S;
    }
    return f;
  }
  double top = -INFINITY, sum = 0.0;
  for (int s = 0; s < S; s++)
    top = fmax(top, ev->cs[s].f);
  for (int s = 0; s < S; s++)
    sum += (ev->cs[s].w = exp(ev->rho * (ev->cs[s].f - top)));
  for (int s = 0; s < S; s++)
    ev->cs[s].w /= sum;
  return top + log(sum) / ev->rho;
}

/* The metrics weighted as the objective (defined where every case's is). */
static void aggregate_metrics(fpm_study_eval *ev)
{
  if (ev->ncases == 1) {
    memcpy(ev->metrics, ev->cs[0].metrics, sizeof ev->metrics);
    return;
  }
  for (int id = 0; id < FPM_NMETRICS; id++) {
    fpm_metric *M = &ev->metrics[id];
    memset(M, 0, sizeof *M);
    M->defined = M->differentiable = 1;
    M->exact_max = -INFINITY;
    for (int s = 0; s < ev->ncases; s++) {
      const fpm_metric *C = &ev->cs[s].metrics[id];
      double w = ev->cs[s].w;
      M->defined &= C->defined;
      M->differentiable &= C->differentiable;
      M->value += w * C->value;
      M->exact_max = fmax(M->exact_max, C->exact_max);
      for (int k = 0; k < ev->n; k++)
        M->grad[k] += w * C->grad[k];
      if (!C->defined && !M->note[0])
        snprintf(M->note, sizeof M->note, "case '%.60s': %.180s",
                 fpm_study_case_at(ev->st, s)->name, C->note);
    }
  }
}

int fpm_study_evaluate(const double *x, double *f, double *grad, double *c, double *cjac, void *ud)
{
  fpm_study_eval *ev = ud;
  const int n = ev->n, want = grad || cjac;
  fpm_error_clear(&ev->err);
  if (ev->runner)
    ev->runner(ev, x, want, ev->runner_ud);
  else
    for (int s = 0; s < ev->ncases; s++)
      fpm_study_eval_case(ev, s, x, want);
  for (int s = 0; s < ev->ncases; s++)
    if (ev->cs[s].status != FPM_EVAL_OK) {
      if (ev->robust)
        fpm_error_set(&ev->err, FPM_ERR_NUMERIC, -1, 0, "case '%s': %s",
                      fpm_study_case_at(ev->st, s)->name, ev->cs[s].msg);
      else
        fpm_error_set(&ev->err, FPM_ERR_NUMERIC, -1, 0, "%s", ev->cs[s].msg);
      return FPM_EVAL_FAILED;
    }
  *f = weights(ev);
  for (int k = 0; grad && k < n; k++) {
    grad[k] = 0.0;
    for (int s = 0; s < ev->ncases; s++)
      grad[k] += ev->cs[s].w * ev->cs[s].grad[k];
  }
  for (int j = 0; j < ev->m; j++) {
    const case_slot *cs = &ev->cs[ev->row[j].s];
    c[j] = cs->c[ev->row[j].j];
    if (cjac)
      memcpy(cjac + (size_t)j * n, cs->cjac + (size_t)ev->row[j].j * n, (size_t)n * sizeof *cjac);
  }
  aggregate_metrics(ev);
  return FPM_EVAL_OK;
}

const fpm_error *fpm_study_eval_error(const fpm_study_eval *ev)
{
  return &ev->err;
}

/* ---- rows, variables, metrics ------------------------------------------ */

const char *fpm_study_eval_con_name(const fpm_study_eval *ev, int j)
{
  return ev->row[j].name;
}

#define ROW(ev, j) (ev)->cs[(ev)->row[j].s].ev, (ev)->row[j].j

double fpm_study_eval_con_limit(const fpm_study_eval *ev, int j)
{
  return fpm_design_eval_con_limit(ROW(ev, j));
}
const char *fpm_study_eval_con_key(const fpm_study_eval *ev, int j)
{
  return fpm_design_eval_con_key(ROW(ev, j));
}
double fpm_study_eval_con_key_value(const fpm_study_eval *ev, int j)
{
  return fpm_design_eval_con_key_value(ROW(ev, j));
}
double fpm_study_eval_con_dkey(const fpm_study_eval *ev, int j)
{
  return fpm_design_eval_con_dkey(ROW(ev, j));
}
int fpm_study_eval_con_case(const fpm_study_eval *ev, int j)
{
  return ev->row[j].s;
}

int fpm_study_eval_con_eigenvalue(const fpm_study_eval *ev, int j, double *re, double *im)
{
  return fpm_design_eval_con_eigenvalue(ROW(ev, j), re, im);
}

int fpm_study_eval_nvars(const fpm_study_eval *ev)
{
  return ev->n;
}
int fpm_study_eval_var(const fpm_study_eval *ev, int k)
{
  return fpm_design_eval_var(ev->cs[0].ev, k);
}

void fpm_study_eval_params(const fpm_study_eval *ev, const double *x, fpm_params *p)
{
  *p = *fpm_config_params(fpm_study_system(ev->st));
  for (int k = 0; k < ev->n; k++)
    fpm_design_set(p, (fpm_design_id)fpm_study_eval_var(ev, k), x[k]);
}

const fpm_metric *fpm_study_eval_metric(const fpm_study_eval *ev, fpm_metric_id id)
{
  return &ev->metrics[id];
}

/* ---- the cases --------------------------------------------------------- */

int fpm_study_eval_ncases(const fpm_study_eval *ev)
{
  return ev->ncases;
}
int fpm_study_eval_robust(const fpm_study_eval *ev)
{
  return ev->robust;
}

const char *fpm_study_eval_case_name(const fpm_study_eval *ev, int s)
{
  return ev->robust ? fpm_study_case_at(ev->st, s)->name : fpm_study_name(ev->st);
}

double fpm_study_eval_case_f(const fpm_study_eval *ev, int s)
{
  return ev->cs[s].f;
}
int fpm_study_eval_case_status(const fpm_study_eval *ev, int s)
{
  return ev->cs[s].status;
}
double fpm_study_eval_case_weight(const fpm_study_eval *ev, int s)
{
  return ev->cs[s].w;
}

const fpm_metric *fpm_study_eval_case_metric(const fpm_study_eval *ev, int s, fpm_metric_id id)
{
  return &ev->cs[s].metrics[id];
}

double fpm_study_eval_worst(const fpm_study_eval *ev, int *which)
{
  int w = 0;
  for (int s = 1; s < ev->ncases; s++)
    if (ev->cs[s].f > ev->cs[w].f) w = s;
  if (which) *which = w;
  return ev->cs[w].f;
}

/* ---- the cases elsewhere ----------------------------------------------- */

void fpm_study_eval_set_runner(fpm_study_eval *ev, fpm_study_cases_fn fn, void *ud)
{
  ev->runner = fn;
  ev->runner_ud = ud;
}

/* f, status, grad (n), c (m), cjac (m n), then the case evaluator's state
 * (fpm_design_eval_state_pack). */
size_t fpm_study_eval_case_size(const fpm_study_eval *ev, int s)
{
  size_t n = (size_t)ev->n, m = (size_t)ev->cs[s].m;
  return 2 + n + m + m * n + fpm_design_eval_state_size(ev->cs[s].ev);
}

void fpm_study_eval_case_pack(const fpm_study_eval *ev, int s, double *b, char *msg, size_t msglen)
{
  const case_slot *c = &ev->cs[s];
  size_t n = (size_t)ev->n, m = (size_t)c->m;
  *b++ = c->f;
  *b++ = c->status;
  memcpy(b, c->grad, n * sizeof *b);
  memcpy(b += n, c->c, m * sizeof *b);
  memcpy(b += m, c->cjac, m * n * sizeof *b);
  fpm_design_eval_state_pack(c->ev, b + m * n);
  snprintf(msg, msglen, "%s", c->msg);
}

void fpm_study_eval_case_unpack(fpm_study_eval *ev, int s, const double *b, const char *msg)
{
  case_slot *c = &ev->cs[s];
  size_t n = (size_t)ev->n, m = (size_t)c->m;
  c->f = *b++;
  c->status = (int)*b++;
  memcpy(c->grad, b, n * sizeof *b);
  memcpy(c->c, b += n, m * sizeof *b);
  memcpy(c->cjac, b += m, m * n * sizeof *b);
  fpm_design_eval_state_unpack(c->ev, b + m * n);
  for (int id = 0; id < FPM_NMETRICS; id++)
    c->metrics[id] = *fpm_design_eval_metric(c->ev, id);
  snprintf(c->msg, sizeof c->msg, "%s", msg);
}
