/* materials.h — the material library (configs/materials.yaml, built in):
 * parse and check it, and look entries up for the config loader, which
 * stores an entry's value nodes as if the config had written them
 * (config.c).
 *
 * The library is a YAML mapping of names to entries; each entry has
 * exactly density, youngs_modulus, yield_strength (strict numbers, within
 * the bounds of the link keys of the same names) and source (a text).
 */
#ifndef FPM_CONFIG_MATERIALS_H
#define FPM_CONFIG_MATERIALS_H

#include <stddef.h>

#include "flexpm/status.h"
#include "flexpm/yaml_tree.h"

/* The library's name in messages (its line and column follow). */
#define FPM_MATLIB_NAME "configs/materials.yaml"

/* The link keys an entry supplies, NULL-terminated. */
extern const char *const fpm_matlib_keys[];

/* The library text built into flexpm (NUL-terminated), *len bytes. */
const char *fpm_matlib_text(size_t *len);

/* Parse and check library TEXT (LEN bytes) into *out (fpm_ydoc_free it).
 * A fault is FPM_ERR_CONFIG with "configs/materials.yaml:LINE:COL: ..."
 * and a note that the error is in the material library. */
fpm_status fpm_matlib_parse(const char *text, size_t len, fpm_ydoc **out, fpm_error *err);

/* The entry (a mapping) of material NAME (LEN bytes) in a checked library,
 * or NULL. */
const fpm_ynode *fpm_matlib_find(const fpm_ydoc *lib, const char *name, size_t len);

/* The value node of KEY in a checked entry (never NULL for the keys of
 * fpm_matlib_keys and "source"). */
const fpm_ynode *fpm_matlib_value(const fpm_ynode *entry, const char *key);

/* "aluminium, aluminium_730, ...": the names, in file order, for messages. */
void fpm_matlib_names(const fpm_ydoc *lib, char *buf, size_t size);

#endif
