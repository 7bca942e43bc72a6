/* flexpm/report.h — reports of results directories: one self-contained
 * HTML page (figures inlined as SVG, nothing fetched) and a Markdown twin
 * with its figures as SVG files beside it.
 *
 * A report is built from the result files alone (summary.json and
 * trajectory.csv; optimum.json, design.yaml and study.db; sweep.json and
 * sweep.csv), simulating designs again where a figure needs a trajectory
 * that was not kept.  Every string taken from a config is escaped. */
#ifndef FLEXPM_REPORT_H
#define FLEXPM_REPORT_H

#include <stdio.h>

#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Write DIR/report.html (or HTML_PATH if not NULL), DIR/report.md and
 * DIR/figures/NAME.svg for the results in DIR, whatever command made them.
 * Nothing is replaced unless every file is complete. */
fpm_status fpm_report_write(const char *dir, const char *html_path, fpm_error *err);

/* The paper's simulations (Figs. 4-10) from the configs in CONFIG_DIR
 * (rigid, aluminium, stiff730, paper and tip_patch .yaml), each kept in
 * OUTDIR/<case>/, and OUTDIR/report.html setting our numbers beside what
 * the paper states.  Progress lines go to PROGRESS if not NULL. */
fpm_status fpm_report_reproduce_paper(const char *config_dir, const char *outdir, FILE *progress,
                                      fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
