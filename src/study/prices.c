/* prices.c — post-optimality: the price of every active limit of a study's
 * optimum (prices.h).
 *
 * At the optimum x* of min f s.t. c_j(x) ≤ 0, lb ≤ x ≤ ub, the Lagrange
 * multipliers λ_j (Ipopt's own, or the KKT least squares of
 * fpm_opt_kkt_solve) give the first-order change of the optimal objective
 * when a limit moves: a limit set by problem key b enters c_j with
 * ∂c_j/∂b (fpm_study_eval_con_dkey), so
 *
 *   ∂f_opt/∂b = λ_j ∂c_j/∂b,   ∂f_opt/∂ub_i = −ν⁺_i,   ∂f_opt/∂lb_i = ν⁻_i.
 *
 * In physical units the settling time and the residual move by ∇m · dx,
 * with dx the move of the optimum that keeps the active set active
 * (fpm_opt_kkt_step): exact where the active limits fix the optimum (as
 * many as there are variables), a first-order estimate otherwise; each
 * price says which.
 */
#include "prices.h"

#include <math.h>
#include <string.h>

#include "flexpm/metrics.h"

/* The KKT residual above which the prices are flagged as rough: the
 * optimizer stopped short of a KKT point. */
#define FPM_KKT_WARN 1e-2

/* An active constraint within this scaled distance of its limit (the
 * "active" of optimum.json). */
#define FPM_ACTIVE_TOL 1e-3

/* Settling time and residual per unit of a limit whose move changes c by
 * DC (m) and the bounds by DUB, DLB (n). */
static void physical(const fpm_study_eval *ev, const fpm_opt_problem *p, const fpm_opt_kkt *k,
                     const double *cjac, const double *dc, const double *dub, const double *dlb,
                     cJSON *price)
{
  double dx[FPM_OPT_MAX_VARS];
  int exact = fpm_opt_kkt_step(p, k, cjac, dc, dub, dlb, dx);
  static const int ids[] = {FPM_M_SETTLING_TIME, FPM_M_RESIDUAL_RMS};
  for (int q = 0; q < 2; q++) {
    const fpm_metric *M = fpm_study_eval_metric(ev, ids[q]);
    double d = 0.0;
    for (int i = 0; i < p->n; i++)
      d += M->grad[i] * dx[i];
    if (M->defined && M->differentiable)
      cJSON_AddNumberToObject(price, fpm_metric_name(ids[q]), d);
    else
      cJSON_AddNullToObject(price, fpm_metric_name(ids[q]));
  }
  cJSON_AddBoolToObject(price, "exact", exact);
}

static void constraint_prices(const fpm_study_eval *ev, const fpm_opt_problem *p,
                              const fpm_opt_kkt *k, const double *cjac, cJSON *cons)
{
  double dc[FPM_OPT_MAX_CONS] = {0}, zero[FPM_OPT_MAX_VARS] = {0};
  for (int j = 0; j < p->m; j++) {
    cJSON *v = cJSON_GetArrayItem(cons, j);
    const char *key = fpm_study_eval_con_key(ev, j);
    double dkey = fpm_study_eval_con_dkey(ev, j);
    cJSON_AddNumberToObject(v, "lagrange_multiplier", k->mult_c[j]);
    if (!key) {
      cJSON_AddNullToObject(v, "key");
      cJSON_AddNullToObject(v, "multiplier"); /* a fixed condition: nothing to relax */
      continue;
    }
    cJSON_AddStringToObject(v, "key", key);
    cJSON_AddNumberToObject(v, "key_value", fpm_study_eval_con_key_value(ev, j));
    cJSON_AddNumberToObject(v, "multiplier", k->mult_c[j] * dkey);
    if (!k->active_c[j]) continue;
    dc[j] = dkey;
    physical(ev, p, k, cjac, dc, zero, zero, cJSON_AddObjectToObject(v, "price"));
    dc[j] = 0.0;
  }
}

static void bound_prices(const fpm_study_eval *ev, const fpm_opt_problem *p, const fpm_opt_kkt *k,
                         const double *cjac, cJSON *vars)
{
  double zero_c[FPM_OPT_MAX_CONS] = {0}, dub[FPM_OPT_MAX_VARS] = {0}, dlb[FPM_OPT_MAX_VARS] = {0};
  for (int i = 0; i < p->n; i++) {
    cJSON *v = cJSON_GetArrayItem(vars, i);
    if (!k->active_ub[i] && !k->active_lb[i]) continue;
    /* ∂f_opt/∂ub = −ν⁺, ∂f_opt/∂lb = +ν⁻ */
    cJSON_AddNumberToObject(v, "multiplier", k->active_ub[i] ? -k->mult_ub[i] : k->mult_lb[i]);
    (k->active_ub[i] ? dub : dlb)[i] = 1.0;
    physical(ev, p, k, cjac, zero_c, dub, dlb, cJSON_AddObjectToObject(v, "price"));
    dub[i] = dlb[i] = 0.0;
  }
}

fpm_status fpm_study_prices(const fpm_study_eval *ev, const fpm_opt_problem *p,
                            const fpm_opt_result *r, const double *grad, const double *cjac,
                            cJSON *j, fpm_error *err)
{
  fpm_opt_kkt k;
  fpm_status st = fpm_opt_kkt_solve(p, r, grad, cjac, FPM_ACTIVE_TOL, &k, err);
  if (st != FPM_OK) return st;
  cJSON *s = cJSON_GetObjectItem(j, "status");
  cJSON_AddStringToObject(s, "multipliers", k.from_solver ? "Ipopt" : "KKT least squares");
  cJSON_AddNumberToObject(s, "kkt_residual", k.residual);
  if (k.residual > FPM_KKT_WARN)
    cJSON_AddStringToObject(s, "warning",
                            "the KKT conditions hold only roughly at the final point (the "
                            "optimizer stopped short of a KKT point): the prices are rough");
  constraint_prices(ev, p, &k, cjac, cJSON_GetObjectItem(j, "constraints"));
  bound_prices(ev, p, &k, cjac, cJSON_GetObjectItem(j, "variables"));
  return FPM_OK;
}
