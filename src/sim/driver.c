/* driver.c — the CVODES run: set-up, the output times (their samples are
 * samples.c's), root finding on the settling band and the clamps,
 * quadratures of input work and residual error, and error reporting.  It
 * is the same for both formulations (sim_impl.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sunmatrix/sunmatrix_dense.h>

#include "flexpm/metrics.h"
#include "newton.h"
#include "sampled.h"
#include "vector.h"
#include "sensitivity.h"
#include "sim_struct.h"

fpm_status fpm_rhs_ctx_init(fpm_rhs_ctx *ctx, const fpm_model *m, const fpm_formulation_ops *ops,
                            fpm_error *err)
{
  memset(ctx, 0, sizeof *ctx);
  ctx->m = m;
  ctx->ops = ops;
  ctx->nmech = ops->nstate(m);
  ctx->ny = ctx->nmech + 3 * fpm_model_servo_states(m);
  ctx->work = ops->work_size ? calloc(1, ops->work_size) : NULL;
  if (ops->work_size && !ctx->work) {
    fpm_rhs_ctx_free(ctx);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  if (ops->init_work) ops->init_work(m, ctx->work);
  return FPM_OK;
}

void fpm_rhs_ctx_free(fpm_rhs_ctx *ctx)
{
  free(ctx->work);
  ctx->work = NULL;
}

void fpm_rhs_cache_set(fpm_rhs_ctx *ctx, double t, const double *y)
{
  fpm_at_set(&ctx->work_at, t, y, ctx->ny);
}

int fpm_rhs_cache_hit(fpm_rhs_ctx *ctx, double t, const double *y)
{
  if (fpm_at_is(&ctx->work_at, t, y, ctx->ny)) return 1;
  ctx->work_at.valid = 0;
  return 0;
}

fpm_status fpm_reference_at(const fpm_model *m, double t, fpm_reference *r, fpm_error *e)
{
  if (r->valid && fpm_model_same_desired_pose(m, r->t, t)) return FPM_OK; /* after the move: once */
  fpm_status st = fpm_model_desired_sliders(m, t, r->rho, r->rhod, e);
  r->valid = st == FPM_OK;
  r->t = t;
  return st;
}

fpm_status fpm_reference_copy(const fpm_model *m, double t, fpm_reference *r, double rho[3],
                              double rhod[3], fpm_error *e)
{
  fpm_status st = fpm_reference_at(m, t, r, e);
  if (st == FPM_OK) {
    memcpy(rho, r->rho, sizeof r->rho);
    memcpy(rhod, r->rhod, sizeof r->rhod);
  }
  return st;
}

int fpm_rhs_fail(fpm_rhs_ctx *ctx, double t, const fpm_error *e)
{
  /* Keep the first failure: later ones are usually its consequences. */
  if (!ctx->failed) {
    ctx->err = *e;
    ctx->err.t = t;
    ctx->failed = 1;
  }
  return 1; /* recoverable: CVODES may retry with a smaller step */
}

fpm_status fpm_initial_coordinates(const fpm_model *m, double *q, double *qd, fpm_error *err)
{
  const int r = m->r, nz = 3 + 3 * r;
  double z[3 + 3 * FPM_MAX_MODES], zd[3 + 3 * FPM_MAX_MODES] = {0};
  z[0] = m->p.home_x;
  z[1] = m->p.home_y;
  z[2] = m->p.home_phi;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < r; j++)
      z[3 + i * r + j] = m->p.eta0[i][j];
  (void)nz;
  fpm_status st = fpm_model_complete_state(m, z, zd, q, qd, err);
  if (st != FPM_OK && err) err->t = 0.0;
  return st;
}

void fpm_tracking_error(const fpm_model *m, double t, const double *Xp, const double *Xpd,
                        double e[3], double edot[3])
{
  double Xd[3], Xdd[3];
  fpm_model_desired_pose(m, t, Xd, Xdd);
  for (int k = 0; k < 3; k++) {
    e[k] = Xd[k] - Xp[k];
    if (edot) edot[k] = Xdd[k] - Xpd[k];
  }
}

/* ---- CVODES callbacks shared by both formulations ---------------------- */

/* The full state (q, qd) and the inputs at (t, y) with the clamps' pattern
 * lock (NULL: from the values) and the run's hold. */
static fpm_status state_inputs(fpm_sim *s, double t, const double *y, const fpm_clamps *lock,
                               double *q, double *qd, fpm_inputs *u, fpm_error *err)
{
  const fpm_model *m = s->m;
  fpm_rhs_ctx *ctx = &s->ctx;
  fpm_status st = ctx->ops->full_state(m, y, q, qd, FPM_WITHOUT_ANGLES, err);
  if (st == FPM_OK) st = fpm_reference_at(m, t, &ctx->ref, err);
  if (st == FPM_OK)
    fpm_servo_eval_clamped(m, ctx->ref.rho, ctx->ref.rhod, q, qd, y + ctx->nmech, ctx->hold, lock,
                           u, NULL);
  return st;
}

/* The full state and the inputs at (t, y) with the run's clamps' pattern
 * and hold, kept for the next caller at the same (t, y): CVODES evaluates
 * the quadratures and the root functions both at the end of every step.
 * The entry is dropped where the pattern or the hold change (reinit_here,
 * restart). */
static const fpm_step_inputs *step_inputs(fpm_sim *s, double t, const double *y, fpm_error *err)
{
  fpm_step_inputs *c = &s->at_step;
  if (fpm_at_is(&c->at, t, y, s->ny)) return c;
  c->at.valid = 0;
  if (state_inputs(s, t, y, &s->lock, c->q, c->qd, &c->u, err) != FPM_OK) return NULL;
  fpm_at_set(&c->at, t, y, s->ny);
  return c;
}

static int quad_rhs(sunrealtype t, N_Vector yv, N_Vector qdot, void *ud)
{
  fpm_rhs_ctx *ctx = ud;
  const fpm_model *m = ctx->m;
  double e[3];
  fpm_error err;
  const fpm_step_inputs *in = step_inputs(ctx->sim, t, N_VGetArrayPointer(yv), &err);
  if (!in) return fpm_rhs_fail(ctx, t, &err);
  const double *q = in->q, *qd = in->qd;
  const fpm_inputs u = in->u;
  fpm_tracking_error(m, t, q + 6, NULL, e, NULL);
  NV_Ith_S(qdot, FPM_QUAD_WORK) = fpm_model_input_power(m, &u, qd);
  if (m->sv.friction) NV_Ith_S(qdot, FPM_QUAD_RAIL) = fpm_model_rail_power(m, &u, qd);
  double e2 = e[0] * e[0] + e[1] * e[1] + m->R * m->R * e[2] * e[2];
  NV_Ith_S(qdot, FPM_QUAD_ERR2) = e2;
  NV_Ith_S(qdot, FPM_QUAD_ITSE) = t * e2 / (m->p.settle_band * m->p.settle_band);
  return 0;
}

/* command ∓ limit of the clamps that can switch, two per chain from g[0]:
 * the PZT voltage's and, for the continuous controller, the drive force's
 * (their commands are smooth; the clamped values are not).  One root per
 * limit, so that a command that crosses from one limit to the other within
 * a step shows both crossings. */
static int clamp_roots(fpm_sim *s, double t, const double *y, double *g)
{
  const fpm_model *m = s->m;
  fpm_error err;
  const fpm_step_inputs *in = step_inputs(s, t, y, &err);
  if (!in) return fpm_rhs_fail(&s->ctx, t, &err);
  const fpm_inputs u = in->u;
  int k = 0;
  for (int i = 0; s->clamp_v && i < 3; i++) {
    g[k++] = u.V_cmd[i] - m->p.v_max;
    g[k++] = u.V_cmd[i] + m->p.v_max;
  }
  for (int i = 0; s->clamp_f && i < 3; i++) {
    g[k++] = u.F_cmd[i] - m->p.force_max;
    g[k++] = u.F_cmd[i] + m->p.force_max;
  }
  return 0;
}

/* Roots of band² − e_k², k = x, y, R·φ: the settling-band crossings; with
 * sensitivities also ė_k, the extrema of the errors (to tell whether the
 * settling time is differentiable); then the clamp switches. */
static int run_roots(sunrealtype t, N_Vector yv, sunrealtype *g, void *ud)
{
  fpm_rhs_ctx *ctx = ud;
  const fpm_model *m = ctx->m;
  const double *y = N_VGetArrayPointer(yv);
  int off = ctx->ops->plat_offset;
  double e[3], ed[3], b2 = m->p.settle_band * m->p.settle_band;
  fpm_tracking_error(m, t, y + off, y + fpm_plat_rate_offset(ctx), e, ed);
  g[0] = b2 - e[0] * e[0];
  g[1] = b2 - e[1] * e[1];
  g[2] = b2 - m->R * m->R * e[2] * e[2];
  if (ctx->ns > 0) {
    g[3] = ed[0];
    g[4] = ed[1];
    g[5] = m->R * ed[2];
  }
  fpm_sim *s = ctx->sim;
  return s->root_clamp < s->nroots ? clamp_roots(s, t, y, g + s->root_clamp) : 0;
}

/* ---- set-up ------------------------------------------------------------ */

/* The name of a CVODES return flag, in buf: CVodeGetReturnFlagName
 * allocates its answer (SUNDIALS 6), so it is copied and freed here. */
static const char *flag_name(int flag, char buf[64])
{
  char *name = CVodeGetReturnFlagName(flag);
  snprintf(buf, 64, "%s", name ? name : "unknown flag");
  free(name);
  return buf;
}

fpm_status fpm_cv_check(int flag, const char *what, fpm_error *err)
{
  char name[64];
  if (flag >= 0) return FPM_OK;
  return fpm_error_set(err, FPM_ERR_INTEGRATOR, -1, 0, "CVODES %s failed: %s", what,
                       flag_name(flag, name));
}

/* Keep CVODES's messages for our error report instead of printing them. */
static void cv_error_handler(int code, const char *module, const char *function, char *msg,
                             void *ud)
{
  fpm_sim *s = ud;
  (void)code;
  (void)module;
  (void)function;
  snprintf(s->cv_msg, sizeof s->cv_msg, "%s", msg);
}

/* simulation.atol is in the units of the mechanical states (m, rad, m/s,
 * rad/s).  The controller states (docs/servo.md) get it in theirs: x_f [m]
 * as is; I [m s] times t_f; the Padé and current-loop states [N] times
 * max(k_p, 1 N/m), the force of that position error; V [V] times
 * max(k_f, 1 V s/m)/t_f, the voltage of that slope rate. */
static fpm_status tolerances(fpm_sim *s, fpm_error *err)
{
  const fpm_params *p = &s->m->p;
  const fpm_servo_layout *L = &s->m->sv;
  if (L->nx == 0)
    return fpm_cv_check(CVodeSStolerances(s->cv, p->rtol, p->atol), "tolerances", err);
  s->atol = N_VNew_Serial(s->ny, s->sunctx);
  if (!s->atol) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  double *a = N_VGetArrayPointer(s->atol);
  const int nm = s->ctx.nmech;
  for (int k = 0; k < nm; k++)
    a[k] = p->atol;
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < L->nx; k++) {
      double f = fmax(p->kp, 1.0);
      if (k == L->xf)
        f = 1.0;
      else if (k == L->integ)
        f = p->duration;
      else if (k == L->V)
        f = fmax(p->kf, 1.0) / p->duration;
      a[nm + i * L->nx + k] = p->atol * f;
    }
  return fpm_cv_check(CVodeSVtolerances(s->cv, p->rtol, s->atol), "tolerances", err);
}

static fpm_status setup_cvodes(fpm_sim *s, fpm_error *err)
{
  const fpm_params *p = &s->m->p;
  fpm_status st;
  if (SUNContext_Create(NULL, &s->sunctx) != 0)
    return fpm_error_set(err, FPM_ERR_INTEGRATOR, -1, 0, "SUNContext_Create failed");
  s->y = N_VNew_Serial(s->ny, s->sunctx);
  s->yq = N_VNew_Serial(s->nquad, s->sunctx);
  s->cv = CVodeCreate(CV_BDF, s->sunctx);
  if (!s->y || !s->yq || !s->cv)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory creating CVODES");
  /* Fused vector operations (CVODES then updates all sensitivity vectors
   * in one call per operation instead of one call per vector), compiled
   * here (vector.c). */
  fpm_vector_fast(s->y);
  fpm_vector_fast(s->yq);
  CVodeSetErrHandlerFn(s->cv, cv_error_handler, s);
  st = s->ops->initial(s->m, N_VGetArrayPointer(s->y), err);
  if (st != FPM_OK) return st;
  N_VConst(0.0, s->yq);
  if ((st = fpm_cv_check(CVodeInit(s->cv, s->ops->rhs, 0.0, s->y), "CVodeInit", err)) ||
      (st = tolerances(s, err)) ||
      (st = fpm_cv_check(CVodeSetUserData(s->cv, &s->ctx), "user data", err)) ||
      (st = fpm_cv_check(CVodeSetMaxNumSteps(s->cv, p->max_steps), "max steps", err)))
    return st;
  /* The analytic Jacobian, and the Newton systems solved with its
   * kinematic rows eliminated (newton.c). */
  s->A = SUNDenseMatrix(s->ny, s->ny, s->sunctx);
  s->ctx.jac_saved = SUNDenseMatrix(s->ny, s->ny, s->sunctx);
  s->LS = s->A ? fpm_newton_solver(s->y, s->ctx.nmech / 2, s->sunctx) : NULL;
  if (!s->LS || !s->ctx.jac_saved)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory creating the linear solver");
  if ((st = fpm_cv_check(CVodeSetLinearSolver(s->cv, s->LS, s->A), "linear solver", err)) ||
      (st = fpm_cv_check(CVodeSetLinSysFn(s->cv, fpm_newton_linsys), "linear system", err)) ||
      (st = fpm_cv_check(CVodeQuadInit(s->cv, quad_rhs, s->yq), "quadrature", err)) ||
      (st = fpm_cv_check(CVodeQuadSStolerances(s->cv, p->rtol, p->atol), "quad tolerances", err)) ||
      (st = fpm_cv_check(CVodeSetQuadErrCon(s->cv, SUNTRUE), "quad error control", err)))
    return st;
  if (s->ops->project &&
      (st = fpm_cv_check(CVodeSetProjFn(s->cv, s->ops->project), "projection", err)))
    return st;
  return FPM_OK;
}

fpm_status fpm_sim_create(const fpm_model *m, fpm_sim **out, fpm_error *err)
{
  *out = NULL;
  fpm_sim *s = calloc(1, sizeof *s);
  if (!s) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  s->m = m;
  s->ops = m->p.formulation == FPM_FORM_MULTIPLIERS ? &fpm_multipliers_ops : &fpm_embedded_ops;
  s->nquad = FPM_NQUAD + fpm_model_has_rail_forces(m);
  fpm_status st = fpm_rhs_ctx_init(&s->ctx, m, s->ops, err);
  s->ny = s->ctx.ny;
  s->ctx.sim = s;
  s->ctx.lock = &s->lock;
  s->clamp_v = m->p.pzt_enabled && m->p.saturate;
  s->clamp_f = !m->p.force_unlimited && !m->sv.sampled;
  if (st == FPM_OK && (!(m->p.output_dt > 0.0) || m->p.horizon / m->p.output_dt > FPM_MAX_SAMPLES))
    st = fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                       "output_dt = %g s over a horizon of %g s gives more than %d samples",
                       m->p.output_dt, m->p.horizon, FPM_MAX_SAMPLES);
  if (st == FPM_OK && m->sv.sampled && (st = fpm_sampler_create(m, &s->smp, err)) == FPM_OK)
    s->ctx.hold = fpm_sampler_hold(s->smp);
  if (st == FPM_OK) st = fpm_samples_columns(s, err);
  if (st == FPM_OK) st = setup_cvodes(s, err);
  if (st != FPM_OK) {
    fpm_sim_free(s);
    return st;
  }
  *out = s;
  return FPM_OK;
}

void fpm_sim_free(fpm_sim *s)
{
  if (!s) return;
  if (s->cv) CVodeFree(&s->cv);
  if (s->LS) SUNLinSolFree(s->LS);
  if (s->A) SUNMatDestroy(s->A);
  if (s->ctx.jac_saved) SUNMatDestroy(s->ctx.jac_saved);
  if (s->y) N_VDestroy(s->y);
  if (s->atol) N_VDestroy(s->atol);
  if (s->yq) N_VDestroy(s->yq);
  if (s->sunctx) SUNContext_Free(&s->sunctx);
  for (int k = 0; s->colnames && k < s->ncols; k++)
    free(s->colnames[k]);
  free(s->colnames);
  free(s->rows);
  fpm_samples_free(s);
  fpm_sens_free(s);
  fpm_sampler_free(s->smp);
  fpm_rhs_ctx_free(&s->ctx);
  free(s);
}

/* ---- the run ----------------------------------------------------------- */

/* What a CVODES failure means for a user, and which setting to look at. */
static const char *failure_hint(int flag)
{
  switch (flag) {
  case CV_TOO_MUCH_WORK:
    return "more than simulation.max_steps steps between two output samples; "
           "raise simulation.max_steps or loosen simulation.rtol/atol";
  case CV_TOO_MUCH_ACC: return "simulation.rtol/atol are below what double precision can deliver";
  case CV_ERR_FAILURE:
  case CV_CONV_FAILURE:
    return "the step size fell to its minimum: the motion may be growing without bound "
           "(check the closed loop with `flexpm modes`) or the tolerances are too tight";
  default: return "see the CVODES message";
  }
}

static fpm_status integrator_failure(fpm_sim *s, int flag, double t, fpm_error *err)
{
  char name[64];
  if (s->ctx.failed) {
    /* A model failure (no IK root, singular Jacobian) caused it. */
    *err = s->ctx.err;
    size_t len = strlen(err->msg);
    snprintf(err->msg + len, sizeof err->msg - len, "; the integrator stopped (%s) at t = %.9g s",
             flag_name(flag, name), t);
    return err->status;
  }
  return fpm_error_set(err, FPM_ERR_INTEGRATOR, t, 0,
                       "the integrator failed at t = %.9g s with %s: %s (CVODES: %s)", t,
                       flag_name(flag, name), failure_hint(flag), s->cv_msg);
}

static void collect_stats(fpm_sim *s)
{
  fpm_sim_stats *st = &s->stats, *b = &s->stats_base;
  CVodeGetNumSteps(s->cv, &st->steps);
  CVodeGetNumRhsEvals(s->cv, &st->rhs_evals);
  CVodeGetNumJacEvals(s->cv, &st->jac_evals);
  CVodeGetNumLinSolvSetups(s->cv, &st->lin_setups);
  CVodeGetNumErrTestFails(s->cv, &st->err_test_fails);
  CVodeGetNumNonlinSolvConvFails(s->cv, &st->nonlin_conv_fails);
  CVodeGetLastOrder(s->cv, &st->last_order);
  CVodeGetLastStep(s->cv, &st->last_step);
  if (s->ops->project) CVodeGetNumProjEvals(s->cv, &st->proj_evals);
  /* the counts of the runs before the sampled controller's restarts */
  st->steps += b->steps;
  st->rhs_evals += b->rhs_evals;
  st->jac_evals += b->jac_evals;
  st->lin_setups += b->lin_setups;
  st->err_test_fails += b->err_test_fails;
  st->nonlin_conv_fails += b->nonlin_conv_fails;
  st->proj_evals += b->proj_evals;
}

void fpm_sim_set_fresh_jacobian_at_restart(fpm_sim *s, int on)
{
  s->fresh_restart_jac = on != 0;
}

/* Restart CVODES at t from the current state, quadratures and
 * sensitivities: the right-hand side changes there (a sampled command, a
 * clamp that engages or lets go), and no step's history may span that.
 * The Jacobian of before stays for the first Newton set-up after it
 * (keep_jac, newton.c): at the restart's first tiny steps M = I − γJ
 * hardly depends on J. */
static fpm_status reinit_here(fpm_sim *s, double t, fpm_error *err)
{
  fpm_status st;
  s->ctx.work_at.valid = 0;
  s->at_step.at.valid = 0; /* the pattern or the hold changes here */
  if (t > 0.0) {
    sunrealtype tq;
    CVodeGetQuad(s->cv, &tq, s->yq);
    long roots = s->stats.root_events, switches = s->stats.clamp_switches;
    collect_stats(s); /* CVodeReInit zeroes CVODES's counters */
    s->stats_base = s->stats;
    s->stats.root_events = roots;
    s->stats.clamp_switches = switches;
    if (s->sens) fpm_sens_save(s);
  }
  /* After t = 0 the run's first step has made a Jacobian to keep. */
  s->ctx.keep_jac = t > 0.0 && !s->fresh_restart_jac;
  if ((st = fpm_cv_check(CVodeReInit(s->cv, t, s->y), "CVodeReInit", err)) ||
      (st = fpm_cv_check(CVodeQuadReInit(s->cv, s->yq), "CVodeQuadReInit", err)))
    return st;
  return s->sens && t > 0.0 ? fpm_sens_reinit(s, err) : FPM_OK;
}

/* The side of a clamp after its roots (command − limit, command + limit)
 * crossed in the directions up, lo (CVODES's root directions, 0: none):
 * up through +limit engages at +1, down through −limit at −1, and back
 * the other way lets go. */
static int clamp_side(int side, int up, int lo)
{
  if (up) side = up > 0 ? 1 : 0;
  if (lo) side = lo < 0 ? -1 : side < 0 ? 0 : side;
  return side;
}

/* A clamp engaged or let go at t (dir: CVODES's root directions of the
 * clamp roots, in the order of clamp_roots): the new pattern, and a
 * restart.  The run is continuous there (the clamped value equals the
 * command), so the sensitivities carry over unchanged. */
static fpm_status clamp_switch(fpm_sim *s, double t, const int *dir, fpm_error *err)
{
  int k = 0;
  for (int i = 0; s->clamp_v && i < 3; i++, k += 2)
    s->lock.V[i] = clamp_side(s->lock.V[i], dir[k], dir[k + 1]);
  for (int i = 0; s->clamp_f && i < 3; i++, k += 2)
    s->lock.F[i] = clamp_side(s->lock.F[i], dir[k], dir[k + 1]);
  s->stats.clamp_switches++;
  return reinit_here(s, t, err);
}

/* Advance to tout, handling roots on the way: band crossings, error
 * extrema and clamp switches. */
static fpm_status advance_to(fpm_sim *s, double tout, fpm_error *err)
{
  /* CVode may return early: at a band crossing (a root), or at the stop
   * time t_f when that was reached by a CV_NORMAL return one call before
   * (SUNDIALS 6.4 then reports CV_TSTOP_RETURN on the next call). */
  sunrealtype t = -1.0, tprev = -2.0;
  for (int stalls = 0;;) {
    int flag = CVode(s->cv, tout, s->y, &t, CV_NORMAL);
    if (flag < 0) return integrator_failure(s, flag, t, err);
    if (flag == CV_ROOT_RETURN) {
      int dir[FPM_MAX_ROOTS] = {0}, band = 0, clamp = 0;
      CVodeGetRootInfo(s->cv, dir);
      for (int k = 0; k < s->nroots; k++)
        *(k < s->root_clamp ? &band : &clamp) |= dir[k] != 0;
      if (band) {
        fpm_samples_band(s, t, dir);
        s->stats.root_events++;
      }
      fpm_status st = clamp ? clamp_switch(s, t, dir + s->root_clamp, err) : FPM_OK;
      if (st != FPM_OK) return st;
    }
    if (t >= tout - 1e-12 * fabs(tout)) return FPM_OK;
    if (t <= tprev && ++stalls > 3) {
      char name[64];
      return fpm_error_set(err, FPM_ERR_INTEGRATOR, t, 0,
                           "CVODES made no progress at t = %.9g s (flag %s)", t,
                           flag_name(flag, name));
    }
    tprev = t;
  }
}

/* The sampled controller's events at t; where the hold changes the
 * right-hand side jumps, so CVODES restarts there from the current state
 * and quadratures (docs/servo.md §4). */
static fpm_status sampled_events(fpm_sim *s, double t, fpm_error *err)
{
  int changed = 0;
  fpm_status st =
    fpm_sampler_events(s->smp, s->m, s->ops, t, N_VGetArrayPointer(s->y), &changed, err);
  return st != FPM_OK || !changed ? st : reinit_here(s, t, err);
}

/* Advance to tout; with the sampled controller, event by event, never
 * stepping across one. */
static fpm_status advance(fpm_sim *s, double tout, fpm_error *err)
{
  if (!s->smp) return advance_to(s, tout, err);
  /* An event within a few ulps of tout is at tout: CVODES cannot step
   * across such a gap. */
  const double eps = fpm_sampler_same_instant(s->smp);
  sunrealtype tcur = 0.0;
  CVodeGetCurrentTime(s->cv, &tcur);
  if (tout <= tcur + eps) return FPM_OK; /* already there (an event a few ulps past tout) */
  for (;;) {
    double te = fpm_sampler_next(s->smp), stop = te < tout - eps ? te : tout;
    fpm_status st = fpm_cv_check(CVodeSetStopTime(s->cv, stop), "stop time", err);
    if (st == FPM_OK) st = advance_to(s, stop, err);
    if (st != FPM_OK || te > tout + eps) return st;
    if ((st = sampled_events(s, stop, err)) != FPM_OK || stop == tout) return st;
  }
}

/* Back to the initial state, so that a sim can be run repeatedly. */
static fpm_status restart(fpm_sim *s, fpm_error *err)
{
  fpm_status st = s->ops->initial(s->m, N_VGetArrayPointer(s->y), err);
  if (st != FPM_OK) return st;
  N_VConst(0.0, s->yq);
  s->at_step.at.valid = 0;
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX];
  fpm_inputs u;
  if ((st = state_inputs(s, 0.0, N_VGetArrayPointer(s->y), NULL, q, qd, &u, err)) != FPM_OK)
    return st;
  fpm_clamps_of(s->m, &u, &s->lock);
  s->root_clamp = s->sens ? 6 : 3;
  s->nroots = s->root_clamp + 6 * (s->clamp_v + s->clamp_f);
  if ((st = fpm_cv_check(CVodeReInit(s->cv, 0.0, s->y), "CVodeReInit", err)) ||
      (st = fpm_cv_check(CVodeQuadReInit(s->cv, s->yq), "CVodeQuadReInit", err)) ||
      (st = fpm_cv_check(CVodeRootInit(s->cv, s->nroots, run_roots), "root finding", err)))
    return st;
  s->ctx.failed = 0;
  s->ctx.keep_jac = 0; /* a run makes its own first Jacobian */
  s->nrows = 0;
  memset(&s->sum, 0, sizeof s->sum);
  memset(&s->stats, 0, sizeof s->stats);
  memset(&s->stats_base, 0, sizeof s->stats_base);
  s->sum.band = s->m->p.settle_band;
  fpm_settling_init(&s->settle, s->m->p.settle_band);
  fpm_peaks_init(&s->peaks, s->m, fpm_sim_sens_nparams(s));
  memset(s->metrics, 0, sizeof s->metrics);
  if (s->smp) {
    fpm_sampler_reset(s->smp);
    s->ctx.work_at.valid = 0;
    if ((st = sampled_events(s, 0.0, err)) != FPM_OK) /* the sample at t = 0 */
      return st;
  }
  return s->sens ? fpm_sens_restart(s, err) : FPM_OK;
}

static void exactly_zero(fpm_metric *M, const char *why)
{
  M->defined = 1;
  M->value = M->exact_max = 0.0;
  snprintf(M->note, sizeof M->note, "%s", why);
}

/* The metrics of a finished run (values; gradients come from the sens layer). */
static void metric_values(fpm_sim *s)
{
  const fpm_params *p = &s->m->p;
  fpm_metric *M = s->metrics;
  M[FPM_M_SETTLING_TIME].defined = s->sum.settled;
  M[FPM_M_SETTLING_TIME].value = s->sum.settled ? s->sum.settling_time : 0.0;
  if (!s->sum.settled)
    snprintf(M[FPM_M_SETTLING_TIME].note, sizeof M[0].note,
             "not settled within the band by the horizon");
  M[FPM_M_RESIDUAL_RMS].defined = 1;
  M[FPM_M_RESIDUAL_RMS].value = s->sum.residual_rms;
  M[FPM_M_SETTLING_SURROGATE].defined = 1;
  M[FPM_M_SETTLING_SURROGATE].value = NV_Ith_S(s->yq, FPM_QUAD_ITSE) / p->horizon;
  for (int pk = 0; pk < FPM_NPEAKS; pk++) {
    const fpm_ks *k = &s->peaks.ks[pk];
    int id = fpm_peak_metric[pk];
    M[id].defined = k->n > 0;
    M[id].value = fpm_ks_value(k);
    M[id].exact_max = k->max;
  }
  /* Quantities that are zero by construction: no aggregate overestimate. */
  if (!p->pzt_enabled) exactly_zero(&M[FPM_M_PEAK_VOLTAGE], "PZT feedback off");
  if (p->modes == 0) {
    exactly_zero(&M[FPM_M_PEAK_STRESS], "rigid links (r = 0)");
    exactly_zero(&M[FPM_M_PEAK_DEFLECTION], "rigid links (r = 0)");
  }
  fpm_metric_moving_mass(s->m, NULL, 0, &M[FPM_M_MOVING_MASS]);
  for (int j = 0; j < FPM_MAX_MODES; j++)
    fpm_metric_eq34(s->m, j + 1, NULL, 0, &M[FPM_M_EQ34_MARGIN + j]);
}

fpm_status fpm_sim_run(fpm_sim *s, fpm_error *err)
{
  const fpm_params *p = &s->m->p;
  fpm_error local;
  if (!err) err = &local;
  fpm_error_clear(err);
  fpm_status st = restart(s, err);
  if (st == FPM_OK) st = fpm_samples_begin(s, err);
  if (st == FPM_OK) st = fpm_samples_record(s, 0.0, N_VGetArrayPointer(s->y), err);
  int tf_done = 0;
  for (long k = 1; st == FPM_OK; k++) {
    double tout = k * p->output_dt;
    if (tout > p->horizon - 1e-6 * p->output_dt) tout = p->horizon;
    if (!tf_done && tout >= p->duration) {
      /* Stop exactly at the end of the move: the reference jerk jumps
       * there, and the residual-vibration integral starts there. */
      CVodeSetStopTime(s->cv, p->duration);
      st = advance(s, p->duration, err);
      if (st != FPM_OK) break;
      sunrealtype tq;
      CVodeGetQuad(s->cv, &tq, s->yq);
      for (int q = 0; q < FPM_NQUAD; q++)
        s->quad_at_tf[q] = NV_Ith_S(s->yq, q);
      if (s->sens) fpm_sens_at_tf(s);
      tf_done = 1;
    }
    st = advance(s, tout, err);
    if (st == FPM_OK) st = fpm_samples_record(s, tout, N_VGetArrayPointer(s->y), err);
    if (tout >= p->horizon) break;
  }
  st = fpm_samples_end(s, st, err);
  collect_stats(s);
  if (st != FPM_OK) return st;

  sunrealtype tq;
  CVodeGetQuad(s->cv, &tq, s->yq);
  double span = p->horizon - p->duration;
  s->sum.residual_rms = span > 0.0
    ? sqrt(fmax(0.0, NV_Ith_S(s->yq, FPM_QUAD_ERR2) - s->quad_at_tf[FPM_QUAD_ERR2]) / span)
    : 0.0;
  s->sum.settled = fpm_settling_result(&s->settle, &s->sum.settling_time);
  metric_values(s);
  return s->sens ? fpm_sens_finish(s, err) : FPM_OK;
}

const fpm_metric *fpm_sim_get_metric(const fpm_sim *s, fpm_metric_id id)
{
  return &s->metrics[id];
}

int fpm_sim_ncols(const fpm_sim *s)
{
  return s->ncols;
}
const char *fpm_sim_colname(const fpm_sim *s, int c)
{
  return s->colnames[c];
}
int fpm_sim_nrows(const fpm_sim *s)
{
  return s->nrows;
}
const double *fpm_sim_row(const fpm_sim *s, int k)
{
  return s->rows + (size_t)k * s->ncols;
}
const fpm_summary *fpm_sim_get_summary(const fpm_sim *s)
{
  return &s->sum;
}
const fpm_sim_stats *fpm_sim_get_stats(const fpm_sim *s)
{
  return &s->stats;
}

int fpm_sim_col(const fpm_sim *s, const char *name)
{
  for (int c = 0; c < s->ncols; c++)
    if (strcmp(s->colnames[c], name) == 0) return c;
  return -1;
}
