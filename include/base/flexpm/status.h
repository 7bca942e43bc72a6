/* flexpm/status.h — status codes and the error record every stage fills.
 *
 * Every fallible flexpm function returns an fpm_status and, when given a
 * non-NULL fpm_error, writes a human-readable message saying what happened,
 * when (simulation time t) and where (which chain, which config key).
 * There is no global error state.
 */
#ifndef FLEXPM_STATUS_H
#define FLEXPM_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  FPM_OK = 0,
  FPM_ERR_NOMEM,      /* allocation failed */
  FPM_ERR_ARG,        /* invalid argument to a library function */
  FPM_ERR_CONFIG,     /* bad input: config file, key, value, --set */
  FPM_ERR_IO,         /* a file could not be read or written */
  FPM_ERR_NO_IK_ROOT, /* Eq. (7) has no real root for a chain */
  FPM_ERR_STROKE,     /* a slider left its rail */
  FPM_ERR_SINGULAR,   /* constraint Jacobian (or a mass matrix) lost rank */
  FPM_ERR_INTEGRATOR, /* SUNDIALS reported a failure */
  FPM_ERR_NUMERIC     /* NaN/Inf or a failed LAPACK call */
} fpm_status;

/* Message buffer size of fpm_error. */
#define FPM_ERRMSG_LEN 640

typedef struct {
  fpm_status status;
  double t;  /* simulation time of the failure, or -1 if not in time */
  int chain; /* 1-based chain index, or 0 if not chain-specific */
  char msg[FPM_ERRMSG_LEN];
} fpm_error;

/* Short fixed description of a status code (never NULL). */
const char *fpm_strerror(fpm_status s);

/* Exit code of the command line for a status: 0 ok, 2 bad input, 1 run failed. */
int fpm_status_exit_code(fpm_status s);

/* Set err (if non-NULL) to status s with a printf-style message; returns s. */
fpm_status fpm_error_set(fpm_error *err, fpm_status s, double t, int chain, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 5, 6)))
#endif
  ;

/* Reset err to FPM_OK with an empty message. */
void fpm_error_clear(fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
