/* flexpm/results.h — writing result files, atomically.
 *
 * Every result file is written to a temporary file in the target directory
 * and renamed into place only when complete, so a failed or interrupted run
 * never leaves a half-written result.  Formats are documented in docs/commands.md.
 */
#ifndef FLEXPM_RESULTS_H
#define FLEXPM_RESULTS_H

#include <stdio.h>

#include "flexpm/sim.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* FPM_ERR_CONFIG if DIR cannot hold flexpm's results whatever the disk
 * says: empty, too long for PATH_MAX with room for the files below it, or
 * with a component longer than NAME_MAX.  Checked before anything is made. */
fpm_status fpm_results_check_path(const char *dir, fpm_error *err);

/* Create directory DIR and its parents (mode 0777 & ~umask), after
 * fpm_results_check_path. */
fpm_status fpm_results_mkdir(const char *dir, fpm_error *err);

/* The name an atomic file's temporaries take in place of their target's
 * when that is too long to carry a suffix (a 255-byte name). */
#define FPM_ATOMIC_LONG ".flexpm-long-name"

/* What a results directory holds, told by the files each kind of run
 * leaves: study.db or optimum.json, sweep.db or sweep.json, summary.json;
 * FPM_RESULTS_ANY for an empty or other directory. */
typedef enum {
  FPM_RESULTS_ANY,
  FPM_RESULTS_SIMULATION,
  FPM_RESULTS_STUDY,
  FPM_RESULTS_SWEEP,
  FPM_RESULTS_REPRODUCTION
} fpm_results_kind;

/* Claim DIR (made if needed) for a run of KIND, for as long as the claim
 * is held: an exclusive lock on the directory, so that two flexpm runs
 * never write one directory (FPM_ERR_IO naming it while another holds
 * it), and FPM_ERR_CONFIG if it holds the results of another kind (KIND
 * FPM_RESULTS_ANY takes any: a report).  Then what a run killed outright
 * left there is cleaned up: temporaries (*.tmp.XXXXXX), and moved-aside
 * old files (*.old.XXXXXX), which go back where their target is missing.
 * Release with
 * ok = 0 after a failed run: a directory the claim made is removed again
 * if it is still empty. */
typedef struct fpm_claim fpm_claim;
fpm_status fpm_results_claim(const char *dir, fpm_results_kind kind, fpm_claim **out,
                             fpm_error *err);
void fpm_results_release(fpm_claim *c, int ok);

/* Remove the temporary files being written now (async-signal-safe: for a
 * SIGINT or SIGTERM handler that ends the process). */
void fpm_atomic_unlink_pending(void);

/* An open temporary file that becomes PATH on commit. */
typedef struct fpm_atomic_file fpm_atomic_file;

fpm_status fpm_atomic_open(const char *path, fpm_atomic_file **out, FILE **fp, fpm_error *err);
/* The same for DIR/NAME. */
fpm_status fpm_atomic_open_in(const char *dir, const char *name, fpm_atomic_file **out, FILE **fp,
                              fpm_error *err);
/* Commit several files as one: all are written and synced first, then,
 * with SIGINT and SIGTERM held, the old targets are moved aside and the
 * new files renamed into place; if any step fails, the new files are
 * removed and the old ones put back: the set ends wholly old or wholly
 * new.  Frees every af[k]. */
fpm_status fpm_atomic_commit_all(fpm_atomic_file **af, int n, fpm_error *err);
/* Close and remove the temporary file; frees af. */
void fpm_atomic_abort(fpm_atomic_file *af);

/* What a simulation's summary.json records besides the metrics. */
typedef struct {
  const char *config_name;
  const char *config_path;
  const char *config_source;   /* text that made the config */
  const char *config_resolved; /* every key, as fpm_config_write_yaml prints it */
} fpm_provenance;

/* Write DIR/trajectory.csv and DIR/summary.json (and sensitivity.csv when
 * the run kept sensitivities) of a finished run, all or nothing. */
fpm_status fpm_results_write_simulation(const char *dir, const fpm_sim *sim, const fpm_model *m,
                                        const fpm_provenance *prov, fpm_error *err);

/* The same in two halves, so that trajectory.csv can be written while the
 * run makes it: open creates its temporary file (and DIR); with feed, the
 * rows of feed's next run go to it as they are made (fpm_sim_set_row_sink,
 * on the sample thread if feed has one), else commit writes the finished
 * run's.  commit writes the other files and commits the set; abort
 * removes the temporary.  Each frees w. */
typedef struct fpm_results_sim fpm_results_sim;
fpm_status fpm_results_sim_open(const char *dir, fpm_sim *feed, fpm_results_sim **w,
                                fpm_error *err);
fpm_status fpm_results_sim_commit(fpm_results_sim *w, const fpm_sim *sim, const fpm_model *m,
                                  const fpm_provenance *prov, fpm_error *err);
void fpm_results_sim_abort(fpm_results_sim *w);

#ifdef __cplusplus
}
#endif
#endif
