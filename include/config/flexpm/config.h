/* flexpm/config.h — YAML configuration: load, validate, override, print.
 *
 * A config file is a YAML mapping of sections (manipulator, link, model,
 * control, pzt, trajectory, simulation, metrics).  It may start with
 * `base: FILE` (path relative to the including file): the base is loaded
 * first and the file's keys override it.  `--set section.key=value`
 * overrides are applied last, with the same validation.  `link.material`
 * takes the link's material values from the built-in material library
 * (below).  Every error names the file, line and column, the key, the
 * offending value and what was expected; see docs/configs.md for the key
 * reference.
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
fpm_status fpm_config_load(const char *path, const char *const *sets, int nsets, fpm_config **out,
                           fpm_error *err);

/* Same, from YAML text in memory; NAME is used in messages as the file name. */
fpm_status fpm_config_load_string(const char *text, const char *name, const char *const *sets,
                                  int nsets, fpm_config **out, fpm_error *err);

void fpm_config_free(fpm_config *c);

/* The validated parameters (owned by c). */
const fpm_params *fpm_config_params(const fpm_config *c);

/* Config name: the file's base name without directory and .yaml/.yml. */
const char *fpm_config_name(const fpm_config *c);

/* The text that made the config: the file (and its bases) as read, followed
 * by the --set overrides as comments; owned by c. */
const char *fpm_config_source_text(const fpm_config *c);

/* Write the complete, resolved parameters as a config that fpm_config_load
 * accepts and that reproduces p exactly (numbers in the fewest digits that
 * read back).  p->material must be custom or a material of the library
 * below, as it is in every loaded config: the loader refuses other names.
 * Returns 0 on success, -1 on a write error. */
int fpm_config_write_yaml(const fpm_params *p, FILE *f);

/* The same as YAML text (malloc'd; NULL if out of memory). */
char *fpm_config_yaml_text(const fpm_params *p);

/* ---- the material library ----------------------------------------------
 * configs/materials.yaml, built into flexpm.  `link.material: NAME` takes
 * density, youngs_modulus and yield_strength from entry NAME, before the
 * explicit link keys of the same file (or later --set options) override
 * them; `custom` takes nothing.  See docs/configs.md. */

typedef struct {
  char name[64];         /* the link.material value */
  double density;        /* [kg/m^3] */
  double youngs_modulus; /* E [Pa] */
  double yield_strength; /* yield, or the strength of a brittle material [Pa] */
  char source[320];      /* handbook or datasheet the values come from */
} fpm_material;

/* The library's entries in file order: *out is a new array of *n entries
 * (free() it).  A library that fails its own checks (an edit to
 * configs/materials.yaml) gives FPM_ERR_CONFIG with a message that names
 * the library. */
fpm_status fpm_materials(fpm_material **out, int *n, fpm_error *err);

#ifdef __cplusplus
}
#endif
#endif
