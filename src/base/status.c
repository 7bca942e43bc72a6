/* status.c — status codes to messages and exit codes; the fpm_error helpers. */
#include <stdarg.h>
#include <stdio.h>

#include "flexpm/status.h"

const char *fpm_strerror(fpm_status s)
{
  switch (s) {
  case FPM_OK: return "success";
  case FPM_ERR_NOMEM: return "out of memory";
  case FPM_ERR_ARG: return "invalid argument";
  case FPM_ERR_CONFIG: return "bad input";
  case FPM_ERR_IO: return "input/output error";
  case FPM_ERR_NO_IK_ROOT: return "no real root of the inverse kinematics, Eq. (7)";
  case FPM_ERR_STROKE: return "slider stroke exceeded";
  case FPM_ERR_SINGULAR: return "singular constraint Jacobian";
  case FPM_ERR_INTEGRATOR: return "integrator failure";
  case FPM_ERR_NUMERIC: return "numerical failure";
  }
  return "unknown status";
}

int fpm_status_exit_code(fpm_status s)
{
  switch (s) {
  case FPM_OK: return 0;
  case FPM_ERR_CONFIG:
  case FPM_ERR_ARG: return 2;
  default: return 1;
  }
}

fpm_status fpm_error_set(fpm_error *err, fpm_status s, double t, int chain, const char *fmt, ...)
{
  if (err) {
    va_list ap;
    err->status = s;
    err->t = t;
    err->chain = chain;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
  }
  return s;
}

void fpm_error_clear(fpm_error *err)
{
  if (err) {
    err->status = FPM_OK;
    err->t = -1.0;
    err->chain = 0;
    err->msg[0] = '\0';
  }
}
