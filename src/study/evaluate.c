/* evaluate.c — one design evaluation: variables → parameters → simulation
 * with forward sensitivities and the home-pose linearization → objective
 * and constraints c_j ≤ 0 with their gradients (flexpm/design.h).
 *
 * The constraints, in this order, each present when the problem asks:
 *   eq34_mode_j       −g_j(a1, a2)                        (Eq. 34 margin ≥ 0)
 *   patch_length_min  L_min − (a2 − a1),  patch_length_max  (a2 − a1) − L_max
 *   voltage, force    KS peak − limit
 *   stress            KS peak stress − yield / safety factor
 *   buckling          KS peak compression − π² EI / (l² · safety factor)
 *   moving_mass       mass − limit
 *   stability_eig_k   (Re λ_k + ζ_min |λ_k|) / |λ_k(x0)| for every eigenvalue
 *                     of the closed loop: ζ_k ≥ ζ_min for a complex pair, and
 *                     smooth where a pair turns into two real poles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/design.h"
#include "flexpm/metrics.h"
#include "flexpm/kernel.h"

static void design_params(const fpm_design_eval *ev, const double *x, fpm_params *p);

enum {
  C_EQ34,
  C_PATCH_MIN,
  C_PATCH_MAX,
  C_VOLTAGE,
  C_FORCE,
  C_STRESS,
  C_BUCKLING,
  C_MASS,
  C_STABILITY
};

typedef struct {
  int kind, index; /* index: the mode (eq34) or eigenvalue (stability) */
  char name[40];
  double limit, scale;
} con_def;

struct fpm_design_eval {
  fpm_params base;
  fpm_problem_def pb;
  int n, m;
  int ids[FPM_OPT_MAX_VARS];
  double x0[FPM_OPT_MAX_VARS];
  double factor[FPM_OPT_MAX_VARS]; /* a scatter of the variables: p_k = factor_k x_k */
  con_def con[FPM_OPT_MAX_CONS];
  double eig_ref[FPM_OPT_MAX_CONS]; /* |λ_k| at the start */
  fpm_metric metrics[FPM_NMETRICS];
  double dkey[FPM_OPT_MAX_CONS]; /* ∂c_j/∂(its problem key) at the last evaluation */
  double eig_re[FPM_LIN_EIG_MAX], eig_im[FPM_LIN_EIG_MAX]; /* of the last evaluation */
  int samples_here; /* 1: the samples on the evaluating thread (cases_threads.c) */
  fpm_error err;
};

/* The problem-file key that sets each kind's limit (problem_set.c reaches
 * it with --set problem.KEY): what a price is the price of. */
static const char *const con_keys[] = {
  [C_EQ34] = NULL, /* a fixed condition, no limit to move */
  [C_PATCH_MIN] = "constraints.patch_length.min",
  [C_PATCH_MAX] = "constraints.patch_length.max",
  [C_VOLTAGE] = "constraints.voltage_max",
  [C_FORCE] = "constraints.force_max",
  [C_STRESS] = "constraints.stress.yield",
  [C_BUCKLING] = "constraints.buckling_safety_factor",
  [C_MASS] = "constraints.moving_mass_max",
  [C_STABILITY] = "constraints.stability_margin",
};

static void add_con(fpm_design_eval *ev, int kind, int index, const char *name, double limit,
                    double scale)
{
  con_def *c = &ev->con[ev->m++];
  c->kind = kind;
  c->index = index;
  snprintf(c->name, sizeof c->name, "%s", name);
  c->limit = limit;
  c->scale = scale > 0.0 ? scale : 1.0;
}

static double euler_load(const fpm_params *p)
{
  /* Pinned–pinned column: P_cr = π² EI / l². */
  double EI = p->youngs_modulus * p->width * pow(p->thickness, 3) / 12.0;
  return FPM_PI * FPM_PI * EI / (p->link_length * p->link_length);
}

/* Eigenvalue magnitudes at the start, for the stability constraints. */
static fpm_status start_eigenvalues(fpm_design_eval *ev, int *neig, fpm_error *err)
{
  fpm_params p;
  fpm_model *m = NULL;
  fpm_stability *st = malloc(sizeof *st);
  design_params(ev, ev->x0, &p);
  fpm_status s =
    st ? fpm_model_create(&p, &m, err) : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (s == FPM_OK) s = fpm_stability_margins(m, NULL, 0, st, err);
  if (s == FPM_OK) {
    *neig = st->neig;
    for (int k = 0; k < st->neig; k++)
      ev->eig_ref[k] = fmax(hypot(st->eig_re[k], st->eig_im[k]), 1.0);
  }
  fpm_model_free(m);
  free(st);
  return s;
}

static fpm_status layout(fpm_design_eval *ev, fpm_error *err)
{
  const fpm_problem_def *pb = &ev->pb;
  char name[40];
  fpm_params p0;
  design_params(ev, ev->x0, &p0);
  for (int k = 0; k < pb->neq34; k++) {
    fpm_model *m;
    fpm_metric g;
    fpm_status st = fpm_model_create(&p0, &m, err);
    if (st != FPM_OK) return st;
    fpm_metric_eq34(m, pb->eq34_modes[k], NULL, 0, &g);
    fpm_model_free(m);
    snprintf(name, sizeof name, "eq34_mode_%d", pb->eq34_modes[k]);
    add_con(ev, C_EQ34, pb->eq34_modes[k], name, 0.0, fmax(fabs(g.value), 1.0));
  }
  if (pb->has_patch_length) {
    add_con(ev, C_PATCH_MIN, 0, "patch_length_min", pb->patch_min, 0.01);
    add_con(ev, C_PATCH_MAX, 0, "patch_length_max", pb->patch_max, 0.01);
  }
  if (pb->has_voltage) add_con(ev, C_VOLTAGE, 0, "voltage", pb->voltage_max, pb->voltage_max);
  if (pb->has_force) add_con(ev, C_FORCE, 0, "force", pb->force_max, pb->force_max);
  if (pb->has_stress)
    add_con(ev, C_STRESS, 0, "stress", pb->yield_strength / pb->stress_safety,
            pb->yield_strength / pb->stress_safety);
  if (pb->has_buckling)
    add_con(ev, C_BUCKLING, 0, "buckling", pb->buckling_safety,
            euler_load(&p0) / pb->buckling_safety);
  if (pb->has_mass) add_con(ev, C_MASS, 0, "moving_mass", pb->mass_max, pb->mass_max);
  if (pb->has_stability) {
    int neig = 0;
    fpm_status st = start_eigenvalues(ev, &neig, err);
    if (st != FPM_OK) return st;
    if (ev->m + neig > FPM_OPT_MAX_CONS)
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "too many constraints (%d)", ev->m + neig);
    for (int k = 0; k < neig; k++) {
      snprintf(name, sizeof name, "stability_eig_%d", k + 1);
      add_con(ev, C_STABILITY, k, name, pb->damping_min, 0.01);
    }
  }
  return FPM_OK;
}

fpm_status fpm_design_eval_create(const fpm_params *base, const fpm_problem_def *pb,
                                  fpm_design_eval **out, fpm_error *err)
{
  *out = NULL;
  if (pb->nvars < 1 || pb->nvars > FPM_OPT_MAX_VARS)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "a problem needs 1 to %d variables",
                         FPM_OPT_MAX_VARS);
  fpm_design_eval *ev = calloc(1, sizeof *ev);
  if (!ev) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  ev->base = *base;
  ev->pb = *pb;
  ev->n = pb->nvars;
  for (int k = 0; k < ev->n; k++) {
    ev->factor[k] = 1.0;
    ev->ids[k] = pb->var[k].design;
    ev->x0[k] =
      pb->var[k].has_initial ? pb->var[k].initial : fpm_design_get(base, (fpm_design_id)ev->ids[k]);
  }
  fpm_status st = layout(ev, err);
  if (st != FPM_OK) {
    free(ev);
    return st;
  }
  *out = ev;
  return FPM_OK;
}

void fpm_design_eval_free(fpm_design_eval *ev)
{
  free(ev);
}

int fpm_design_eval_ncons(const fpm_design_eval *ev)
{
  return ev->m;
}
const char *fpm_design_eval_con_name(const fpm_design_eval *ev, int j)
{
  return ev->con[j].name;
}
double fpm_design_eval_con_limit(const fpm_design_eval *ev, int j)
{
  return ev->con[j].limit;
}
const fpm_error *fpm_design_eval_error(const fpm_design_eval *ev)
{
  return &ev->err;
}

int fpm_design_eval_var(const fpm_design_eval *ev, int k)
{
  return ev->ids[k];
}

int fpm_design_eval_con_eigenvalue(const fpm_design_eval *ev, int j, double *re, double *im)
{
  if (ev->con[j].kind != C_STABILITY) return 0;
  *re = ev->eig_re[ev->con[j].index];
  *im = ev->eig_im[ev->con[j].index];
  return 1;
}

const fpm_metric *fpm_design_eval_metric(const fpm_design_eval *ev, fpm_metric_id id)
{
  return &ev->metrics[id];
}

/* The parameters of design x (base with the variables set, times their
 * factors). */
static void design_params(const fpm_design_eval *ev, const double *x, fpm_params *p)
{
  *p = ev->base;
  for (int k = 0; k < ev->n; k++)
    fpm_design_set(p, (fpm_design_id)ev->ids[k], ev->factor[k] * x[k]);
}

void fpm_design_eval_set_factors(fpm_design_eval *ev, const double *factor)
{
  for (int k = 0; k < ev->n; k++)
    ev->factor[k] = factor ? factor[k] : 1.0;
}

int fpm_design_eval_con_static(const fpm_design_eval *ev, int j)
{
  switch (ev->con[j].kind) {
  case C_EQ34:
  case C_PATCH_MIN:
  case C_PATCH_MAX: return 2;
  case C_MASS:
  case C_STABILITY: return 1;
  default: return 0;
  }
}

/* The gradients so far are with respect to the parameters p_k = factor_k x_k:
 * with respect to x_k they carry factor_k (the chain rule, column by column). */
static void scale_columns(fpm_design_eval *ev, double *grad, double *cjac)
{
  for (int k = 0; k < ev->n; k++) {
    double s = ev->factor[k];
    if (s == 1.0) continue;
    if (grad) grad[k] *= s;
    for (int j = 0; cjac && j < ev->m; j++)
      cjac[j * ev->n + k] *= s;
    for (int id = 0; id < FPM_NMETRICS; id++)
      ev->metrics[id].grad[k] *= s;
  }
}

void fpm_design_eval_problem(fpm_design_eval *ev, fpm_opt_problem *p)
{
  memset(p, 0, sizeof *p);
  p->n = ev->n;
  p->m = ev->m;
  for (int k = 0; k < ev->n; k++) {
    const fpm_study_var *v = &ev->pb.var[k];
    p->lb[k] = v->lower;
    p->ub[k] = v->upper;
    p->x0[k] = ev->x0[k];
    p->x_scale[k] = v->scale > 0.0 ? v->scale : fmax(fabs(ev->x0[k]), 0.1 * (v->upper - v->lower));
  }
  p->f_scale = 1.0; /* every objective term is already divided by its scale */
  for (int j = 0; j < ev->m; j++)
    p->c_scale[j] = ev->con[j].scale;
  p->eval = fpm_design_evaluate;
  p->ud = ev;
}

/* ---- one evaluation ---------------------------------------------------- */

static void objective(const fpm_design_eval *ev, const fpm_params *p, double *f, double *grad)
{
  *f = 0.0;
  if (grad) memset(grad, 0, sizeof(double) * (size_t)ev->n);
  for (int t = 0; t < ev->pb.nterms; t++) {
    const fpm_objective_term *term = &ev->pb.term[t];
    const fpm_metric *M = &ev->metrics[term->metric];
    double w = term->weight / term->scale;
    /* A settling time that never came is the horizon, with no slope. */
    *f += w * (M->defined ? M->value : p->horizon);
    if (grad && M->defined)
      for (int k = 0; k < ev->n; k++)
        grad[k] += w * M->grad[k];
  }
}

/* c_j and its gradient row for the metric-based constraints. */
static void metric_con(const fpm_design_eval *ev, const fpm_metric *M, double limit, double *c,
                       double *row)
{
  *c = M->value - limit;
  if (row)
    for (int k = 0; k < ev->n; k++)
      row[k] = M->grad[k];
}

static void constraints(fpm_design_eval *ev, const fpm_model *m, const double *x,
                        const fpm_stability *st, double *c, double *cjac)
{
  const fpm_params *p = fpm_model_params(m);
  const int n = ev->n;
  for (int j = 0; j < ev->m; j++) {
    const con_def *cd = &ev->con[j];
    double *row = cjac ? cjac + j * n : NULL;
    if (row) memset(row, 0, sizeof(double) * (size_t)n);
    ev->dkey[j] = -1.0; /* value − limit, unless the case says otherwise */
    switch (cd->kind) {
    case C_EQ34: {
      const fpm_metric *g = &ev->metrics[FPM_M_EQ34_MARGIN + cd->index - 1];
      ev->dkey[j] = 0.0;
      c[j] = -g->value;
      for (int k = 0; row && k < n; k++)
        row[k] = -g->grad[k];
      break;
    }
    case C_PATCH_MIN:
    case C_PATCH_MAX: {
      double sgn = cd->kind == C_PATCH_MIN ? -1.0 : 1.0, len = p->a2 - p->a1;
      c[j] = sgn * (len - cd->limit);
      ev->dkey[j] = -sgn;
      for (int k = 0; row && k < n; k++)
        row[k] = ev->ids[k] == FPM_DP_A2 ? sgn : ev->ids[k] == FPM_DP_A1 ? -sgn : 0.0;
      break;
    }
    case C_VOLTAGE: metric_con(ev, &ev->metrics[FPM_M_PEAK_VOLTAGE], cd->limit, &c[j], row); break;
    case C_FORCE: metric_con(ev, &ev->metrics[FPM_M_PEAK_FORCE], cd->limit, &c[j], row); break;
    case C_STRESS: /* limit = yield / safety factor; the key is the yield */
      metric_con(ev, &ev->metrics[FPM_M_PEAK_STRESS], cd->limit, &c[j], row);
      ev->dkey[j] = -1.0 / ev->pb.stress_safety;
      break;
    case C_MASS: metric_con(ev, &ev->metrics[FPM_M_MOVING_MASS], cd->limit, &c[j], row); break;
    case C_BUCKLING: {
      /* limit holds the safety factor; P_cr moves with EI. */
      double pcr = euler_load(p) / cd->limit;
      metric_con(ev, &ev->metrics[FPM_M_PEAK_COMPRESSION], pcr, &c[j], row);
      ev->dkey[j] = pcr / cd->limit; /* ∂(−P_cr/SF)/∂SF */
      for (int k = 0; row && k < n; k++) {
        fpm_model_dot md;
        fpm_design_model_dot(m, (fpm_design_id)ev->ids[k], &md);
        row[k] -= pcr * md.EI_rel;
      }
      break;
    }
    case C_STABILITY: {
      int e = cd->index;
      double re = st->eig_re[e], im = st->eig_im[e], mag = hypot(re, im);
      double ref = ev->eig_ref[e], zmin = cd->limit;
      c[j] = (re + zmin * mag) / ref;
      ev->dkey[j] = mag / ref;
      for (int k = 0; row && k < n; k++) {
        double dre = st->deig_re[e][k], dim = st->deig_im[e][k];
        double dmag = mag > 0.0 ? (re * dre + im * dim) / mag : 0.0;
        row[k] = (dre + zmin * dmag) / ref;
      }
      break;
    }
    }
  }
  (void)x;
}

int fpm_design_evaluate(const double *x, double *f, double *grad, double *c, double *cjac, void *ud)
{
  fpm_design_eval *ev = ud;
  fpm_params p;
  fpm_model *m = NULL;
  fpm_sim *s = NULL;
  fpm_stability *st = malloc(sizeof *st);
  fpm_error_clear(&ev->err);
  design_params(ev, x, &p);
  fpm_status rc = st ? fpm_model_create(&p, &m, &ev->err)
                     : fpm_error_set(&ev->err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (rc == FPM_OK) rc = fpm_sim_create(m, &s, &ev->err);
  /* The samples on a second CPU where the process may use one (not a rank
   * that mpirun bound to a core, nor a case on one of the threads that
   * share a robust study's cases); the same bits either way. */
  if (rc == FPM_OK) fpm_sim_set_sample_thread(s, !ev->samples_here);
  /* Sensitivities only when a gradient is asked for (derivative-free
   * optimizers and finite differences need the values alone). */
  int np = grad || cjac ? ev->n : 0;
  if (rc == FPM_OK && np) rc = fpm_sim_set_sensitivities(s, ev->ids, np, &ev->err);
  if (rc == FPM_OK) rc = fpm_sim_run(s, &ev->err);
  if (rc == FPM_OK && ev->pb.has_stability)
    rc = fpm_stability_margins(m, ev->ids, np, st, &ev->err);
  if (rc == FPM_OK && ev->pb.has_stability) {
    memcpy(ev->eig_re, st->eig_re, sizeof ev->eig_re);
    memcpy(ev->eig_im, st->eig_im, sizeof ev->eig_im);
  }
  if (rc == FPM_OK) {
    for (int id = 0; id < FPM_NMETRICS; id++)
      ev->metrics[id] = *fpm_sim_get_metric(s, id);
    objective(ev, &p, f, grad);
    constraints(ev, m, x, st, c, cjac);
    if (np) scale_columns(ev, grad, cjac);
  }
  fpm_sim_free(s);
  fpm_model_free(m);
  free(st);
  return rc == FPM_OK ? FPM_EVAL_OK : FPM_EVAL_FAILED;
}

void fpm_design_eval_set_sample_thread(fpm_design_eval *ev, int on)
{
  ev->samples_here = !on;
}

const char *fpm_design_eval_con_key(const fpm_design_eval *ev, int j)
{
  return con_keys[ev->con[j].kind];
}

double fpm_design_eval_con_dkey(const fpm_design_eval *ev, int j)
{
  return ev->dkey[j];
}

double fpm_design_eval_con_key_value(const fpm_design_eval *ev, int j)
{
  const fpm_problem_def *pb = &ev->pb;
  switch (ev->con[j].kind) {
  case C_STRESS: return pb->yield_strength;
  case C_BUCKLING: return pb->buckling_safety;
  default: return ev->con[j].limit; /* the limit is the key's value */
  }
}

/* ---- the state of the last evaluation, moved between processes ---------- */

size_t fpm_design_eval_state_size(const fpm_design_eval *ev)
{
  return (size_t)ev->m + 2 * FPM_LIN_EIG_MAX + (size_t)FPM_NMETRICS * (4 + (size_t)ev->n);
}

void fpm_design_eval_state_pack(const fpm_design_eval *ev, double *b)
{
  memcpy(b, ev->dkey, (size_t)ev->m * sizeof *b);
  b += ev->m;
  memcpy(b, ev->eig_re, sizeof ev->eig_re);
  memcpy(b += FPM_LIN_EIG_MAX, ev->eig_im, sizeof ev->eig_im);
  b += FPM_LIN_EIG_MAX;
  for (int id = 0; id < FPM_NMETRICS; id++) {
    const fpm_metric *M = &ev->metrics[id];
    *b++ = M->defined;
    *b++ = M->differentiable;
    *b++ = M->value;
    *b++ = M->exact_max;
    memcpy(b, M->grad, (size_t)ev->n * sizeof *b);
    b += ev->n;
  }
}

void fpm_design_eval_state_unpack(fpm_design_eval *ev, const double *b)
{
  memcpy(ev->dkey, b, (size_t)ev->m * sizeof *b);
  b += ev->m;
  memcpy(ev->eig_re, b, sizeof ev->eig_re);
  memcpy(ev->eig_im, b += FPM_LIN_EIG_MAX, sizeof ev->eig_im);
  b += FPM_LIN_EIG_MAX;
  for (int id = 0; id < FPM_NMETRICS; id++) {
    fpm_metric *M = &ev->metrics[id];
    memset(M, 0, sizeof *M);
    M->defined = (int)*b++;
    M->differentiable = (int)*b++;
    M->value = *b++;
    M->exact_max = *b++;
    memcpy(M->grad, b, (size_t)ev->n * sizeof *b);
    b += ev->n;
  }
}
