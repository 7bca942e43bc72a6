/* gain_limits.c — what limits each design variable at an optimum (the "limits"
 * of optimum.json for studies of the servo as built, docs/servo.md §7).
 *
 * At a constrained optimum x* the gradient of the objective is balanced by
 * the active constraints (KKT):  ∇f + Σ_{j active} μ_j ∇c_j = 0,  μ_j ≥ 0,
 * over the variables that are not on a bound.  With the variables and
 * constraints in the optimizer's scales, the multipliers μ come from a
 * nonnegative least-squares fit, and for variable k the terms
 * t_jk = μ_j ∂c_j/∂x_k say which constraint holds it where it is: a
 * variable whose objective slope is balanced mostly by one constraint is
 * limited by it (the stability margin of one eigenvalue, the voltage or
 * force limit, ...); one whose slope is ~0 with no constraint acting on it
 * sits at an interior optimum of the objective itself (for the servo's
 * gains: the drag and friction offset they remove against the overshoot
 * and the lightly damped modes more gain excites); one on a bound is held
 * by the bound.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/study_eval.h"
#include "gain_limits.h"

/* Share of a term below which it does not count as what holds a variable. */
#define LIMIT_SHARE 0.25
/* A variable whose balance is below this fraction of the largest one is
 * flat there: nothing holds it. */
#define FLAT 1e-3

/* Nonnegative least squares min ‖g + Jᵀμ‖, μ ≥ 0, for the na active rows
 * of J (na × nf, row-major), by projected coordinate descent (na is a few,
 * so this converges in a few hundred sweeps). */
static void nnls(int na, int nf, const double *J, const double *g, double *mu)
{
  double r[FPM_OPT_MAX_VARS];
  memcpy(r, g, sizeof(double) * (size_t)nf);
  memset(mu, 0, sizeof(double) * (size_t)na);
  for (int sweep = 0; sweep < 500; sweep++)
    for (int j = 0; j < na; j++) {
      double jj = 0.0, jr = 0.0;
      for (int k = 0; k < nf; k++) {
        jj += J[j * nf + k] * J[j * nf + k];
        jr += J[j * nf + k] * r[k];
      }
      if (jj <= 0.0) continue;
      double nu = fmax(0.0, mu[j] - jr / jj), d = nu - mu[j];
      for (int k = 0; k < nf; k++)
        r[k] += d * J[j * nf + k];
      mu[j] = nu;
    }
}

typedef struct {
  int n, m, nf, na;
  int free_var[FPM_OPT_MAX_VARS], act[FPM_OPT_MAX_CONS];
  double g[FPM_OPT_MAX_VARS];                    /* scaled ∂f/∂x, free variables */
  double J[FPM_OPT_MAX_CONS * FPM_OPT_MAX_VARS]; /* scaled ∂c/∂x, active × free */
  double mu[FPM_OPT_MAX_CONS];
} kkt;

static void build(const fpm_opt_problem *p, const double *x, const double *c, const double *grad,
                  const double *cjac, kkt *K)
{
  K->n = p->n;
  K->m = p->m;
  K->nf = K->na = 0;
  for (int k = 0; k < p->n; k++) {
    double tol = 1e-6 * (p->ub[k] - p->lb[k]);
    if (x[k] > p->lb[k] + tol && x[k] < p->ub[k] - tol) K->free_var[K->nf++] = k;
  }
  for (int j = 0; j < p->m; j++)
    if (fabs(c[j] / p->c_scale[j]) < 1e-3) K->act[K->na++] = j;
  for (int a = 0; a < K->nf; a++) {
    int k = K->free_var[a];
    K->g[a] = grad[k] * p->x_scale[k];
    for (int b = 0; b < K->na; b++) {
      int j = K->act[b];
      K->J[b * K->nf + a] = cjac[j * p->n + k] * p->x_scale[k] / p->c_scale[j];
    }
  }
  nnls(K->na, K->nf, K->J, K->g, K->mu);
}

/* |∂f/∂x| + Σ|t_jk| of free variable a: how strongly it is held. */
static double balance(const kkt *K, int a)
{
  double total = fabs(K->g[a]);
  for (int b = 0; b < K->na; b++)
    total += fabs(K->mu[b] * K->J[b * K->nf + a]);
  return total;
}

/* The entry of variable k (its index a among the free ones, or −1);
 * biggest is the largest balance of any free variable. */
static cJSON *variable_entry(const fpm_study_eval *ev, const fpm_opt_problem *p, const double *x,
                             const kkt *K, int k, int a, double biggest)
{
  cJSON *v = cJSON_CreateObject();
  cJSON_AddStringToObject(v, "variable",
                          fpm_design_info_of((fpm_design_id)fpm_study_eval_var(ev, k))->name);
  cJSON_AddNumberToObject(v, "optimum", x[k]);
  if (a < 0) {
    int up = x[k] >= p->ub[k] - 1e-6 * (p->ub[k] - p->lb[k]);
    cJSON_AddStringToObject(v, "limited_by", up ? "upper bound" : "lower bound");
    return v;
  }
  double total = balance(K, a), best = 0.0;
  int jbest = -1;
  for (int b = 0; b < K->na; b++) {
    double t = fabs(K->mu[b] * K->J[b * K->nf + a]);
    if (t > best) {
      best = t;
      jbest = b;
    }
  }
  cJSON *sh = cJSON_AddObjectToObject(v, "shares");
  for (int b = 0; b < K->na; b++) {
    double t = fabs(K->mu[b] * K->J[b * K->nf + a]);
    if (total > 0.0 && t > 1e-3 * total)
      cJSON_AddNumberToObject(sh, fpm_study_eval_con_name(ev, K->act[b]), t / total);
  }
  cJSON_AddNumberToObject(v, "objective_slope_scaled", K->g[a]);
  if (total < FLAT * biggest) {
    /* neither the objective nor a constraint moves with it here */
    cJSON_AddStringToObject(v, "limited_by", "nothing (flat: the objective hardly depends on it)");
  } else if (jbest >= 0 && total > 0.0 && best >= LIMIT_SHARE * total) {
    int j = K->act[jbest];
    double re, im;
    cJSON_AddStringToObject(v, "limited_by", fpm_study_eval_con_name(ev, j));
    if (fpm_study_eval_con_eigenvalue(ev, j, &re, &im)) {
      /* the mode the stability margin holds */
      cJSON_AddNumberToObject(v, "mode_freq_hz", hypot(re, im) / (2.0 * FPM_PI));
      cJSON_AddNumberToObject(v, "mode_damping_ratio", -re / hypot(re, im));
    }
  } else {
    cJSON_AddStringToObject(v, "limited_by", "objective");
  }
  return v;
}

cJSON *fpm_limits_json(fpm_study_eval *ev, const fpm_opt_problem *p, const double *x)
{
  double f, *grad = calloc((size_t)p->n, sizeof *grad), *c = calloc((size_t)p->m + 1, sizeof *c);
  double *cjac = calloc((size_t)(p->m * p->n) + 1, sizeof *cjac);
  kkt *K = malloc(sizeof *K);
  cJSON *out = NULL;
  if (grad && c && cjac && K && fpm_study_evaluate(x, &f, grad, c, cjac, ev) == FPM_EVAL_OK) {
    build(p, x, c, grad, cjac, K);
    out = cJSON_CreateObject();
    cJSON_AddStringToObject(out, "method",
                            "KKT balance at the optimum: nonnegative multipliers of the active "
                            "constraints fitted to the objective's gradient over the variables "
                            "off their bounds, in the optimizer's scales; a variable is limited "
                            "by the constraint that carries >= 25 % of its balance, by the "
                            "objective when none does, by nothing when its balance is below "
                            "1e-3 of the largest (flat), or by its bound");
    cJSON *mu = cJSON_AddObjectToObject(out, "multipliers");
    for (int b = 0; b < K->na; b++)
      cJSON_AddNumberToObject(mu, fpm_study_eval_con_name(ev, K->act[b]), K->mu[b]);
    cJSON *arr = cJSON_AddArrayToObject(out, "variables");
    double biggest = 0.0;
    for (int a = 0; a < K->nf; a++)
      biggest = fmax(biggest, balance(K, a));
    for (int k = 0, a = 0; k < p->n; k++) {
      int idx = a < K->nf && K->free_var[a] == k ? a++ : -1;
      cJSON_AddItemToArray(arr, variable_entry(ev, p, x, K, k, idx, biggest));
    }
  }
  free(grad);
  free(c);
  free(cjac);
  free(K);
  return out ? out : cJSON_CreateNull();
}
