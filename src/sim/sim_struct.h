/* sim_struct.h — internal: the fpm_sim object, shared by the CVODES
 * driver (driver.c) and the sensitivity run (sensitivity.c). */
#ifndef FPM_SIM_STRUCT_H
#define FPM_SIM_STRUCT_H

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "flexpm/peaks.h"
#include "flexpm/settling.h"
#include "sim_impl.h"

/* Quadratures: input work ∫P dt, ∫ |e|² dt (e = (e_x, e_y, R e_φ)) and
 * ∫ t |e|²/band² dt. */
enum { FPM_QUAD_WORK, FPM_QUAD_ERR2, FPM_QUAD_ITSE, FPM_NQUAD };
/* With rail friction or drag (docs/servo.md §2), a fourth: their work. */
enum { FPM_QUAD_RAIL = FPM_NQUAD };

typedef struct fpm_sens_state fpm_sens_state;

/* The full state and inputs at one (t, y) (driver.c's step_inputs). */
typedef struct {
  fpm_at at; /* where q, qd and u were evaluated */
  double q[FPM_NQ_MAX], qd[FPM_NQ_MAX];
  fpm_inputs u;
} fpm_step_inputs;
typedef struct fpm_sample_thread fpm_sample_thread;

#define FPM_MAX_ROOTS 18 /* the most root functions of a run (nroots) */

struct fpm_sim {
  const fpm_model *m;
  const fpm_formulation_ops *ops;
  fpm_rhs_ctx ctx;
  SUNContext sunctx;
  void *cv;
  N_Vector y, yq;
  N_Vector atol; /* per-state absolute tolerances, with controller states */
  SUNMatrix A;
  SUNLinearSolver LS;
  int ny;
  int nquad;  /* FPM_NQUAD, + 1 with rail forces */
  int nroots; /* 3 band crossings, + 3 error extrema with sensitivities,
                          * + 6 voltage and 6 force clamp switches where they can
                          * occur (clamp_v, clamp_f), from root_clamp on */
  int clamp_v, clamp_f, root_clamp;
  fpm_clamps lock;         /* the clamps' pattern since the last switch */
  fpm_step_inputs at_step; /* of the last quadrature or root evaluation */
  /* output table */
  int ncols;
  char **colnames;
  double *rows;
  int nrows, cap;
  int sample_thread;      /* fpm_sim_set_sample_thread */
  int fresh_restart_jac;  /* fpm_sim_set_fresh_jacobian_at_restart */
  int thr_running;        /* the samples of this run are on the worker */
  fpm_sample_thread *thr; /* samples.c, made on the first run that asks */
  fpm_row_sink sink;      /* fpm_sim_set_row_sink */
  double *yS_own;         /* the integrating thread's capture of the sensitivities */
  int yS_len;
  void *sink_ctx;
  fpm_summary sum;
  fpm_sim_stats stats;
  fpm_sim_stats stats_base; /* counts before the last CVodeReInit (sampled controller) */
  fpm_settling settle;
  fpm_peaks peaks;
  double quad_at_tf[FPM_NQUAD + 1];
  fpm_metric metrics[FPM_NMETRICS];
  fpm_sens_state *sens;    /* NULL without sensitivities */
  struct fpm_sampler *smp; /* the sampled controller (docs/servo.md §4), or NULL */
  char cv_msg[256];        /* CVODES's own last error message */
};

/* The output table (samples.c): its columns, made once at creation. */
fpm_status fpm_samples_columns(fpm_sim *s, fpm_error *err);
/* At the start of a run (after its reset), the worker if one was asked
 * for; fpm_samples_end, at its end (st: the run's status) joins it and
 * returns the first failure in t, the run's or a sample's. */
fpm_status fpm_samples_begin(fpm_sim *s, fpm_error *err);
fpm_status fpm_samples_end(fpm_sim *s, fpm_status st, fpm_error *err);
/* The sample at output time t of the state y, now or on the worker; a
 * sample that failed on the worker is returned, the worker joined, at the
 * next one. */
fpm_status fpm_samples_record(fpm_sim *s, double t, const double *y, fpm_error *err);
/* A root of the settling band's functions at t, dir as CVodeGetRootInfo
 * gives it (the crossings, and with sensitivities the error extrema):
 * fpm_settling_event and fpm_sens_on_root, in order with the samples. */
void fpm_samples_band(fpm_sim *s, double t, const int *dir);
void fpm_samples_free(fpm_sim *s);

/* Platform tracking error e = X_d − X_p (Eq. 35) and its rate. */
void fpm_tracking_error(const fpm_model *m, double t, const double *Xp, const double *Xpd,
                        double e[3], double edot[3]);

/* Map a CVODES return flag to an fpm_status with a message. */
fpm_status fpm_cv_check(int flag, const char *what, fpm_error *err);

#endif
