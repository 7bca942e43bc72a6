/* flexpm/sim.h — time integration of the model with CVODES (BDF, dense
 * direct solver), in one of two formulations that share the model's terms:
 *
 *  - FPM_FORM_EMBEDDED: independent coordinates z = (x_p, y_p, φ, η); ρ and
 *    β from the closed form of Eq. (7) and the velocity transformation
 *    q̇ = T(q) ż.  Constraints hold to rounding by construction.
 *  - FPM_FORM_MULTIPLIERS: all of q with the multipliers of Eq. (18), the
 *    acceleration-level constraint (index 1), optional Baumgarte terms and a
 *    CVODES projection of (q, q̇) onto Γ = 0, G q̇ = 0 after every step.
 *
 * The run samples the state every output_dt into a table (column names
 * from fpm_sim_colname) and computes the summary metrics on the way:
 * settling time from CVODES root finding on the band crossings, residual
 * vibration and input work as CVODES quadratures.
 */
#ifndef FLEXPM_SIM_H
#define FLEXPM_SIM_H

#include "flexpm/model.h"
#include "flexpm/metrics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_sim fpm_sim;

typedef struct {
  long steps, rhs_evals, jac_evals, lin_setups;
  long err_test_fails, nonlin_conv_fails, proj_evals, root_events;
  long clamp_switches; /* restarts where a clamp engaged or let go */
  int last_order;
  double last_step;
} fpm_sim_stats;

typedef struct {
  int settled;               /* 1 if within the band from settling_time to the horizon */
  double settling_time;      /* [s], meaningful when settled */
  double band;               /* [m] */
  double residual_rms;       /* RMS of (e_x, e_y, R e_φ) over [t_f, horizon] [m] */
  double max_abs_w;          /* tip deflection [m] */
  double max_abs_V;          /* PZT voltage [V] */
  double max_abs_F;          /* actuator force [N] */
  int voltage_saturated;     /* 1 if any output sample had |V| = v_max */
  int force_saturated;       /* 1 if any output sample had the force command clamped */
  double max_constraint_pos; /* max |Γ| over the samples [m] */
  double max_constraint_vel; /* max |G q̇| over the samples [m/s] */
  double energy_initial;     /* T + V at t = 0 [J] */
  double max_energy_balance; /* max |T + V − E0 − ∫P dt| over the samples [J] */
} fpm_summary;

/* Prepare a simulation of model m (not copied: it must outlive the sim). */
fpm_status fpm_sim_create(const fpm_model *m, fpm_sim **out, fpm_error *err);
void fpm_sim_free(fpm_sim *s);

/* Integrate from rest at the home pose (with η(0) = params.eta0) to the
 * horizon.  On failure the error says what happened, at which t and, where
 * it applies, in which chain; the rows sampled so far stay readable. */
fpm_status fpm_sim_run(fpm_sim *s, fpm_error *err);

/* Make the output samples of the following runs (with sensitivities,
 * their gradient terms too) on a second thread, beside the integration; a
 * process that may run on one CPU only keeps them on the calling thread.
 * The results are the same bits either way; what it buys is the samples'
 * share of a run on a second core. */
void fpm_sim_set_sample_thread(fpm_sim *s, int on);

/* Where a run restarts CVODES at a clamp switch or a change of the held
 * commands, the Newton iteration goes on with the Jacobian made before the
 * restart: CVODES starts again with a tiny step, where M = I − γJ hardly
 * depends on J, and makes a new Jacobian where it would anyway (after 20
 * steps, or where the iteration fails to converge with the one it has).
 * on = 1 makes a new one at every restart instead, as flexpm did before
 * 2026-12-25 (the tests compare the two); the results differ within the
 * integrator's tolerance. */
void fpm_sim_set_fresh_jacobian_at_restart(fpm_sim *s, int on);

/* Hand every row of the output table, as soon as it is made, to
 * sink(ctx, row, ncols), in order of t, on the thread that makes the rows
 * (the sample thread, if set); NULL: none.  A run that fails has fed the
 * rows before its failure. */
typedef void (*fpm_row_sink)(void *ctx, const double *row, int ncols);
void fpm_sim_set_row_sink(fpm_sim *s, fpm_row_sink sink, void *ctx);

int fpm_sim_ncols(const fpm_sim *s);
const char *fpm_sim_colname(const fpm_sim *s, int c);
/* Column index by name, or −1. */
int fpm_sim_col(const fpm_sim *s, const char *name);
int fpm_sim_nrows(const fpm_sim *s);
const double *fpm_sim_row(const fpm_sim *s, int k);

const fpm_summary *fpm_sim_get_summary(const fpm_sim *s);
const fpm_sim_stats *fpm_sim_get_stats(const fpm_sim *s);

/* A metric of the last run (value; gradient with sensitivities on). */
const fpm_metric *fpm_sim_get_metric(const fpm_sim *s, fpm_metric_id id);

/* ---- forward sensitivities (CVODES, analytic right-hand side) ---------- */

/* Compute, in every following run, the sensitivities of the state with
 * respect to the n design parameters ids[] (fpm_design_id, distinct), and
 * the gradients of every metric (fpm_metric.grad, in the order of ids).
 * With the multiplier formulation the step projection is replaced by
 * Baumgarte stabilization at max(model.baumgarte, FPM_SENS_BAUMGARTE). */
#define FPM_SENS_BAUMGARTE 1000.0
fpm_status fpm_sim_set_sensitivities(fpm_sim *s, const int *ids, int n, fpm_error *err);

/* Keep the sensitivities of x_p, y_p, φ at every output sample. */
void fpm_sim_record_sensitivities(fpm_sim *s, int on);
/* Rows of the kept sensitivities: t, then for each parameter k
 * d x_p/d p_k, d y_p/d p_k, d φ/d p_k (1 + 3n columns). */
int fpm_sim_sens_nrows(const fpm_sim *s);
const double *fpm_sim_sens_row(const fpm_sim *s, int k);
int fpm_sim_sens_nparams(const fpm_sim *s);
const int *fpm_sim_sens_params(const fpm_sim *s);
/* How many of them CVODES integrates: a parameter that does not move the
 * model (pzt.a1, pzt.a2 and pzt.kf with the PZT off) has zero
 * sensitivities at every t, and is left out (0 without sensitivities). */
int fpm_sim_sens_integrated(const fpm_sim *s);

/* Closed-loop stability at the home pose, as the sensitivities saw it. */
int fpm_sim_sens_stable(const fpm_sim *s, double *zeta_min);

/* ---- linearization about the home pose (flexpm modes) ------------------ */

/* Eigenvalues of the closed loop at most: two per independent coordinate
 * and the controller states (docs/servo.md §5). */
#define FPM_LIN_EIG_MAX (2 * (3 + 3 * FPM_MAX_MODES) + 3 * FPM_SERVO_STATES_MAX)

typedef struct {
  int nmodes;                            /* oscillatory pole pairs */
  double freq_hz[FPM_LIN_EIG_MAX];       /* natural frequency |λ|/2π */
  double damping_ratio[FPM_LIN_EIG_MAX]; /* −Re λ/|λ| */
  int nreal;                             /* real poles */
  double real_poles[FPM_LIN_EIG_MAX];    /* [1/s] */
  int stable;                            /* 1 if no pole has a positive real part */
} fpm_modes;

/* Eigenvalues of the linearization at the home pose, with the sliders locked
 * and inputs off (locked), and with the configured PD and PZT feedback
 * (closed_loop), its controller states included (docs/servo.md §5: the
 * tanh friction left out; a sampled controller by its continuous model
 * with the delay T + 1/(2 f_s)); see linearize.c for the reduction to the
 * independent coordinates. */
fpm_status fpm_linearize_modes(const fpm_model *m, fpm_modes *locked, fpm_modes *closed_loop,
                               fpm_error *err);

/* Closed-loop damping ratios and real poles at the home pose, with their
 * gradients with respect to the np design parameters ids[] (eigenvalue
 * perturbation); oscillatory modes sorted by frequency, real poles by value. */
typedef struct {
  int nmodes;
  double freq_hz[FPM_LIN_EIG_MAX];
  double zeta[FPM_LIN_EIG_MAX];
  double dzeta[FPM_LIN_EIG_MAX][FPM_NDESIGN];
  int nreal;
  double real_pole[FPM_LIN_EIG_MAX]; /* [1/s] */
  double dreal[FPM_LIN_EIG_MAX][FPM_NDESIGN];
  int stable;
  /* Every eigenvalue (conjugates included), sorted by |λ| then Im λ, with
   * its derivatives: a fixed-size list for constraints such as
   * Re λ + ζ_min |λ| ≤ 0, which stay smooth where a pair turns real. */
  int neig;
  double eig_re[FPM_LIN_EIG_MAX], eig_im[FPM_LIN_EIG_MAX];
  double deig_re[FPM_LIN_EIG_MAX][FPM_NDESIGN];
  double deig_im[FPM_LIN_EIG_MAX][FPM_NDESIGN];
} fpm_stability;

fpm_status fpm_stability_margins(const fpm_model *m, const int *ids, int np, fpm_stability *out,
                                 fpm_error *err);

/* The open position loop of one chain (docs/servo.md §5): the links
 * locked, the other two chains closed, chain `chain`'s loop broken where
 * its force acts on its slider; L(jω) from the same linearization at the
 * home pose.  The margins: the phase margin at the (last) gain crossover
 * |L| = 1, the gain margin at the phase crossover ∠L = −180° above it (by
 * how much the gain may rise) and the one below it (by how much it may
 * fall: a PID on a free slider starts below −180°); INFINITY/NAN where
 * there is none. */
typedef struct {
  double gain_crossover_hz, phase_margin_deg;
  double phase_crossover_hz, gain_margin_db;
  double lower_phase_crossover_hz, lower_gain_margin_db;
} fpm_loop_margins;

/* |L| [dB] and ∠L [deg] (unwrapped) at the nf frequencies freq_hz
 * (increasing), and the margins. */
fpm_status fpm_loop_response(const fpm_model *m, int chain, int nf, const double *freq_hz,
                             double *mag_db, double *phase_deg, fpm_loop_margins *mg,
                             fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
