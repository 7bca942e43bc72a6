/* plots.h — the report's figures of a move, after the paper's Figs. 4-10:
 * platform error, tip deflections, modal coordinates of link 1, actuator
 * force and PZT voltage, the Eq. (34) sign-condition map, and the
 * optimizer's convergence history.  Each adds one or more figures to a
 * report document. */
#ifndef FPM_REPORT_PLOTS_H
#define FPM_REPORT_PLOTS_H

#include "flexpm/params.h"
#include "doc.h"
#include "trace.h"

/* One run to plot: its samples and its legend label. */
typedef struct {
  const fpm_trace *t;
  const char *label;
} fpm_run_ref;

/* e_x and e_y [µm] with the ±band lines, and e_φ [mrad] (Figs. 4-7). */
fpm_status fpm_plot_errors(fpm_doc *d, const fpm_run_ref *runs, int n, double band, fpm_error *err);
/* Tip deflection of link 1, each run (Fig. 8). */
fpm_status fpm_plot_tip(fpm_doc *d, const fpm_run_ref *runs, int n, fpm_error *err);
/* Modal coordinates of link 1 of one run (Fig. 9). */
fpm_status fpm_plot_modal(fpm_doc *d, const fpm_run_ref *run, fpm_error *err);
/* Actuator force of chain 1 and, if any run has it, the PZT voltage (Fig. 10). */
fpm_status fpm_plot_inputs(fpm_doc *d, const fpm_run_ref *runs, int n, fpm_error *err);
/* Eq. (34) margin along the link for each mode of p, with p's patch. */
fpm_status fpm_plot_eq34(fpm_doc *d, const fpm_params *p, fpm_error *err);
/* The command the current loop of chain 1 tracks (held by a sampled
 * controller: sample_rate > 0) and the force it applies, over t ≤ tmax
 * (docs/servo.md §1, §4); nothing if the run has no Fcmd1 column. */
fpm_status fpm_plot_held_force(fpm_doc *d, const fpm_run_ref *run, double sample_rate, double tmax,
                               fpm_error *err);
/* Bode plot of the open position loop of chain 1 with the links locked,
 * and its margins (fpm_loop_response, docs/servo.md §5). */
fpm_status fpm_plot_loop(fpm_doc *d, const fpm_params *p, fpm_error *err);
/* Objective and largest scaled violation per evaluation; a point is
 * feasible within ctol. */
fpm_status fpm_plot_history(fpm_doc *d, const double *f, const double *viol, int n, double ctol,
                            fpm_error *err);

#endif
