/* yaml_read.c — reading YAML files of a fixed shape with the config
 * layer's messages (flexpm/yaml_read.h): mappings checked against their
 * keys, strict typed values (the scalar rules of schema.c, reused).  The
 * material library, the study, problem and sweep files all read this way.
 */
#include "flexpm/yaml_read.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* No mapping of these files has more keys than this. */
#define FPM_SC_MAXKEYS 16

/* ---- messages ---------------------------------------------------------- */

fpm_status fpm_sc_error(const fpm_sctx *c, const fpm_ynode *at, const char *fmt, ...)
{
  char loc[FPM_YESC_LEN], msg[FPM_ERRMSG_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (at)
    fpm_yloc(at, loc, sizeof loc);
  else
    fpm_yescape(c->file, strlen(c->file), FPM_YNAME_MAX, loc, sizeof loc);
  return fpm_error_set(c->err, FPM_ERR_CONFIG, -1, 0, "%s: %s", loc, msg);
}

fpm_status fpm_sc_expected(const fpm_sctx *c, const fpm_ynode *v, const char *path,
                           const char *what)
{
  char got[FPM_YESC_LEN];
  return fpm_sc_error(c, v, "%s: expected %s, got %s", path, what,
                      fpm_ydescribe(v, got, sizeof got));
}

fpm_status fpm_sc_missing(const fpm_sctx *c, const fpm_ynode *at, const char *path,
                          const char *what)
{
  return fpm_sc_error(c, at, "%s: missing required value (%s)", path, what);
}

char *fpm_sc_path(char *buf, const char *prefix, const char *key)
{
  /* Paths are short names; a longer one is cut, which only a message sees. */
  if (snprintf(buf, FPM_SPATH_LEN, "%s%s%s", prefix, prefix[0] ? "." : "", key) >= FPM_SPATH_LEN)
    buf[FPM_SPATH_LEN - 1] = '\0';
  return buf;
}

char *fpm_sc_written(const fpm_ynode *v, char *buf, size_t size)
{
  if (v->kind == FPM_YSCALAR) return fpm_yescape(v->text, v->len, FPM_YVALUE_MAX, buf, size);
  return fpm_ydescribe(v, buf, size);
}

/* ---- mappings ---------------------------------------------------------- */

void fpm_sc_join(const char *const *names, char *buf, size_t size)
{
  size_t used = 0;
  int i;
  buf[0] = '\0';
  for (i = 0; names[i] && used < size; i++)
    used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? ", " : "", names[i]);
}

static int find_name(const char *const *names, const fpm_ynode *k)
{
  int i;
  for (i = 0; names[i]; i++)
    if (strcmp(names[i], k->text) == 0) return i;
  return -1;
}

static fpm_status one_field(const fpm_sctx *c, const fpm_ynode *k, const char *path,
                            const char *owner, const char *const *keys, const fpm_ynode **seen)
{
  char known[FPM_ERRMSG_LEN], got[FPM_YESC_LEN], name[FPM_YESC_LEN];
  int j;
  if (k->kind != FPM_YSCALAR || k->len != strlen(k->text))
    return fpm_sc_error(c, k, "expected a key name, got %s", fpm_ydescribe(k, got, sizeof got));
  if ((j = find_name(keys, k)) < 0) {
    fpm_sc_join(keys, known, sizeof known);
    fpm_yescape(k->text, k->len, FPM_YVALUE_MAX, name, sizeof name);
    return fpm_sc_error(c, k, "%s%s%s: unknown key (the keys of %s are: %s)", path,
                        path[0] ? "." : "", name, owner, known);
  }
  if (seen[j])
    return fpm_sc_error(c, k, "%s%s%s: duplicate key (first at line %d, column %d)", path,
                        path[0] ? "." : "", k->text, seen[j]->line, seen[j]->col);
  seen[j] = k;
  return FPM_OK;
}

fpm_status fpm_sc_fields(const fpm_sctx *c, const fpm_ynode *map, const char *path,
                         const char *owner, const char *const *keys, const fpm_ynode **key,
                         const fpm_ynode **val)
{
  const fpm_ynode *seen[FPM_SC_MAXKEYS] = {0};
  char known[FPM_ERRMSG_LEN], got[FPM_YESC_LEN];
  size_t i;
  int n;
  for (n = 0; keys[n] && n < FPM_SC_MAXKEYS; n++)
    val[n] = NULL;
  if (map->kind != FPM_YMAP) {
    fpm_sc_join(keys, known, sizeof known);
    fpm_ydescribe(map, got, sizeof got);
    if (!path[0])
      return fpm_sc_error(c, map, "expected a mapping of keys (%s), got %s", known, got);
    return fpm_sc_error(c, map, "%s: expected a mapping of keys (%s), got %s", path, known, got);
  }
  for (i = 0; i + 1 < map->n; i += 2) {
    fpm_status st = one_field(c, map->item[i], path, owner, keys, seen);
    if (st) return st;
    val[find_name(keys, map->item[i])] = map->item[i + 1];
  }
  if (key)
    for (n = 0; keys[n] && n < FPM_SC_MAXKEYS; n++)
      key[n] = seen[n];
  return FPM_OK;
}

/* ---- values ------------------------------------------------------------ */

static int within(fpm_bound lo, fpm_bound hi, double x)
{
  if (lo.kind == FPM_BD_INCL && !(x >= lo.value)) return 0;
  if (lo.kind == FPM_BD_EXCL && !(x > lo.value)) return 0;
  if (hi.kind == FPM_BD_INCL && !(x <= hi.value)) return 0;
  if (hi.kind == FPM_BD_EXCL && !(x < hi.value)) return 0;
  return 1;
}

/* The phrase of the config layer ("a number > 0 [V]", "an integer >= 1"). */
void fpm_sc_describe(fpm_key_type t, fpm_bound lo, fpm_bound hi, const char *unit, char *buf,
                     size_t size)
{
  fpm_key k;
  memset(&k, 0, sizeof k);
  k.type = t;
  k.lo = lo;
  k.hi = hi;
  k.unit = unit;
  fpm_key_describe(&k, buf, size);
}

fpm_status fpm_sc_number(const fpm_sctx *c, const fpm_ynode *v, const char *path, fpm_bound lo,
                         fpm_bound hi, const char *unit, double *x)
{
  char what[256];
  double y;
  if (fpm_scalar_number(v, &y) && within(lo, hi, y)) {
    *x = y;
    return FPM_OK;
  }
  fpm_sc_describe(FPM_KT_NUMBER, lo, hi, unit, what, sizeof what);
  return fpm_sc_expected(c, v, path, what);
}

fpm_status fpm_sc_long(const fpm_sctx *c, const fpm_ynode *v, const char *path, fpm_bound lo,
                       fpm_bound hi, long *x)
{
  char what[256];
  long y;
  if (fpm_scalar_long(v, &y) && within(lo, hi, (double)y)) {
    *x = y;
    return FPM_OK;
  }
  fpm_sc_describe(FPM_KT_LONG, lo, hi, "", what, sizeof what);
  return fpm_sc_expected(c, v, path, what);
}

static int name_char(char ch)
{
  return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
    ch == '_' || ch == '-' || ch == '.';
}

fpm_status fpm_sc_name(const fpm_sctx *c, const fpm_ynode *v, const char *path, char *dst)
{
  size_t i;
  int ok = v->kind == FPM_YSCALAR && v->style != FPM_YBLOCK && v->len > 0 && v->len < 64 &&
    v->text[0] != '.';
  for (i = 0; ok && i < v->len; i++)
    ok = name_char(v->text[i]);
  if (!ok) return fpm_sc_expected(c, v, path, FPM_SNAME_WHAT);
  memcpy(dst, v->text, v->len + 1);
  return FPM_OK;
}

int fpm_sc_is_word(const fpm_ynode *v)
{
  return v->kind == FPM_YSCALAR && v->style != FPM_YBLOCK && v->len > 0 &&
    v->len == strlen(v->text);
}
