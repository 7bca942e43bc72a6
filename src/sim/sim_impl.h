/* sim_impl.h — what the CVODES driver needs from a formulation.
 *
 * A formulation maps its CVODES state y to the model's full (q, q̇) and
 * supplies the right-hand side y' = f(t, y) (and, for the multipliers, a
 * projection onto the constraint manifold), and for forward sensitivities
 * its own tangents: the sensitivity right-hand side, δ(q, q̇) of a state
 * sensitivity, and the full tangent at an output sample.  The driver
 * (driver.c) and the sensitivity run (sensitivity.c) know nothing else
 * about it: a new formulation is one ops table, in its own files.
 *
 * Sensitivities live inside sim, as CVODES keeps them inside its
 * integrator: they are integrated with the state, by the same CVODES
 * object, from tangents of the formulation's own intermediates, so a
 * separate module would need the sim's internals anyway.
 */
#ifndef FPM_SIM_IMPL_H
#define FPM_SIM_IMPL_H

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_proj.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <nvector/nvector_serial.h>
#include <string.h>

#include "flexpm/metrics.h"
#include "flexpm/sim.h"
#include "flexpm/kernel.h"

#define FPM_NQ_MAX (9 + 3 * FPM_MAX_MODES)
/* A state: the formulation's mechanical part, then the controller states
 * of the three chains (docs/servo.md), 3 · nx of them. */
#define FPM_NXS_MAX (3 * FPM_NX_MAX)
#define FPM_NY_MAX (2 * FPM_NQ_MAX + FPM_NXS_MAX)

/* The slider references ρ_d, ρ̇_d at one t (docs/model.md §3): they depend on
 * t alone, and the Newton iterations, Jacobian columns and quadratures of
 * a step share its t; after the move (and before it) they are the same at
 * every t, and fpm_reference_at keeps them (t is the time they were made). */
typedef struct {
  int valid;
  double t, rho[3], rhod[3];
} fpm_reference;

/* The references at t in r: kept if r holds t already, else computed
 * (fpm_model_desired_sliders).  An r belongs to one model. */
fpm_status fpm_reference_at(const fpm_model *m, double t, fpm_reference *r, fpm_error *e);
/* The same, copied out into rho, rhod. */
fpm_status fpm_reference_copy(const fpm_model *m, double t, fpm_reference *r, double rho[3],
                              double rhod[3], fpm_error *e);

/* The (t, y) at which a kept evaluation was made: the primal workspace's
 * (fpm_rhs_cache_*), the step inputs' (driver.c).  A miss is exact: the
 * same t and the same bits of y. */
typedef struct {
  int valid;
  double t;
  double y[FPM_NY_MAX];
} fpm_at;

static inline int fpm_at_is(const fpm_at *a, double t, const double *y, int ny)
{
  return a->valid && a->t == t && memcmp(a->y, y, sizeof(double) * (size_t)ny) == 0;
}

static inline void fpm_at_set(fpm_at *a, double t, const double *y, int ny)
{
  a->valid = 1;
  a->t = t;
  memcpy(a->y, y, sizeof(double) * (size_t)ny);
}

/* User data of every CVODES callback.  The first model failure inside a
 * callback is kept in err so the driver can report what stopped the run. */
typedef struct fpm_formulation_ops fpm_formulation_ops;

typedef struct {
  const fpm_model *m;
  const fpm_formulation_ops *ops;
  struct fpm_sim *sim; /* the owning run, NULL outside fpm_sim */
  fpm_error err;
  int failed;
  /* The formulation's primal intermediates of the last right-hand side,
   * reused by the sensitivity right-hand side at the same (t, y). */
  void *work;
  fpm_at work_at; /* where work was made (fpm_rhs_cache_set) */
  int ny;
  int nmech; /* the mechanical part of y (ops->nstate) */
  /* The sampled controller's held commands (docs/servo.md §4), NULL when
   * the controller is continuous. */
  const double *hold;
  /* The clamps' pattern between the switches the run locates (driver.c),
   * NULL: from the values. */
  const fpm_clamps *lock;
  /* The last analytic Jacobian (newton.c's linear system function);
   * keep_jac: the next set-up keeps it (set at a restart after t = 0,
   * reinit_here in driver.c; cleared by that set-up). */
  SUNMatrix jac_saved;
  int keep_jac;
  /* The references at the t of the last evaluation, shared by the
   * formulation's primal, the quadratures and the samples. */
  fpm_reference ref;
  /* Sensitivities: the directions of the design parameters CVODES
   * integrates (sensitivity.c leaves out those that do not move the model). */
  int ns;
  fpm_model_dot md[FPM_NDESIGN];
} fpm_rhs_ctx;

/* Set up ctx for model m and formulation ops (allocates the workspace);
 * release with fpm_rhs_ctx_free. */
fpm_status fpm_rhs_ctx_init(fpm_rhs_ctx *ctx, const fpm_model *m, const fpm_formulation_ops *ops,
                            fpm_error *err);
void fpm_rhs_ctx_free(fpm_rhs_ctx *ctx);

/* Mark ctx->work as holding the primal at (t, y). */
void fpm_rhs_cache_set(fpm_rhs_ctx *ctx, double t, const double *y);
/* 1 if ctx->work holds the primal at (t, y).  A miss drops the entry: the
 * caller is about to overwrite the work, and an evaluation that fails half
 * way must not leave it claiming the previous (t, y). */
int fpm_rhs_cache_hit(fpm_rhs_ctx *ctx, double t, const double *y);

struct fpm_formulation_ops {
  const char *name;
  int (*nstate)(const fpm_model *m); /* the mechanical states; y adds 3 · nx */
  int plat_offset;                   /* index of x_p in y */
  fpm_status (*initial)(const fpm_model *m, double *y, fpm_error *err);
  CVRhsFn rhs;
  /* q, q̇ from the state y; FPM_WITHOUT_ANGLES where only a right-hand
   * side reads them (kernel.h) */
  fpm_status (*full_state)(const fpm_model *m, const double *y, double *q, double *qd,
                           fpm_angles angles, fpm_error *err);
  CVProjFn project; /* NULL if the formulation needs none */
  /* The analytic Jacobian ∂f/∂y from the tangents (md fixed); its first
   * nstate/2 rows are [0 I 0] exactly, as the Newton solver of newton.h
   * requires. */
  CVLsJacFn jac;
  /* The constraint forces λ (6) at (t, y), through the primal workspace. */
  fpm_status (*constraint_forces)(fpm_rhs_ctx *ctx, double t, const double *y, double *lambda,
                                  fpm_error *e);
  size_t work_size; /* bytes of the primal workspace kept in fpm_rhs_ctx */
  void (*init_work)(const fpm_model *m, void *work); /* NULL: zeroed is ready */

  /* ---- forward sensitivities ---- */
  CVSensRhsFn sens_rhs; /* all parameters at once */
  /* Called once when sensitivities are switched on, before the first run
   * (the multipliers trade the step projection for Baumgarte terms). */
  void (*sens_prepare)(fpm_rhs_ctx *ctx, void *cvode_mem);
  /* At an output sample, with the primal at (t, y) in work (the driver has
   * just asked for the constraint forces): δq, δq̇ and δλ along sk, md. */
  void (*sample_tangent)(const fpm_model *m, const double *y, const void *work, const double *sk,
                         const fpm_model_dot *md, double *dq, double *dqd, double *dlambda);
};

extern const fpm_formulation_ops fpm_embedded_ops;
extern const fpm_formulation_ops fpm_multipliers_ops;

/* Index of ẋ_p in y (the rates start half-way through the mechanical part). */
static inline int fpm_plat_rate_offset(const fpm_rhs_ctx *ctx)
{
  return ctx->nmech / 2 + ctx->ops->plat_offset;
}

/* Record a failure in a callback; returns the CVODES code (1 recoverable). */
int fpm_rhs_fail(fpm_rhs_ctx *ctx, double t, const fpm_error *e);

/* Initial (q, q̇): home pose at rest, deflections params.eta0. */
fpm_status fpm_initial_coordinates(const fpm_model *m, double *q, double *qd, fpm_error *err);

#endif
