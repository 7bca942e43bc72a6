/* materials.c — the material library built into flexpm (materials.h).
 *
 * The text is configs/materials.yaml as it was at build time, embedded as
 * a char array (tools/embed_text.c, src/study/meson.build).  It is parsed
 * with the config layer's YAML tree and checked by the rules of the link
 * keys it supplies, so an entry that a config could not have written is
 * refused here, with a message that says the fault is in the library and
 * not in the user's config.
 */
#include "materials.h"

#include <stdlib.h>
#include <string.h>

#include "flexpm/config.h"
#include "flexpm/schema.h"
#include "flexpm/yaml_read.h"

#include "materials_yaml.h" /* generated: unsigned char fpm_materials_yaml[] */

const char *const fpm_matlib_keys[] = {"density", "youngs_modulus", "yield_strength", NULL};

static const char *const entry_keys[] = {"density", "youngs_modulus", "yield_strength", "source",
                                         NULL};

#define SOURCE_SIZE sizeof(((fpm_material *)0)->source)

const char *fpm_matlib_text(size_t *len)
{
  *len = sizeof fpm_materials_yaml - 1;
  return (const char *)fpm_materials_yaml;
}

/* ---- checks ------------------------------------------------------------ */

/* Appended to every message about the library itself. */
#define LIB_NOTE " (in the material library built into flexpm: fix " FPM_MATLIB_NAME " and rebuild)"

static fpm_status in_library(fpm_status st, fpm_error *err)
{
  size_t n;
  if (st != FPM_ERR_CONFIG || !err) return st;
  n = strlen(err->msg);
  snprintf(err->msg + n, sizeof err->msg - n, "%s", LIB_NOTE);
  return st;
}

/* NAME.KEY: a number the config key link.KEY accepts. */
static fpm_status check_number(const fpm_sctx *c, const char *name, const char *key,
                               const fpm_ynode *v)
{
  const fpm_key *k = &fpm_keys[fpm_key_find("link", key)];
  char path[FPM_SPATH_LEN];
  double x;
  return fpm_sc_number(c, v, fpm_sc_path(path, name, key), k->lo, k->hi, k->unit, &x);
}

/* NAME.source: one line of text that fits fpm_material.source. */
static fpm_status check_source(const fpm_sctx *c, const char *name, const fpm_ynode *v)
{
  char path[FPM_SPATH_LEN], what[96];
  size_t i;
  int ok = v->kind == FPM_YSCALAR && v->len > 0 && v->len < SOURCE_SIZE;
  for (i = 0; ok && i < v->len; i++) {
    unsigned char ch = (unsigned char)v->text[i];
    ok = ch >= 0x20 && ch != 0x7f;
  }
  if (ok) return FPM_OK;
  snprintf(what, sizeof what, "a text of 1 to %zu bytes without control characters",
           SOURCE_SIZE - 1);
  return fpm_sc_expected(c, v, fpm_sc_path(path, name, "source"), what);
}

/* The name K (a link.material value other than custom) and its entry V. */
static fpm_status check_entry(const fpm_sctx *c, const fpm_ynode *k, const fpm_ynode *v)
{
  const fpm_ynode *val[5];
  char name[64], path[FPM_SPATH_LEN], what[128];
  fpm_status st;
  int i;
  if ((st = fpm_sc_name(c, k, "material name", name))) return st;
  if (strcmp(name, "custom") == 0)
    return fpm_sc_error(c, k,
                        "custom: not a material name (link.material: custom means "
                        "no library values)");
  if ((st = fpm_sc_fields(c, v, name, "a material", entry_keys, NULL, val))) return st;
  for (i = 0; fpm_matlib_keys[i]; i++) {
    if (!val[i]) {
      fpm_key_describe(&fpm_keys[fpm_key_find("link", fpm_matlib_keys[i])], what, sizeof what);
      return fpm_sc_missing(c, v, fpm_sc_path(path, name, fpm_matlib_keys[i]), what);
    }
    if ((st = check_number(c, name, fpm_matlib_keys[i], val[i]))) return st;
  }
  if (!val[i])
    return fpm_sc_missing(c, v, fpm_sc_path(path, name, "source"),
                          "the handbook or datasheet of the values");
  return check_source(c, name, val[i]);
}

/* Entry I of the root must not repeat an earlier name. */
static fpm_status check_unique(const fpm_sctx *c, const fpm_ynode *root, size_t i)
{
  const fpm_ynode *k = root->item[i];
  size_t j;
  for (j = 0; j < i; j += 2) {
    const fpm_ynode *e = root->item[j];
    if (e->len == k->len && memcmp(e->text, k->text, k->len) == 0)
      return fpm_sc_error(c, k, "%s: duplicate material (first at line %d, column %d)", k->text,
                          e->line, e->col);
  }
  return FPM_OK;
}

static fpm_status check_library(const fpm_sctx *c, const fpm_ynode *root)
{
  size_t i;
  if (root->kind != FPM_YMAP || root->n == 0)
    return fpm_sc_expected(c, root, "material library", "a mapping of material names to entries");
  for (i = 0; i + 1 < root->n; i += 2) {
    fpm_status st = check_entry(c, root->item[i], root->item[i + 1]);
    if (st || (st = check_unique(c, root, i))) return st;
  }
  return FPM_OK;
}

fpm_status fpm_matlib_parse(const char *text, size_t len, fpm_ydoc **out, fpm_error *err)
{
  fpm_sctx c;
  fpm_status st = fpm_ydoc_parse(text, len, FPM_MATLIB_NAME, 1, out, err);
  if (st) return in_library(st, err);
  c.err = err;
  c.file = FPM_MATLIB_NAME;
  if ((st = check_library(&c, (*out)->root))) {
    fpm_ydoc_free(*out);
    *out = NULL;
  }
  return in_library(st, err);
}

/* ---- lookup ------------------------------------------------------------ */

const fpm_ynode *fpm_matlib_find(const fpm_ydoc *lib, const char *name, size_t len)
{
  const fpm_ynode *root = lib->root;
  size_t i;
  for (i = 0; i + 1 < root->n; i += 2) {
    const fpm_ynode *k = root->item[i];
    if (k->len == len && memcmp(k->text, name, len) == 0) return root->item[i + 1];
  }
  return NULL;
}

const fpm_ynode *fpm_matlib_value(const fpm_ynode *entry, const char *key)
{
  size_t i;
  for (i = 0; i + 1 < entry->n; i += 2)
    if (strcmp(entry->item[i]->text, key) == 0) return entry->item[i + 1];
  return NULL;
}

void fpm_matlib_names(const fpm_ydoc *lib, char *buf, size_t size)
{
  const fpm_ynode *root = lib->root;
  size_t i, used = 0;
  buf[0] = '\0';
  for (i = 0; i + 1 < root->n && used < size; i += 2)
    used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? ", " : "", root->item[i]->text);
}

/* ---- the public list --------------------------------------------------- */

static void fill(fpm_material *m, const fpm_ynode *k, const fpm_ynode *entry)
{
  const fpm_ynode *src = fpm_matlib_value(entry, "source");
  memcpy(m->name, k->text, k->len + 1);
  /* The entry is checked, so every number reads. */
  fpm_scalar_number(fpm_matlib_value(entry, "density"), &m->density);
  fpm_scalar_number(fpm_matlib_value(entry, "youngs_modulus"), &m->youngs_modulus);
  fpm_scalar_number(fpm_matlib_value(entry, "yield_strength"), &m->yield_strength);
  memcpy(m->source, src->text, src->len + 1);
}

fpm_status fpm_materials(fpm_material **out, int *n, fpm_error *err)
{
  fpm_ydoc *lib;
  size_t len, i;
  const char *text = fpm_matlib_text(&len);
  fpm_status st;
  if (!out || !n) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_materials: bad arguments");
  *out = NULL;
  *n = 0;
  if ((st = fpm_matlib_parse(text, len, &lib, err))) return st;
  if (!(*out = calloc(lib->root->n / 2, sizeof **out))) {
    fpm_ydoc_free(lib);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  }
  for (i = 0; i + 1 < lib->root->n; i += 2)
    fill(&(*out)[i / 2], lib->root->item[i], lib->root->item[i + 1]);
  *n = (int)(lib->root->n / 2);
  fpm_ydoc_free(lib);
  return FPM_OK;
}
