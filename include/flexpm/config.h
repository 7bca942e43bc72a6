/* flexpm/config.h — YAML configuration: load, validate, override, print.
 *
 * A config file is a YAML mapping of sections (manipulator, link, model,
 * control, pzt, trajectory, simulation, metrics).  It may start with
 * `base: FILE` (path relative to the including file): the base is loaded
 * first and the file's keys override it.  `--set section.key=value`
 * overrides are applied last, with the same validation.  Every error names
 * the file, line and column, the key, the offending value and what was
 * expected; see README.md for the key reference.
 */
#ifndef FLEXPM_CONFIG_H
#define FLEXPM_CONFIG_H

#include <stdio.h>

#include "flexpm/params.h"
#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fpm_config fpm_config;

/* Load PATH, apply the NSETS overrides ("section.key=value") in order,
 * validate, and return a new config in *out.  On failure *out is NULL and
 * err->status is FPM_ERR_CONFIG (bad input) or FPM_ERR_IO/FPM_ERR_NOMEM. */
fpm_status fpm_config_load(const char *path, const char *const *sets, int nsets,
                           fpm_config **out, fpm_error *err);

/* Same, from YAML text in memory; NAME is used in messages as the file name. */
fpm_status fpm_config_load_string(const char *text, const char *name,
                                  const char *const *sets, int nsets,
                                  fpm_config **out, fpm_error *err);

void fpm_config_free(fpm_config *c);

/* The validated parameters (owned by c). */
const fpm_params *fpm_config_params(const fpm_config *c);

/* Config name: the file's base name without directory and .yaml/.yml. */
const char *fpm_config_name(const fpm_config *c);

/* The text that made the config: the file (and its bases) as read, followed
 * by the --set overrides as comments; owned by c. */
const char *fpm_config_source_text(const fpm_config *c);

/* Write the complete, resolved parameters as a config that fpm_config_load
 * accepts and that reproduces p exactly (numbers printed with %.17g).
 * Returns 0 on success, -1 on a write error. */
int fpm_config_write_yaml(const fpm_params *p, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
