/* flexpm/recorder.h — every evaluation of a study in a SQLite database, so
 * that a study can be inspected, and resumed after an interruption with
 * the same optimizer path and no repeated work.
 *
 * Tables: `cases` (one row per evaluation: iteration, design vector,
 * objective, constraints, gradients, gradient norm, wall time, status) and
 * `meta` (key/value run metadata: config text, version, optimizer settings,
 * start and end time), and for a robust study `scenarios` (each evaluation
 * case by case).  WAL mode, one transaction per evaluation: a study
 * killed at any point loses no recorded evaluation.
 */
#ifndef FLEXPM_RECORDER_H
#define FLEXPM_RECORDER_H

#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_recorder fpm_recorder;

/* The statuses a case is stored with (the optimizer's FPM_EVAL_OK and
 * FPM_EVAL_FAILED have these values). */
enum { FPM_CASE_OK = 0, FPM_CASE_FAILED = 1 };

/* One evaluation. */
typedef struct {
  long iteration; /* 1-based evaluation counter of the study */
  int n, m;
  const double *x; /* n */
  double f;
  const double *c;    /* m */
  const double *grad; /* n, or NULL if not evaluated */
  const double *cjac; /* m × n, or NULL */
  double grad_norm;
  double wall_s;
  int status;            /* FPM_CASE_OK / FPM_CASE_FAILED */
  const char *note;      /* may be NULL */
  const char *scenarios; /* a robust study: JSON of its cases' objectives and
                            metrics (table scenarios), or NULL */
} fpm_case;

/* Open (create) PATH.  With resume = 0 an existing database is an error
 * (FPM_ERR_IO with a message naming the file), so no study is overwritten
 * by accident; with resume = 1 it must exist and hold a study with n
 * variables and m constraints. */
fpm_status fpm_recorder_open(const char *path, int resume, int n, int m, fpm_recorder **out,
                             fpm_error *err);
void fpm_recorder_close(fpm_recorder *r);

/* Run metadata (replaces an existing key). */
fpm_status fpm_recorder_set_meta(fpm_recorder *r, const char *key, const char *value,
                                 fpm_error *err);
/* Value of a metadata key (owned by the caller, free()), or NULL. */
char *fpm_recorder_get_meta(fpm_recorder *r, const char *key);

/* Append one evaluation (its own transaction). */
fpm_status fpm_recorder_store(fpm_recorder *r, const fpm_case *c, fpm_error *err);

/* The recorded evaluation at exactly x (bit for bit) that has gradients if
 * need_grad: *found = 1 and f, c, grad, cjac, status copied out (buffers of
 * n, m, n, m × n).  *found = 0 if there is none.  A row that is not what
 * was stored (unknown status, wrong sizes, a checksum that does not match
 * its values) is FPM_ERR_CONFIG naming the row: a damaged database is
 * refused, never replayed. */
fpm_status fpm_recorder_lookup(fpm_recorder *r, const double *x, int need_grad, int *found,
                               double *f, double *c, double *grad, double *cjac, int *status,
                               fpm_error *err);

/* The row id of the case the last successful lookup found (for messages). */
long fpm_recorder_last_row(const fpm_recorder *r);
/* The row id of the case the last successful store added. */
long fpm_recorder_last_stored(const fpm_recorder *r);

/* Give row ids[k] the iteration iterations[k] (and the checksum that goes
 * with it), k < n, in one transaction: a run whose evaluations arrived in
 * another order than a serial run's (starts on several threads) numbers
 * them as the serial run does. */
fpm_status fpm_recorder_renumber(fpm_recorder *r, const long *ids, const long *iterations, long n,
                                 fpm_error *err);

/* Wait at most ms milliseconds for a database another process holds
 * (default 5000). */
fpm_status fpm_recorder_set_busy_timeout(fpm_recorder *r, int ms, fpm_error *err);

/* Read one meta value of the study recorded in PATH (read-only; *value is
 * NULL when the key is absent; the caller frees it). */
fpm_status fpm_recorder_read_meta(const char *path, const char *key, char **value, fpm_error *err);

/* Every evaluation recorded in PATH (read-only), in order: the objective
 * (NaN for a failed point), the m constraints of each (row-major), the
 * column max_violation (max_j max(c_j, 0), unscaled: the recorder knows no
 * scales; the optimizer's scaled rule is fpm_opt_violation) and the
 * status; each row checked against its checksum (FPM_ERR_CONFIG naming a
 * damaged row).  For reports of the optimizer's convergence. */
typedef struct {
  long n;
  int m;
  double *f, *c, *viol;
  int *status;
} fpm_recorder_history;

fpm_status fpm_recorder_read_history(const char *path, fpm_recorder_history *h, fpm_error *err);
void fpm_recorder_history_free(fpm_recorder_history *h);

/* Number of recorded evaluations (−1 on a database error). */
long fpm_recorder_count(fpm_recorder *r);

#ifdef __cplusplus
}
#endif
#endif
