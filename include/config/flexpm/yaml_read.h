/* flexpm/yaml_read.h — reading YAML files of a fixed shape (the material
 * library; study, problem and sweep files): walking a mapping against its
 * list of keys, strict typed values, and the messages of the config layer:
 *   LOC: path: expected WHAT, got VALUE
 *   LOC: path: unknown key (the keys of OWNER are: a, b, c)
 *   LOC: path: duplicate key (first at line L, column C)
 *   LOC: path: missing required value (WHAT)
 * where LOC is FILE:LINE:COL of the node (or of the mapping that lacks the
 * key, or FILE alone for a top-level key), and path names the key as
 * written: "optimizer.max_evals", "variables[2].lower" (items counted
 * from 1), "constraints.eq34_modes (item 2)".
 */
#ifndef FLEXPM_YAML_READ_H
#define FLEXPM_YAML_READ_H

#include <stddef.h>

#include "flexpm/numbers.h"
#include "flexpm/schema.h"
#include "flexpm/yaml_tree.h"

/* Where messages go: the error record, and the file named by messages
 * about a value that no node carries (a missing top-level key). */
typedef struct {
  fpm_error *err;
  const char *file;
} fpm_sctx;

/* Paths of keys in messages ("variables[12].initial") fit this. */
#define FPM_SPATH_LEN 128

/* Study and problem names: 1 to 63 letters, digits, '_', '-', '.', not
 * starting with '.' (they name result folders). */
#define FPM_SNAME_WHAT "a name of 1 to 63 letters, digits, '_', '-' or '.'"

#if defined(__GNUC__)
#define FPM_SPRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define FPM_SPRINTF(a, b)
#endif

/* "LOC: message" at node AT, or "FILE: message" when AT is NULL. */
fpm_status fpm_sc_error(const fpm_sctx *c, const fpm_ynode *at, const char *fmt, ...)
  FPM_SPRINTF(3, 4);

/* "LOC: PATH: expected WHAT, got VALUE" at V. */
fpm_status fpm_sc_expected(const fpm_sctx *c, const fpm_ynode *v, const char *path,
                           const char *what);

/* "LOC: PATH: missing required value (WHAT)" at AT (NULL: the file). */
fpm_status fpm_sc_missing(const fpm_sctx *c, const fpm_ynode *at, const char *path,
                          const char *what);

/* "a, b, c" from the NULL-terminated list NAMES, cut to SIZE. */
void fpm_sc_join(const char *const *names, char *buf, size_t size);

/* PREFIX.KEY (or KEY when PREFIX is empty) into buf; returns buf. */
char *fpm_sc_path(char *buf, const char *prefix, const char *key);

/* Check that MAP is a mapping whose keys are plain names among KEYS
 * (NULL-terminated), each at most once, and set val[i] (and key[i], when
 * KEY is not NULL) to the node of KEYS[i], or NULL.  PATH names MAP in
 * messages ("" for the root), OWNER in the list of known keys. */
fpm_status fpm_sc_fields(const fpm_sctx *c, const fpm_ynode *map, const char *path,
                         const char *owner, const char *const *keys, const fpm_ynode **key,
                         const fpm_ynode **val);

/* "a number > 0 [m]"-style text of what a value of type T within LO and
 * HI is, as the key table's messages say it. */
void fpm_sc_describe(fpm_key_type t, fpm_bound lo, fpm_bound hi, const char *unit, char *buf,
                     size_t size);

/* A strict number within LO and HI (see schema.h); UNIT ("" for none)
 * only appears in the message. */
fpm_status fpm_sc_number(const fpm_sctx *c, const fpm_ynode *v, const char *path, fpm_bound lo,
                         fpm_bound hi, const char *unit, double *x);

/* A strict decimal integer within LO and HI. */
fpm_status fpm_sc_long(const fpm_sctx *c, const fpm_ynode *v, const char *path, fpm_bound lo,
                       fpm_bound hi, long *x);

/* A name (FPM_SNAME_WHAT) into dst[64]. */
fpm_status fpm_sc_name(const fpm_sctx *c, const fpm_ynode *v, const char *path, char *dst);

/* A plain or quoted string of 1 or more bytes without NUL: a file name or
 * an algorithm name. */
int fpm_sc_is_word(const fpm_ynode *v);

/* The value of V as written, for "KEY (VALUE) must ..." messages. */
char *fpm_sc_written(const fpm_ynode *v, char *buf, size_t size);

#endif
