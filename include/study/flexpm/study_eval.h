/* flexpm/study_eval.h — a study's design problem over its cases, as an
 * optimizer problem: one evaluation runs the design evaluation
 * (flexpm/design.h) of every case (every scenario and scatter sample of a
 * robust study; the system alone for a nominal one), aggregates the
 * objectives (the worst case as a KS aggregate, or the mean) with exact
 * gradients, and stacks every case's constraints, one row each (a
 * constraint that does not depend on the move appears once per group of
 * cases that differ only in their move).
 *
 * A nominal study has one case and gives exactly its design evaluation:
 * the same objective, constraints, names and metrics, bit for bit.
 */
#ifndef FLEXPM_STUDY_EVAL_H
#define FLEXPM_STUDY_EVAL_H

#include "flexpm/design.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_study_eval fpm_study_eval;

fpm_status fpm_study_eval_create(const fpm_study *st, fpm_study_eval **out, fpm_error *err);
void fpm_study_eval_free(fpm_study_eval *ev);

/* The optimizer's view (ud = ev, eval = fpm_study_evaluate). */
void fpm_study_eval_problem(fpm_study_eval *ev, fpm_opt_problem *p);

/* One evaluation: FPM_EVAL_OK, or FPM_EVAL_FAILED with the reason (and the
 * case that failed) in fpm_study_eval_error.  A case that fails makes the
 * design fail; the optimizer rejects it and goes on. */
int fpm_study_evaluate(const double *x, double *f, double *grad, double *c, double *cjac, void *ev);
const fpm_error *fpm_study_eval_error(const fpm_study_eval *ev);

/* The rows (fpm_design_eval's accessors, row by row; names carry the case
 * in a robust study: "voltage@x_plus"). */
const char *fpm_study_eval_con_name(const fpm_study_eval *ev, int j);
double fpm_study_eval_con_limit(const fpm_study_eval *ev, int j);
const char *fpm_study_eval_con_key(const fpm_study_eval *ev, int j);
double fpm_study_eval_con_key_value(const fpm_study_eval *ev, int j);
double fpm_study_eval_con_dkey(const fpm_study_eval *ev, int j);
int fpm_study_eval_con_eigenvalue(const fpm_study_eval *ev, int j, double *re, double *im);
int fpm_study_eval_con_case(const fpm_study_eval *ev, int j); /* the case of row j */

int fpm_study_eval_nvars(const fpm_study_eval *ev);
int fpm_study_eval_var(const fpm_study_eval *ev, int k);
/* The study's system with design x: the optimum's design.yaml. */
void fpm_study_eval_params(const fpm_study_eval *ev, const double *x, fpm_params *p);

/* The metrics of the last evaluation, aggregated with the objective's
 * weights (the KS weights of the worst case, 1/S for the mean): what the
 * prices of the active limits are in (a nominal study: its metrics). */
const fpm_metric *fpm_study_eval_metric(const fpm_study_eval *ev, fpm_metric_id id);

/* ---- the cases ----------------------------------------------------------- */

int fpm_study_eval_ncases(const fpm_study_eval *ev);
/* 1 for a robust study (scenarios or a scatter), 0 for a nominal one. */
int fpm_study_eval_robust(const fpm_study_eval *ev);
const char *fpm_study_eval_case_name(const fpm_study_eval *ev, int s);
/* Case s at the last evaluation: its objective, status, metric ID, and
 * its weight in the aggregate. */
double fpm_study_eval_case_f(const fpm_study_eval *ev, int s);
int fpm_study_eval_case_status(const fpm_study_eval *ev, int s);
const fpm_metric *fpm_study_eval_case_metric(const fpm_study_eval *ev, int s, fpm_metric_id id);
double fpm_study_eval_case_weight(const fpm_study_eval *ev, int s);
/* The exact worst objective max_s f_s of the last evaluation and its case. */
double fpm_study_eval_worst(const fpm_study_eval *ev, int *which);

/* ---- the cases elsewhere (MPI, run_mpi.c) -------------------------------- *
 *
 * The evaluation of the cases can be handed to a runner that evaluates
 * each case once (here with fpm_study_eval_case, or in another process
 * whose answer it unpacks with fpm_study_eval_case_unpack); the aggregate is
 * then formed here in the order of the cases, so that the result does not
 * depend on who evaluated what. */
typedef void (*fpm_study_cases_fn)(fpm_study_eval *ev, const double *x, int want_grad, void *ud);
void fpm_study_eval_set_runner(fpm_study_eval *ev, fpm_study_cases_fn fn, void *ud);
/* Whether the cases' simulations may make their samples on a second
 * thread (fpm_design_eval_set_sample_thread; the default, 1). */
void fpm_study_eval_set_sample_thread(fpm_study_eval *ev, int on);
/* Evaluate case s at x here, into its slot: thread-safe for distinct s
 * (each case has its own evaluator). */
void fpm_study_eval_case(fpm_study_eval *ev, int s, const double *x, int want_grad);
/* Case s's slot as doubles (f, status, grad, c, cjac, the metrics' values,
 * flags and gradients) and its error text: the size, and pack / unpack. */
size_t fpm_study_eval_case_size(const fpm_study_eval *ev, int s);
void fpm_study_eval_case_pack(const fpm_study_eval *ev, int s, double *buf, char *msg,
                              size_t msglen);
void fpm_study_eval_case_unpack(fpm_study_eval *ev, int s, const double *buf, const char *msg);

#ifdef __cplusplus
}
#endif
#endif
