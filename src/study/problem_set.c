/* problem_set.c — `--set problem.KEY=VALUE`: the keys of a study's problem
 * file reached from the command line and from sweep axes (a Pareto front
 * is a sweep over a limit or a weight).  The value is parsed as YAML and
 * grafted into the problem file's tree before the problem is read
 * (fpm_problem_parse), so that it meets the same checks and messages as if
 * it had been written in the file, the --set named as its place.
 *
 *   problem.name, problem.description
 *   problem.constraints.KEY              voltage_max, moving_mass_max, ...
 *   problem.constraints.KEY.FIELD        patch_length.min, stress.yield, ...
 *   problem.variables.NAME.FIELD         NAME a variable's name (control.kd),
 *                                        FIELD lower, upper, initial, scale
 *   problem.objective.METRIC.FIELD       METRIC a term's metric, FIELD
 *                                        weight or scale
 */
#include <stdio.h>
#include <string.h>

#include "study_schema.h"

static fpm_status set_fail(const fpm_sctx *c, const char *label, const char *what, const char *path,
                           size_t n)
{
  char e[FPM_YESC_LEN];
  return fpm_error_set(c->err, FPM_ERR_CONFIG, -1, 0, "%s: problem.%s: %s", label,
                       fpm_yescape(path, n, FPM_YVALUE_MAX, e, sizeof e), what);
}

/* The value of KEY (N bytes) in mapping MAP, or NULL. */
static fpm_ynode *map_get(const fpm_ynode *map, const char *key, size_t n)
{
  for (size_t i = 0; map && map->kind == FPM_YMAP && i + 1 < map->n; i += 2)
    if (map->item[i]->kind == FPM_YSCALAR && map->item[i]->len == n &&
        memcmp(map->item[i]->text, key, n) == 0)
      return map->item[i + 1];
  return NULL;
}

/* The item of sequence SEQ whose field ID ("name", "metric") is the
 * scalar NAME (N bytes), or NULL. */
static fpm_ynode *item_named(const fpm_ynode *seq, const char *id, const char *name, size_t n)
{
  for (size_t i = 0; seq && seq->kind == FPM_YSEQ && i < seq->n; i++) {
    const fpm_ynode *v = map_get(seq->item[i], id, strlen(id));
    if (v && v->kind == FPM_YSCALAR && v->len == n && memcmp(v->text, name, n) == 0)
      return seq->item[i];
  }
  return NULL;
}

/* "a, b, c": the ID fields of SEQ's items, for messages. */
static void item_names(const fpm_ynode *seq, const char *id, char *buf, size_t size)
{
  size_t used = 0;
  buf[0] = '\0';
  for (size_t i = 0; seq && seq->kind == FPM_YSEQ && i < seq->n; i++) {
    const fpm_ynode *v = map_get(seq->item[i], id, strlen(id));
    if (v && v->kind == FPM_YSCALAR && used + v->len + 3 < size)
      used += (size_t)snprintf(buf + used, size - used, "%s%s", used ? ", " : "", v->text);
  }
}

/* The mapping that PATH (N bytes) names below the problem's root, with
 * the last segment left in *field: constraints[.KEY], variables.NAME,
 * objective.METRIC. */
static fpm_ynode *target(const fpm_sctx *c, const char *label, fpm_ynode *root, const char *path,
                         size_t n, const char **field, fpm_status *st)
{
  const char *dot = memchr(path, '.', n), *last = path + n;
  while (last > path && last[-1] != '.')
    last--;
  *field = last;
  *st = FPM_OK;
  if (!dot &&
      ((n == 4 && !strncmp(path, "name", 4)) || (n == 11 && !strncmp(path, "description", 11))))
    return root;
  size_t ns = dot ? (size_t)(dot - path) : n;
  fpm_ynode *sec = map_get(root, path, ns);
  /* variables.NAME.FIELD: rest is NAME (nrest bytes); empty without a dot */
  const char *rest = dot ? dot + 1 : last;
  size_t nrest = (size_t)(last - rest) - (last > rest ? 1 : 0); /* without the field */
  char names[FPM_ERRMSG_LEN / 2];
  int isvar = ns == 9 && !strncmp(path, "variables", 9);
  int isobj = ns == 9 && !strncmp(path, "objective", 9);
  if (dot && ns == 11 && !strncmp(path, "constraints", 11)) {
    /* A limit the problem file does not have is added. */
    if (!sec && !(sec = fpm_ymap_ensure(root, "constraints", root->doc)))
      *st = fpm_error_set(c->err, FPM_ERR_NOMEM, -1, 0, "out of memory");
    else if (sec->kind != FPM_YMAP)
      *st = set_fail(c, label, "the problem file's constraints is not a mapping", path, n);
    else if (last == rest)
      return sec; /* constraints.KEY */
    else if (!(sec = map_get(sec, rest, nrest)) || sec->kind != FPM_YMAP)
      *st = set_fail(c, label, "not a constraint with fields (patch_length, stress)", path, n);
    return *st ? NULL : sec;
  }
  if (dot && (isvar || isobj) && last > rest) {
    fpm_ynode *it = item_named(sec, isvar ? "name" : "metric", rest, nrest);
    if (it && it->kind == FPM_YMAP) return it;
    item_names(sec, isvar ? "name" : "metric", names, sizeof names);
    char what[FPM_ERRMSG_LEN];
    snprintf(what, sizeof what, "the problem has no %s '%.*s' (its %s: %s)",
             isvar ? "variable" : "objective term of metric", (int)(nrest < 60 ? nrest : 60), rest,
             isvar ? "variables" : "metrics", names[0] ? names : "none");
    *st = set_fail(c, label, what, path, n);
    return NULL;
  }
  *st = set_fail(c, label,
                 "expected name, description, constraints.KEY[.FIELD], "
                 "variables.NAME.FIELD or objective.METRIC.FIELD",
                 path, n);
  return NULL;
}

fpm_status fpm_problem_set(const fpm_sctx *c, fpm_yarena *docs, fpm_ynode *root, const char *set,
                           const char *label)
{
  const char *eq = strchr(set, '='), *path = set + strlen("problem.");
  size_t n = eq ? (size_t)(eq - path) : 0;
  const char *field;
  fpm_status st;
  if (root->kind != FPM_YMAP) return FPM_OK; /* fpm_problem_parse says what is wrong */
  if (!eq || n == 0 || path[n - 1] == '.')
    return fpm_error_set(c->err, FPM_ERR_CONFIG, -1, 0, "%s: expected problem.KEY=VALUE", label);
  fpm_ynode *map = target(c, label, root, path, n, &field, &st);
  if (!map) return st;
  fpm_ydoc *doc = NULL;
  if ((st = fpm_yarena_parse(docs, eq + 1, strlen(eq + 1), label, 0, &doc, c->err))) return st;
  return fpm_ygraft(map, field, (size_t)(path + n - field), doc, c->err);
}
