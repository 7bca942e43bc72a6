/* sensitivity.c — forward sensitivity runs with CVODES and the gradients
 * of the metrics (the fpm_sim_set_sensitivities part of flexpm/sim.h, and
 * the hooks of sensitivity.h that the driver calls during a run).
 *
 * CVODES integrates the state sensitivities s_k = ∂y/∂p_k (simultaneous
 * corrector, analytic right-hand side of the formulation: its ops table's
 * sens_rhs and sample_tangent, in embedded_sens.c or multipliers_sens.c)
 * and the sensitivities of the quadratures (analytic fQS below), of the
 * parameters that move the model (moves_model: the others' are zero).
 * From them:
 *   - residual RMS and the settling surrogate: quadrature sensitivities;
 *   - peak aggregates: sample by sample (metrics/peaks.c);
 *   - settling time T_s: at the last entry into the band of component k,
 *     e_k(T_s, p) = ±band, so dT_s/dp = −(∂e_k/∂p)/(de_k/dt) (implicit
 *     function theorem).  T_s jumps, and is not differentiable, when an
 *     oscillation peak of an error is within FPM_SETTLE_MARGIN of the band
 *     (a later peak may cross it, or the last excursion may vanish) or the
 *     final crossing is tangential; both are detected from the error
 *     extrema, found by root finding on ė_k;
 *   - moving mass and Eq. (34) margins: analytic (metrics.c).
 * Gradients of trajectory metrics are withheld when the closed loop is
 * unstable at the home pose: they would describe a diverging response.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/metrics.h"
#include "nls_sens.h"
#include "sensitivity.h"
#include "sim_struct.h"

/* The sensitivity corrector: with the state's in one Newton iteration, with
 * the same Newton matrix.  CVODES's staggered corrector instead converges
 * the state first, then evaluates the right-hand side once more at it and
 * iterates the sensitivities: measured, 8 % slower on aluminium (r = 3,
 * rtol 1e-8) and no faster on the paper's design at r = 2, with the same
 * gradients to 2e-8 (docs/performance.md). */
#define FPM_SENS_CORRECTOR CV_SIMULTANEOUS

/* Relative distance to the band below which a peak makes T_s jump. */
#define FPM_SETTLE_MARGIN 1e-3

typedef struct {
  double t, a; /* time, |e_k|/band */
  int k;
} extremum;

struct fpm_sens_state {
  int ns;
  SUNNonlinearSolver nls; /* the corrector's Newton iteration (nls_sens.c) */
  int ids[FPM_NDESIGN];
  fpm_model_dot md[FPM_NDESIGN]; /* each parameter's direction, as ids */
  N_Vector *yS, *yQS;            /* each parameter's sensitivities, as ids */
  /* The parameters CVODES integrates: those that move the model (live[j]
   * is an index into ids; nlive ≥ 1).  The others' sensitivities are zero
   * at every t, and yS, yQS keep them at zero.  yS_live[j] is yS[live[j]]
   * (the same vector), and likewise yQS_live. */
  int nlive, live[FPM_NDESIGN];
  double pbar[FPM_NDESIGN]; /* tolerance scaling of each live s_j */
  N_Vector yS_live[FPM_NDESIGN], yQS_live[FPM_NDESIGN];
  CVSensRhsFn rhs;
  /* the latest entry into the band after which all errors were inside */
  int entry_valid, entry_k;
  double entry_t, entry_rate, entry_dT[FPM_NDESIGN];
  extremum *ext;
  int next, capext;
  double quadS_tf[FPM_NDESIGN][FPM_NQUAD];
  int record;
  double *rows;
  int nrows, caprows;
  int stable;
  double zeta_min;
};

/* ---- quadrature sensitivities ------------------------------------------ */

/* CVQuadSensRhsFn: sensitivities of the quadrature integrands of the error,
 * ∫ |e|² dt and ∫ t |e|²/band² dt (e = X_d − X: δe = −δX, the platform's
 * rows of s_k).  No metric has a gradient in the input or rail work, so
 * their sensitivities stay at zero. */
static int quad_sens_rhs(int Ns, sunrealtype t, N_Vector yv, N_Vector *yS, N_Vector yQdot,
                         N_Vector *yQSdot, void *ud, N_Vector tmp, N_Vector tmpQ)
{
  fpm_sim *s = ((fpm_rhs_ctx *)ud)->sim;
  const fpm_model *m = s->m;
  const int off = s->ops->plat_offset;
  const double *y = N_VGetArrayPointer(yv), R2 = m->R * m->R;
  const double b2 = m->p.settle_band * m->p.settle_band;
  double e[3];
  (void)yQdot;
  (void)tmp;
  (void)tmpQ;
  fpm_tracking_error(m, t, y + off, NULL, e, NULL);
  for (int k = 0; k < Ns; k++) {
    const double *sk = N_VGetArrayPointer(yS[k]);
    double *out = N_VGetArrayPointer(yQSdot[k]);
    double de2 = -2.0 * (e[0] * sk[off] + e[1] * sk[off + 1] + R2 * e[2] * sk[off + 2]);
    for (int q = 0; q < s->nquad; q++)
      out[q] = 0.0;
    out[FPM_QUAD_ERR2] = de2;
    out[FPM_QUAD_ITSE] = t * de2 / b2;
  }
  return 0;
}

/* ---- set-up -------------------------------------------------------------- */

static fpm_status check_ids(const int *ids, int n, fpm_error *err)
{
  if (n < 1 || n > FPM_NDESIGN)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "between 1 and %d design parameters, not %d",
                         FPM_NDESIGN, n);
  for (int k = 0; k < n; k++) {
    if (ids[k] < 0 || ids[k] >= FPM_NDESIGN)
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "design parameter id %d is unknown", ids[k]);
    for (int j = 0; j < k; j++)
      if (ids[j] == ids[k])
        return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "design parameter %s is listed twice",
                             fpm_design_info_of(ids[k])->name);
  }
  return FPM_OK;
}

/* The parameters must have a state to differentiate, and the controller
 * must be continuous (docs/servo.md §4). */
static fpm_status check_servo(const fpm_params *p, const int *ids, int n, fpm_error *err)
{
  if (p->sample_rate > 0.0)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "sensitivities need the continuous controller: with "
                         "control.sample_rate = %g Hz the command jumps at every sample, and "
                         "forward sensitivities do not follow such jumps; use sample_rate 0 "
                         "(its continuous model) for gradients and check the design with a "
                         "sampled run",
                         p->sample_rate);
  for (int k = 0; k < n; k++)
    if (!fpm_design_active(p, (fpm_design_id)ids[k]))
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                           "%s = 0: that term of the servo is off, so the model has no state "
                           "to differentiate (the derivative at 0 is one-sided); give it a "
                           "positive value (docs/servo.md)",
                           fpm_design_info_of(ids[k])->name);
  return FPM_OK;
}

static fpm_status check_stability(fpm_sim *s, fpm_error *err)
{
  fpm_modes lk, cl;
  fpm_status st = fpm_linearize_modes(s->m, &lk, &cl, err);
  if (st != FPM_OK) return st;
  s->sens->stable = cl.stable;
  s->sens->zeta_min = INFINITY;
  for (int k = 0; k < cl.nmodes; k++)
    s->sens->zeta_min = fmin(s->sens->zeta_min, cl.damping_ratio[k]);
  return FPM_OK;
}

/* The corrector's Newton iteration, with its linear systems solved
 * together (nls_sens.c); CVODES's own, one system at a time, where
 * FLEXPM_SENS_NEWTON=cvodes (the same bits: the tests compare the two). */
static fpm_status attach_nls(fpm_sim *s, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  const char *how = getenv("FLEXPM_SENS_NEWTON");
  if (how && strcmp(how, "cvodes") == 0) return FPM_OK;
  if (how && *how)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "FLEXPM_SENS_NEWTON is '%.40s'; expected 'cvodes' or unset", how);
  ss->nls = fpm_nls_sens_create(ss->nlive, s->y, s->sunctx);
  if (!ss->nls) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  return fpm_cv_check(CVodeSetNonlinearSolverSensSim(s->cv, ss->nls), "sensitivity corrector", err);
}

/* A parameter moves the model unless its direction is zero throughout
 * (the patch's a1, a2 and kf with the PZT off): then ∂f/∂p = 0, and with
 * s(0) = 0 its sensitivities stay zero, so CVODES need not integrate them.
 * Leaving them out changes no bit of the others: CVODES's error and
 * convergence norms over the sensitivities are maxima, to which a zero
 * vector adds nothing, and each vector's operations are its own. */
static int moves_model(const fpm_model_dot *md)
{
  static const fpm_model_dot zero;
  return memcmp(md, &zero, sizeof zero) != 0;
}

/* The parameters, their directions and which of them CVODES integrates. */
static void take_params(fpm_sim *s, const int *ids, int n)
{
  fpm_sens_state *ss = s->sens;
  const fpm_params *p = &s->m->p;
  ss->ns = n;
  ss->nlive = 0;
  for (int k = 0; k < n; k++) {
    ss->ids[k] = ids[k];
    fpm_design_model_dot(s->m, (fpm_design_id)ids[k], &ss->md[k]);
    if (moves_model(&ss->md[k])) ss->live[ss->nlive++] = k;
  }
  if (ss->nlive == 0) ss->live[ss->nlive++] = 0; /* CVODES needs one */
  s->ctx.ns = ss->nlive;
  for (int j = 0; j < ss->nlive; j++) {
    const int k = ss->live[j];
    double v = fabs(fpm_design_get(p, (fpm_design_id)ids[k]));
    ss->pbar[j] = v > 0.0 ? v : 1.0; /* tolerance scaling of s_k */
    s->ctx.md[j] = ss->md[k];
  }
}

static fpm_status alloc_vectors(fpm_sim *s, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  ss->yS = N_VCloneVectorArray(ss->ns, s->y);
  ss->yQS = N_VCloneVectorArray(ss->ns, s->yq);
  if (!ss->yS || !ss->yQS) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  for (int k = 0; k < ss->ns; k++) {
    N_VConst(0.0, ss->yS[k]);
    N_VConst(0.0, ss->yQS[k]);
  }
  for (int j = 0; j < ss->nlive; j++) {
    ss->yS_live[j] = ss->yS[ss->live[j]];
    ss->yQS_live[j] = ss->yQS[ss->live[j]];
  }
  return FPM_OK;
}

fpm_status fpm_sim_set_sensitivities(fpm_sim *s, const int *ids, int n, fpm_error *err)
{
  const fpm_params *p = &s->m->p;
  fpm_status st = check_ids(ids, n, err);
  if (st == FPM_OK) st = check_servo(p, ids, n, err);
  if (st != FPM_OK) return st;
  if (s->sens) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "sensitivities are already set");
  fpm_sens_state *ss = calloc(1, sizeof *ss);
  if (!ss) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  s->sens = ss;
  ss->rhs = s->ops->sens_rhs;
  take_params(s, ids, n);
  const int nl = ss->nlive;
  if ((st = alloc_vectors(s, err)) ||
      (st = fpm_cv_check(CVodeSensInit(s->cv, nl, FPM_SENS_CORRECTOR, ss->rhs, ss->yS_live),
                         "SensInit", err)) ||
      (st = fpm_cv_check(CVodeSetSensParams(s->cv, NULL, ss->pbar, NULL), "SensParams", err)) ||
      (st = fpm_cv_check(CVodeSensEEtolerances(s->cv), "sensitivity tolerances", err)) ||
      (st = fpm_cv_check(CVodeSetSensErrCon(s->cv, SUNTRUE), "sensitivity error control", err)) ||
      (st = attach_nls(s, err)) ||
      (st = fpm_cv_check(CVodeQuadSensInit(s->cv, quad_sens_rhs, ss->yQS_live), "QuadSensInit",
                         err)) ||
      (st = fpm_cv_check(CVodeQuadSensEEtolerances(s->cv), "quad sens tolerances", err)) ||
      (st = fpm_cv_check(CVodeSetQuadSensErrCon(s->cv, SUNTRUE), "quad sens error control", err)))
    return st;
  if (s->ops->sens_prepare) s->ops->sens_prepare(&s->ctx, s->cv);
  return check_stability(s, err);
}

void fpm_sim_record_sensitivities(fpm_sim *s, int on)
{
  if (s->sens) s->sens->record = on;
}

int fpm_sim_sens_nrows(const fpm_sim *s)
{
  return s->sens ? s->sens->nrows : 0;
}
int fpm_sim_sens_nparams(const fpm_sim *s)
{
  return s->sens ? s->sens->ns : 0;
}
const int *fpm_sim_sens_params(const fpm_sim *s)
{
  return s->sens ? s->sens->ids : NULL;
}
int fpm_sim_sens_integrated(const fpm_sim *s)
{
  return s->sens ? s->sens->nlive : 0;
}

const double *fpm_sim_sens_row(const fpm_sim *s, int k)
{
  return s->sens->rows + (size_t)k * (size_t)(1 + 3 * s->sens->ns);
}

int fpm_sim_sens_stable(const fpm_sim *s, double *zeta_min)
{
  if (!s->sens) return 1;
  if (zeta_min) *zeta_min = s->sens->zeta_min;
  return s->sens->stable;
}

void fpm_sens_free(fpm_sim *s)
{
  fpm_sens_state *ss = s->sens;
  if (!ss) return;
  if (ss->nls) SUNNonlinSolFree(ss->nls); /* after CVodeFree (driver.c) */
  if (ss->yS) N_VDestroyVectorArray(ss->yS, ss->ns);
  if (ss->yQS) N_VDestroyVectorArray(ss->yQS, ss->ns);
  free(ss->ext);
  free(ss->rows);
  free(ss);
  s->sens = NULL;
}

/* ---- during the run ------------------------------------------------------ */

fpm_status fpm_sens_restart(fpm_sim *s, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  fpm_status st;
  for (int k = 0; k < ss->ns; k++) {
    N_VConst(0.0, ss->yS[k]); /* the initial state does not depend on p */
    N_VConst(0.0, ss->yQS[k]);
  }
  if ((st = fpm_cv_check(CVodeSensReInit(s->cv, FPM_SENS_CORRECTOR, ss->yS_live), "SensReInit",
                         err)) ||
      (st = fpm_cv_check(CVodeQuadSensReInit(s->cv, ss->yQS_live), "QuadSensReInit", err)))
    return st;
  ss->entry_valid = 0;
  ss->next = 0;
  ss->nrows = 0;
  return FPM_OK;
}

void fpm_sens_save(fpm_sim *s)
{
  fpm_sens_state *ss = s->sens;
  sunrealtype t;
  CVodeGetSens(s->cv, &t, ss->yS_live);
  CVodeGetQuadSens(s->cv, &t, ss->yQS_live);
}

fpm_status fpm_sens_reinit(fpm_sim *s, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  fpm_status st;
  if ((st = fpm_cv_check(CVodeSensReInit(s->cv, FPM_SENS_CORRECTOR, ss->yS_live), "SensReInit",
                         err)) ||
      (st = fpm_cv_check(CVodeQuadSensReInit(s->cv, ss->yQS_live), "QuadSensReInit", err)))
    return st;
  return FPM_OK;
}

static int push_extremum(fpm_sens_state *ss, double t, int k, double a)
{
  if (ss->next == ss->capext) {
    int cap = ss->capext ? 2 * ss->capext : 256;
    extremum *p = realloc(ss->ext, sizeof *p * (size_t)cap);
    if (!p) return -1;
    ss->ext = p;
    ss->capext = cap;
  }
  ss->ext[ss->next++] = (extremum){t, a, k};
  return 0;
}

void fpm_sens_on_root(fpm_sim *s, double t, const double *y, const double *yS, const int *dir)
{
  fpm_sens_state *ss = s->sens;
  const fpm_model *m = s->m;
  const int off = s->ops->plat_offset;
  double e[3], ed[3];
  fpm_tracking_error(m, t, y + off, y + fpm_plat_rate_offset(&s->ctx), e, ed);
  e[2] *= m->R;
  ed[2] *= m->R;
  for (int k = 0; k < 3; k++)
    if (dir[3 + k] && push_extremum(ss, t, k, fabs(e[k]) / m->p.settle_band) != 0)
      ss->entry_valid = 0; /* out of memory: no settling gradient */
  const int *out = s->settle.outside;
  int entered = -1;
  for (int k = 0; k < 3; k++)
    if (dir[k] > 0) entered = k;
  if (entered < 0 || out[0] || out[1] || out[2]) return;
  /* A candidate T_s: e_k(T_s, p) = ±band ⇒ dT_s/dp = −(∂e_k/∂p)/ė_k, with
   * ∂e_k/∂p = −∂X_k/∂p (R ∂φ/∂p for the angle). */
  double scale = entered == 2 ? m->R : 1.0;
  ss->entry_valid = 1;
  ss->entry_t = t;
  ss->entry_k = entered;
  ss->entry_rate = ed[entered];
  for (int p = 0; p < ss->ns; p++)
    ss->entry_dT[p] = scale * yS[(size_t)p * (size_t)s->ny + (size_t)(off + entered)] / ed[entered];
}

void fpm_sens_get(fpm_sim *s, double t, double *yS)
{
  fpm_sens_state *ss = s->sens;
  if (t > 0.0) {
    sunrealtype ts;
    CVodeGetSens(s->cv, &ts, ss->yS_live);
  }
  for (int p = 0; p < ss->ns; p++)
    memcpy(yS + (size_t)p * (size_t)s->ny, N_VGetArrayPointer(ss->yS[p]),
           sizeof(double) * (size_t)s->ny);
}

static int push_sens_row(fpm_sens_state *ss, double t, int off, const double *yS, int ny)
{
  const int nc = 1 + 3 * ss->ns;
  if (ss->nrows == ss->caprows) {
    int cap = ss->caprows ? 2 * ss->caprows : 1024;
    double *p = realloc(ss->rows, sizeof(double) * (size_t)cap * (size_t)nc);
    if (!p) return -1;
    ss->rows = p;
    ss->caprows = cap;
  }
  double *row = ss->rows + (size_t)ss->nrows++ * (size_t)nc;
  row[0] = t;
  for (int p = 0; p < ss->ns; p++)
    for (int c = 0; c < 3; c++)
      row[1 + 3 * p + c] = yS[(size_t)p * (size_t)ny + (size_t)(off + c)];
  return 0;
}

fpm_status fpm_sens_on_sample(fpm_sim *s, fpm_rhs_ctx *ctx, double t, const double *y,
                              const double *yS, const double *q, const double *qd,
                              const fpm_inputs *u, const double *lambda, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  const fpm_model *m = s->m;
  double dq[FPM_NDESIGN][9 + 3 * FPM_MAX_MODES], dqd[9 + 3 * FPM_MAX_MODES];
  double dF[FPM_NDESIGN][3], dV[FPM_NDESIGN][3], dP[FPM_NDESIGN][3], P[3];
  fpm_status st = fpm_reference_at(m, t, &ctx->ref, err);
  if (st != FPM_OK) return st;
  const double *rd = ctx->ref.rho, *rdd = ctx->ref.rhod;
  for (int i = 0; i < 3; i++) {
    double b = q[FPM_Q_BETA(i)];
    P[i] = -(lambda[2 * i] * cos(b) + lambda[2 * i + 1] * sin(b));
  }
  for (int k = 0; k < ss->ns; k++) {
    double dlam[6];
    const double *sk = yS + (size_t)k * (size_t)s->ny;
    fpm_inputs_dot du;
    s->ops->sample_tangent(m, y, ctx->work, sk, &ss->md[k], dq[k], dqd, dlam);
    fpm_servo_tangent(m, rd, rdd, u, q, qd, y + ctx->nmech, dq[k], dqd, sk + ctx->nmech, &ss->md[k],
                      &du, NULL);
    /* The peaks aggregate the commands, before their clamps. */
    memcpy(dF[k], du.F_cmd, sizeof du.F_cmd);
    memcpy(dV[k], du.V_cmd, sizeof du.V_cmd);
    for (int i = 0; i < 3; i++) {
      /* P = −λ·b, δP = −(δλ·b + λ·δb), δb = (−sin β, cos β) δβ */
      double b = q[FPM_Q_BETA(i)], db = dq[k][FPM_Q_BETA(i)];
      dP[k][i] = -(dlam[2 * i] * cos(b) + dlam[2 * i + 1] * sin(b) +
                   (-lambda[2 * i] * sin(b) + lambda[2 * i + 1] * cos(b)) * db);
    }
  }
  fpm_peaks_dsample d = {(const double(*)[9 + 3 * FPM_MAX_MODES]) dq, (const double(*)[3])dF,
                         (const double(*)[3])dV, ss->md};
  fpm_peaks_add(&s->peaks, m, q, u, &d);
  fpm_peaks_add_compression(&s->peaks, P, (const double(*)[3])dP);
  if (ss->record && push_sens_row(ss, t, s->ops->plat_offset, yS, s->ny) != 0)
    return fpm_error_set(err, FPM_ERR_NOMEM, t, 0, "out of memory storing the sensitivities");
  return FPM_OK;
}

void fpm_sens_at_tf(fpm_sim *s)
{
  fpm_sens_state *ss = s->sens;
  sunrealtype t;
  CVodeGetQuadSens(s->cv, &t, ss->yQS_live);
  for (int p = 0; p < ss->ns; p++)
    for (int q = 0; q < FPM_NQUAD; q++)
      ss->quadS_tf[p][q] = NV_Ith_S(ss->yQS[p], q);
}

/* ---- gradients ----------------------------------------------------------- */

static void settling_gradient(fpm_sim *s, fpm_metric *M)
{
  fpm_sens_state *ss = s->sens;
  const double Ts = M->value, band = s->m->p.settle_band, h = s->m->p.horizon;
  if (!M->defined) return; /* the note says why */
  if (Ts == 0.0) {
    /* Never left the band: T_s = 0 unless a peak reaches it. */
    memset(M->grad, 0, sizeof M->grad);
  } else if (!ss->entry_valid || fabs(ss->entry_t - Ts) > 1e-12 * h) {
    snprintf(M->note, sizeof M->note,
             "no band crossing recorded at the settling time: gradient unavailable");
    return;
  } else if (fabs(ss->entry_rate) * h < FPM_SETTLE_MARGIN * band) {
    snprintf(M->note, sizeof M->note,
             "not differentiable: the error touches the band tangentially at t = %.6g s", Ts);
    return;
  } else {
    memcpy(M->grad, ss->entry_dT, sizeof(double) * (size_t)ss->ns);
  }
  /* Peaks near the band make T_s jump: a later one may cross it, or the
   * last excursion of the settling component may disappear. */
  double last_peak = INFINITY, t_last = 0.0;
  for (int k = 0; k < ss->next; k++) {
    const extremum *x = &ss->ext[k];
    if (x->t > Ts && x->a >= 1.0 - FPM_SETTLE_MARGIN) {
      snprintf(M->note, sizeof M->note,
               "not differentiable: after the settling time an error peak at t = %.6g s "
               "reaches %.4f%% of the band, so a small change may make it cross",
               x->t, 100.0 * x->a);
      return;
    }
    if (Ts > 0.0 && x->t < Ts && x->k == ss->entry_k) {
      last_peak = x->a;
      t_last = x->t;
    }
  }
  if (Ts > 0.0 && last_peak <= 1.0 + FPM_SETTLE_MARGIN) {
    snprintf(M->note, sizeof M->note,
             "not differentiable: the last excursion (peak at t = %.6g s) exceeds the band "
             "by only %.4f%%, so a small change may make it vanish",
             t_last, 100.0 * (last_peak - 1.0));
    return;
  }
  M->differentiable = 1;
}

static void quad_gradients(fpm_sim *s)
{
  fpm_sens_state *ss = s->sens;
  const fpm_params *p = &s->m->p;
  fpm_metric *rms = &s->metrics[FPM_M_RESIDUAL_RMS], *sur = &s->metrics[FPM_M_SETTLING_SURROGATE];
  sunrealtype t;
  CVodeGetQuadSens(s->cv, &t, ss->yQS_live);
  double span = p->horizon - p->duration;
  for (int k = 0; k < ss->ns; k++) {
    double dQ = NV_Ith_S(ss->yQS[k], FPM_QUAD_ERR2) - ss->quadS_tf[k][FPM_QUAD_ERR2];
    /* R = √(Q/span) ⇒ dR = dQ/(2 R span) */
    rms->grad[k] = rms->value > 0.0 ? dQ / (2.0 * rms->value * span) : 0.0;
    sur->grad[k] = NV_Ith_S(ss->yQS[k], FPM_QUAD_ITSE) / p->horizon;
  }
  rms->differentiable = rms->value > 0.0;
  if (!rms->differentiable)
    snprintf(rms->note, sizeof rms->note, "zero residual: the square root has no derivative");
  sur->differentiable = 1;
}

fpm_status fpm_sens_finish(fpm_sim *s, fpm_error *err)
{
  fpm_sens_state *ss = s->sens;
  (void)err;
  quad_gradients(s);
  settling_gradient(s, &s->metrics[FPM_M_SETTLING_TIME]);
  for (int pk = 0; pk < FPM_NPEAKS; pk++) {
    fpm_metric *M = &s->metrics[fpm_peak_metric[pk]];
    if (M->value == 0.0 && M->note[0])
      memset(M->grad, 0, sizeof M->grad); /* zero by construction (PZT off, r = 0) */
    else
      fpm_ks_gradient(&s->peaks.ks[pk], ss->ns, M->grad);
    M->differentiable = M->defined;
  }
  fpm_metric_moving_mass(s->m, ss->ids, ss->ns, &s->metrics[FPM_M_MOVING_MASS]);
  for (int j = 0; j < FPM_MAX_MODES; j++)
    fpm_metric_eq34(s->m, j + 1, ss->ids, ss->ns, &s->metrics[FPM_M_EQ34_MARGIN + j]);
  for (int id = 0; id < FPM_M_MOVING_MASS; id++) {
    fpm_metric *M = &s->metrics[id];
    if (!ss->stable) {
      M->differentiable = 0;
      snprintf(M->note, sizeof M->note,
               "closed loop unstable at the home pose (smallest damping ratio %.4g): the "
               "response diverges and its gradient is not meaningful (see flexpm modes)",
               ss->zeta_min);
    } else if (s->sum.voltage_saturated && M->differentiable && !M->note[0]) {
      snprintf(M->note, sizeof M->note,
               "PZT voltage saturated in places: the gradient holds while the pattern of "
               "saturation does not change");
    }
  }
  return FPM_OK;
}
