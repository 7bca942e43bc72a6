/* flexpm/design.h — a design problem of the manipulator as an optimizer
 * problem: one evaluation sets the design variables into the system's
 * parameters, runs the simulation with forward sensitivities and the
 * linearization at the home pose, and returns the objective and the
 * constraints (all in the form c_j ≤ 0) with their exact gradients.
 */
#ifndef FLEXPM_DESIGN_H
#define FLEXPM_DESIGN_H

#include "flexpm/opt.h"
#include "flexpm/sim.h"
#include "flexpm/study.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_design_eval fpm_design_eval;

/* Prepare the evaluation of problem pb on the system base (the variables'
 * initial values come from pb or, where it has none, from base). */
fpm_status fpm_design_eval_create(const fpm_params *base, const fpm_problem_def *pb,
                                  fpm_design_eval **out, fpm_error *err);
void fpm_design_eval_free(fpm_design_eval *ev);

/* The optimizer's view: bounds, start, scales and the callback (ud = ev). */
void fpm_design_eval_problem(fpm_design_eval *ev, fpm_opt_problem *p);

int fpm_design_eval_ncons(const fpm_design_eval *ev);
/* Name of constraint j ("eq34_mode_1", "voltage", "stability_eig_3", …). */
const char *fpm_design_eval_con_name(const fpm_design_eval *ev, int j);
/* The limit constraint j compares against and the unit, for reports
 * (c_j = value − limit, or limit − value, as the name says). */
double fpm_design_eval_con_limit(const fpm_design_eval *ev, int j);
/* The problem-file key that sets constraint j's limit
 * ("constraints.voltage_max"; with --set problem.KEY), or NULL for a fixed
 * condition (the Eq. 34 margins), and ∂c_j/∂(the key's value) at the last
 * evaluation: with the constraint's multiplier λ_j, the price
 * ∂f_opt/∂key = λ_j ∂c_j/∂key. */
const char *fpm_design_eval_con_key(const fpm_design_eval *ev, int j);
/* The value of that key in the problem (the limit itself, or the yield
 * strength and the safety factor that make the stress and buckling limits). */
double fpm_design_eval_con_key_value(const fpm_design_eval *ev, int j);
double fpm_design_eval_con_dkey(const fpm_design_eval *ev, int j);

/* One evaluation (the fpm_opt_eval_fn of the problem): FPM_EVAL_OK, or
 * FPM_EVAL_FAILED with the reason in fpm_design_eval_error(ev). */
int fpm_design_evaluate(const double *x, double *f, double *grad, double *c, double *cjac,
                        void *ev);
const fpm_error *fpm_design_eval_error(const fpm_design_eval *ev);

/* Whether an evaluation's simulation may make its output samples on a
 * second thread (fpm_sim_set_sample_thread; the default, 1). */
void fpm_design_eval_set_sample_thread(fpm_design_eval *ev, int on);

/* The design parameter (fpm_design_id) of variable k. */
int fpm_design_eval_var(const fpm_design_eval *ev, int k);

/* 1 and the eigenvalue λ = re + i·im it bounds (at the last evaluation)
 * if constraint j is a stability constraint; 0 otherwise. */
int fpm_design_eval_con_eigenvalue(const fpm_design_eval *ev, int j, double *re, double *im);

/* A scatter of the variables themselves (a tolerance of manufacture): the
 * case evaluated has p_k = factor_k x_k, and the gradients stay with
 * respect to x (NULL: every factor 1, the default). */
void fpm_design_eval_set_factors(fpm_design_eval *ev, const double *factor);

/* How constraint j depends on the case: 0 on the move (the peaks), 1 only
 * on the machine at its home pose (the moving mass, the stability
 * margins), 2 only on the design and the link's modes (the Eq. 34 margins,
 * the patch length).  Cases that agree in what it depends on share it. */
int fpm_design_eval_con_static(const fpm_design_eval *ev, int j);

/* The metrics of the last successful evaluation (values, gradients). */
const fpm_metric *fpm_design_eval_metric(const fpm_design_eval *ev, fpm_metric_id id);

/* The evaluator's state after an evaluation (the metrics with their
 * gradients but not their notes, ∂c/∂key, the eigenvalues) as doubles, to
 * move an evaluation made in one process into another's evaluator of the
 * same case: the size, pack and unpack. */
size_t fpm_design_eval_state_size(const fpm_design_eval *ev);
void fpm_design_eval_state_pack(const fpm_design_eval *ev, double *buf);
void fpm_design_eval_state_unpack(fpm_design_eval *ev, const double *buf);

#ifdef __cplusplus
}
#endif
#endif
