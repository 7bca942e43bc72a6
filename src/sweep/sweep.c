/* sweep.c — load a sweep (flexpm/sweep.h): the sweep file (sweep: name,
 * system, design, samples, seed, reoptimize, warm_start, segments; axes: a
 * list),
 * its --set overrides, and the points, each a list of --set strings on the
 * system config.  Every point's config is loaded once here, so that a bad
 * axis value is bad input before anything runs.
 *
 * An axis is one config key with its cases: `values` (numbers or names as
 * written), `range` (from, to, count, spacing linear or log), `materials`
 * (names for link.material) and, with `rigid: true`, the rigid model
 * (model.modes = 0) as a first case.  Points are the full-factorial product
 * (the first axis varies slowest) or a Latin hypercube of `samples` points
 * over range axes.  A Latin-hypercube sweep may state a `spec:` whose
 * yield sweep.json reports (sweep_spec.c).
 *
 * Which points are chained by warm starts (sweep_units.c) is decided here
 * as data: an axis is numeric (a range, or values that are all numbers)
 * or categorical (materials, names); the rigid case is categorical.
 */
/* realpath() is XSI, beyond the project's _POSIX_C_SOURCE. */
#define _XOPEN_SOURCE 700

#include "flexpm/sweep.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "flexpm/random.h"
#include "flexpm/yaml_read.h"
#include "sweep_impl.h"
#include "flexpm/yaml_tree.h"

static double range_value(const fpm_sweep_axis *ax, double u);
static fpm_status point_study(const fpm_sweep *sw, int k, fpm_study **out, fpm_error *err);

/* ---- the keys of a sweep file ------------------------------------------- */

enum { K_NAME, K_SYSTEM, K_DESIGN, K_SAMPLES, K_SEED, K_REOPT, K_WARM, K_SEGMENTS, K_N };
static const char *const sweep_keys[] = {"name",       "system",     "design",   "samples", "seed",
                                         "reoptimize", "warm_start", "segments", NULL};
enum { A_KEY, A_VALUES, A_RANGE, A_MATERIALS, A_RIGID, A_N };
static const char *const axis_keys[] = {"key", "values", "range", "materials", "rigid", NULL};
static const char *const range_keys[] = {"from", "to", "count", "spacing", NULL};

typedef struct {
  fpm_sctx c;
  fpm_sweep *sw;
  const char *path;
  char *dir, *text;
  size_t len;
  fpm_yarena docs;
  const fpm_ynode *val[K_N];
  const fpm_ynode *axes;
  fpm_ynode *root; /* the sweep file's tree */
  fpm_ynode *spec; /* its spec: section (grafted by --set spec.KEY), or NULL */
} wloader;

static fpm_status nomem(const wloader *L)
{
  return fpm_error_set(L->c.err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

static char *dup_str(const char *s)
{
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  return d ? memcpy(d, s, n) : NULL;
}

static fpm_status parse_doc(wloader *L, const char *text, size_t len, const char *name, int has_pos,
                            fpm_ydoc **out)
{
  return fpm_yarena_parse(&L->docs, text, len, name, has_pos, out, L->c.err);
}

/* ---- the file and --set -------------------------------------------------- */

static fpm_status sweep_root(wloader *L, const fpm_ynode *root)
{
  static const char *const sections[] = {"sweep", "axes", "spec", NULL};
  const fpm_ynode *v[3];
  fpm_status st = fpm_sc_fields(&L->c, root, "", "a sweep file", sections, NULL, v);
  if (st) return st;
  if (!v[0]) return fpm_sc_missing(&L->c, NULL, "sweep", "the sweep section");
  if (!v[1]) return fpm_sc_missing(&L->c, NULL, "axes", "a sequence of axes");
  L->axes = v[1];
  L->spec = (fpm_ynode *)v[2]; /* the tree is the loader's: --set spec.KEY grafts into it */
  return fpm_sc_fields(&L->c, v[0], "sweep", "sweep", sweep_keys, NULL, L->val);
}

/* 1 if SET (or a key) belongs to the re-optimized study, not to the
 * system config: study.*, optimizer.*, problem.*. */
static int study_key(const char *set)
{
  return !strncmp(set, "study.", 6) || !strncmp(set, "optimizer.", 10) ||
    !strncmp(set, "problem.", 8);
}

/* "spec.KEY=VALUE": the value grafted into the spec: section (made if the
 * file has none), so that it meets the file's checks, the --set named as
 * its place. */
static fpm_status set_spec(wloader *L, const char *set)
{
  const char *eq = strchr(set, '=');
  char label[FPM_YESC_LEN];
  fpm_ydoc *doc;
  if (!eq || eq == set + 5)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0,
                         "--set '%s': expected spec.KEY=VALUE "
                         "with KEY METRIC_max or METRIC_min",
                         set);
  snprintf(label, sizeof label, "--set '%s'", set);
  fpm_status st = parse_doc(L, eq + 1, strlen(eq + 1), label, 0, &doc);
  if (st) return st;
  if (!L->spec && !(L->spec = fpm_ymap_ensure(L->root, "spec", doc))) return nomem(L);
  /* A spec: that is no mapping is reported as such when it is read. */
  return L->spec->kind == FPM_YMAP
    ? fpm_ygraft(L->spec, set + 5, (size_t)(eq - set - 5), doc, L->c.err)
    : FPM_OK;
}

/* "sweep.KEY=VALUE" overrides the sweep's key, "spec.KEY=VALUE" a key of
 * the spec; study, optimizer and problem keys go to the re-optimized
 * study; any other section goes to the system config of every point. */
static fpm_status route_set(wloader *L, const char *set)
{
  fpm_sweep *sw = L->sw;
  if (!strncmp(set, "spec.", 5)) return set_spec(L, set);
  if (study_key(set)) {
    sw->study_sets[sw->nstudy_sets++] = set;
    return FPM_OK;
  }
  if (strncmp(set, "sweep.", 6) != 0) {
    sw->cfg_sets[sw->ncfg_sets++] = set;
    return FPM_OK;
  }
  const char *eq = strchr(set, '=');
  size_t n = eq ? (size_t)(eq - set - 6) : 0;
  for (int i = 0; eq && sweep_keys[i]; i++)
    if (strlen(sweep_keys[i]) == n && strncmp(set + 6, sweep_keys[i], n) == 0) {
      char label[FPM_YESC_LEN];
      fpm_ydoc *doc;
      snprintf(label, sizeof label, "--set '%s'", set);
      fpm_status st = parse_doc(L, eq + 1, strlen(eq + 1), label, 0, &doc);
      if (st == FPM_OK) L->val[i] = doc->root;
      return st;
    }
  char known[FPM_ERRMSG_LEN];
  fpm_sc_join(sweep_keys, known, sizeof known);
  return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0,
                       "--set '%s': expected sweep.KEY=VALUE with KEY one of %s", set, known);
}

static fpm_status read_sweep(wloader *L, const char *const *sets, int nsets)
{
  char n[FPM_YESC_LEN];
  fpm_ydoc *doc;
  int e = fpm_file_read(L->path, &L->text, &L->len, NULL);
  if (e == ENOMEM) return nomem(L);
  if (e)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0, "%s: cannot read: %s",
                         fpm_yescape(L->path, strlen(L->path), FPM_YNAME_MAX, n, sizeof n),
                         fpm_file_strerror(e));
  if (!(L->dir = fpm_path_dir(L->path))) return nomem(L);
  fpm_status st = parse_doc(L, L->text, L->len, L->path, 1, &doc);
  if (st == FPM_OK) L->root = doc->root;
  if (st || (st = sweep_root(L, doc->root))) return st;
  L->sw->cfg_sets = calloc((size_t)nsets + 1, sizeof *L->sw->cfg_sets);
  L->sw->study_sets = calloc((size_t)nsets + 1, sizeof *L->sw->study_sets);
  if (!L->sw->cfg_sets || !L->sw->study_sets) return nomem(L);
  for (int i = 0; i < nsets; i++)
    if ((st = route_set(L, sets[i]))) return st;
  return FPM_OK;
}

/* ---- the sweep's own keys ------------------------------------------------- */

static fpm_status get_file(const wloader *L, int id, char **out)
{
  char path[FPM_SPATH_LEN];
  const fpm_ynode *v = L->val[id];
  fpm_sc_path(path, "sweep", sweep_keys[id]);
  if (!v) return FPM_OK;
  if (!fpm_sc_is_word(v)) return fpm_sc_expected(&L->c, v, path, "a file name");
  char *joined = fpm_path_join(L->dir, v->text);
  if (!joined) return nomem(L);
  /* Absolute, so that a re-optimized study (in another folder) finds it. */
  *out = realpath(joined, NULL);
  if (!*out) {
    int e = errno;
    free(joined);
    return fpm_sc_error(&L->c, v, "%s: cannot read '%s': %s", path, v->text, fpm_file_strerror(e));
  }
  free(joined);
  return FPM_OK;
}

static fpm_status get_choice(const wloader *L, int id, const char *a, const char *b, int *out)
{
  const fpm_ynode *v = L->val[id];
  char path[FPM_SPATH_LEN], what[128];
  if (!v) return FPM_OK;
  if (fpm_sc_is_word(v) && (!strcmp(v->text, a) || !strcmp(v->text, b))) {
    *out = strcmp(v->text, b) == 0;
    return FPM_OK;
  }
  snprintf(what, sizeof what, "%s or %s", a, b);
  return fpm_sc_expected(&L->c, v, fpm_sc_path(path, "sweep", sweep_keys[id]), what);
}

static fpm_status get_long(const wloader *L, int id, long lo, long hi, long *x)
{
  char path[FPM_SPATH_LEN];
  fpm_bound blo = {FPM_BD_INCL, (double)lo}, bhi = {FPM_BD_INCL, (double)hi};
  if (!L->val[id]) return FPM_OK;
  return fpm_sc_long(&L->c, L->val[id], fpm_sc_path(path, "sweep", sweep_keys[id]), blo, bhi, x);
}

static fpm_status sweep_keys_values(wloader *L)
{
  fpm_sweep *sw = L->sw;
  char name[64] = "";
  long seed = 1, segments = 0;
  fpm_status st;
  sw->samples = 0;
  if (!L->val[K_SYSTEM])
    return fpm_sc_missing(&L->c, NULL, "sweep.system", "a config file, relative to the sweep file");
  if ((L->val[K_NAME] && (st = fpm_sc_name(&L->c, L->val[K_NAME], "sweep.name", name))) ||
      (st = get_file(L, K_SYSTEM, &sw->system_path)) ||
      (st = get_file(L, K_REOPT, &sw->study_path)) ||
      (st = get_choice(L, K_DESIGN, "full_factorial", "latin_hypercube", &sw->lhs)) ||
      (st = get_long(L, K_SAMPLES, 1, FPM_SWEEP_MAX_POINTS, &sw->samples)) ||
      (st = get_long(L, K_SEED, 0, INT_MAX, &seed)))
    return st;
  int no_warm_start = 0;
  if ((st = get_choice(L, K_WARM, "neighbour", "none", &no_warm_start))) return st;
  sw->warm_start = !no_warm_start;
  sw->seed = (unsigned long)seed;
  if (sw->lhs && !L->val[K_SAMPLES])
    return fpm_sc_missing(&L->c, NULL, "sweep.samples",
                          "the number of points of the Latin hypercube");
  if (!sw->lhs && L->val[K_SAMPLES])
    return fpm_sc_error(&L->c, L->val[K_SAMPLES],
                        "sweep.samples: only for design: latin_hypercube");
  if (L->val[K_SEGMENTS] && (st = get_long(L, K_SEGMENTS, 1, FPM_SWEEP_MAX_CASES, &segments)))
    return st;
  sw->segments = (int)segments;
  if (sw->nstudy_sets && !sw->study_path)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0,
                         "--set '%s': study, optimizer and problem keys need sweep.reoptimize",
                         sw->study_sets[0]);
  if (L->val[K_WARM] && !sw->study_path)
    return fpm_sc_error(&L->c, L->val[K_WARM], "sweep.warm_start: only with sweep.reoptimize");
  if (name[0]) {
    sw->name = dup_str(name);
  } else {
    const char *b = strrchr(L->path, '/');
    b = b ? b + 1 : L->path;
    size_t n = strcspn(b, ".");
    if ((sw->name = malloc(n + 1))) snprintf(sw->name, n + 1, "%s", b);
  }
  return sw->name ? FPM_OK : nomem(L);
}

/* ---- axes ----------------------------------------------------------------- */

static fpm_status add_case(const wloader *L, fpm_sweep_axis *ax, const char *label, const char *set,
                           double value)
{
  if (ax->ncases >= FPM_SWEEP_MAX_CASES)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0, "%s: axis %s: more than %d cases",
                         L->path, ax->key, FPM_SWEEP_MAX_CASES);
  int k = ax->ncases;
  ax->label[k] = dup_str(label);
  ax->set[k] = dup_str(set);
  ax->value[k] = value;
  if (!ax->label[k] || !ax->set[k]) return nomem(L);
  ax->ncases++;
  return FPM_OK;
}

/* A number case: label and --set value in the fewest exact digits. */
static fpm_status add_number(const wloader *L, fpm_sweep_axis *ax, double x)
{
  char num[40], set[160];
  fpm_num_text(x, num, sizeof num);
  snprintf(set, sizeof set, "%s=%s", ax->key, num);
  return add_case(L, ax, num, set, x);
}

static fpm_status axis_values(const wloader *L, fpm_sweep_axis *ax, const fpm_ynode *seq,
                              const char *path, int materials)
{
  if (seq->kind != FPM_YSEQ || seq->n == 0)
    return fpm_sc_expected(&L->c, seq, path,
                           materials ? "a sequence of material names" : "a sequence of values");
  for (size_t i = 0; i < seq->n; i++) {
    const fpm_ynode *v = seq->item[i];
    char set[FPM_YESC_LEN], *end;
    if (!fpm_sc_is_word(v) || v->len > 200 || strpbrk(v->text, "'\n"))
      return fpm_sc_expected(&L->c, v, path, "a plain value (a number or a name)");
    /* Quoted values stay strings on the command line too. */
    snprintf(set, sizeof set, v->style == FPM_YQUOTED ? "%s='%s'" : "%s=%s", ax->key, v->text);
    double x = strtod(v->text, &end);
    if (materials || *end || end == v->text) x = materials ? (double)ax->ncases : NAN;
    /* A name, a material or a quoted value makes the axis categorical. */
    if (materials || !isfinite(x) || v->style == FPM_YQUOTED) ax->numeric = 0;
    fpm_status st = add_case(L, ax, v->text, set, x);
    if (st) return st;
  }
  return FPM_OK;
}

static fpm_status axis_range(const wloader *L, fpm_sweep_axis *ax, const fpm_ynode *map,
                             const char *path)
{
  const fpm_ynode *v[4];
  char p[FPM_SPATH_LEN];
  fpm_bound none = {FPM_BD_NONE, 0}, two = {FPM_BD_INCL, 2},
            max = {FPM_BD_INCL, FPM_SWEEP_MAX_CASES};
  long count = 0;
  int log_spacing = 0;
  fpm_status st = fpm_sc_fields(&L->c, map, path, "a range", range_keys, NULL, v);
  if (st) return st;
  for (int i = 0; i < 3; i++)
    if (!v[i]) return fpm_sc_missing(&L->c, map, fpm_sc_path(p, path, range_keys[i]), "a number");
  if ((st = fpm_sc_number(&L->c, v[0], fpm_sc_path(p, path, "from"), none, none, "", &ax->from)) ||
      (st = fpm_sc_number(&L->c, v[1], fpm_sc_path(p, path, "to"), none, none, "", &ax->to)) ||
      (st = fpm_sc_long(&L->c, v[2], fpm_sc_path(p, path, "count"), two, max, &count)))
    return st;
  if (v[3]) {
    if (!fpm_sc_is_word(v[3]) || (strcmp(v[3]->text, "linear") && strcmp(v[3]->text, "log")))
      return fpm_sc_expected(&L->c, v[3], fpm_sc_path(p, path, "spacing"), "linear or log");
    log_spacing = strcmp(v[3]->text, "log") == 0;
  }
  if (log_spacing && !(ax->from > 0 && ax->to > 0))
    return fpm_sc_error(&L->c, map, "%s: log spacing needs from > 0 and to > 0", path);
  ax->is_range = 1;
  ax->numeric = 1;
  ax->log_spacing = log_spacing;
  ax->count = (int)count;
  for (long i = 0; i < count; i++)
    if ((st = add_number(L, ax, range_value(ax, (double)i / (double)(count - 1))))) return st;
  return FPM_OK;
}

static fpm_status axis_rigid(const wloader *L, fpm_sweep_axis *ax, const fpm_ynode *v,
                             const char *path)
{
  if (!fpm_sc_is_word(v) || (strcmp(v->text, "true") && strcmp(v->text, "false")))
    return fpm_sc_expected(&L->c, v, path, "true or false");
  return strcmp(v->text, "true") ? FPM_OK : add_case(L, ax, "rigid", "model.modes=0", NAN);
}

/* Two axes on one key get "#2", "#3" in their column names. */
static void axis_name(fpm_sweep *sw, int a)
{
  char name[sizeof sw->ax[a].name];
  int same = 1;
  for (int b = 0; b < a; b++)
    same += strcmp(sw->ax[b].key, sw->ax[a].key) == 0;
  if (same > 1)
    snprintf(name, sizeof name, "%s#%d", sw->ax[a].key, same);
  else
    snprintf(name, sizeof name, "%s", sw->ax[a].key);
  memcpy(sw->ax[a].name, name, sizeof name);
}

static fpm_status one_axis(wloader *L, int a, const fpm_ynode *map)
{
  fpm_sweep_axis *ax = &L->sw->ax[a];
  const fpm_ynode *v[A_N];
  char path[FPM_SPATH_LEN], p[FPM_SPATH_LEN];
  snprintf(path, sizeof path, "axes[%d]", a + 1);
  ax->line = map->line;
  ax->col = map->col;
  fpm_status st = fpm_sc_fields(&L->c, map, path, "an axis", axis_keys, NULL, v);
  if (st) return st;
  int kinds = (v[A_VALUES] != NULL) + (v[A_RANGE] != NULL) + (v[A_MATERIALS] != NULL);
  if (kinds > 1)
    return fpm_sc_error(&L->c, map, "%s: give one of values, range and materials", path);
  if (!kinds && !v[A_RIGID]) return fpm_sc_missing(&L->c, map, path, "values, range or materials");
  if (v[A_KEY]) {
    const char *dot = fpm_sc_is_word(v[A_KEY]) ? strchr(v[A_KEY]->text, '.') : NULL;
    if (!dot || v[A_KEY]->len >= sizeof ax->key || strchr(v[A_KEY]->text, '='))
      return fpm_sc_expected(&L->c, v[A_KEY], fpm_sc_path(p, path, "key"),
                             "a config key section.key");
    snprintf(ax->key, sizeof ax->key, "%s", v[A_KEY]->text);
    if (study_key(ax->key) && !L->sw->study_path)
      return fpm_sc_error(&L->c, v[A_KEY],
                          "%s: a study, optimizer or problem key (%s) needs "
                          "sweep.reoptimize: it changes the study, not the system",
                          p, ax->key);
    L->sw->study_axes += study_key(ax->key);
  } else if (v[A_MATERIALS]) {
    snprintf(ax->key, sizeof ax->key, "link.material");
  } else if (kinds) {
    return fpm_sc_missing(&L->c, map, fpm_sc_path(p, path, "key"), "a config key section.key");
  } else {
    snprintf(ax->key, sizeof ax->key, "model.modes");
  }
  if (v[A_RIGID] && (st = axis_rigid(L, ax, v[A_RIGID], fpm_sc_path(p, path, "rigid")))) return st;
  ax->rigid = ax->ncases; /* the rigid case, if any, is the first */
  ax->numeric = v[A_VALUES] != NULL;
  if (v[A_VALUES]) st = axis_values(L, ax, v[A_VALUES], fpm_sc_path(p, path, "values"), 0);
  if (v[A_MATERIALS]) st = axis_values(L, ax, v[A_MATERIALS], fpm_sc_path(p, path, "materials"), 1);
  if (v[A_RANGE]) st = axis_range(L, ax, v[A_RANGE], fpm_sc_path(p, path, "range"));
  if (st) return st;
  if (!ax->ncases)
    return fpm_sc_error(&L->c, map, "%s: no cases (rigid: false and nothing else)", path);
  if (L->sw->lhs && (!ax->is_range || v[A_RIGID]))
    return fpm_sc_error(&L->c, map,
                        "%s: a Latin hypercube samples range axes only (no values, "
                        "materials or rigid)",
                        path);
  axis_name(L->sw, a);
  return FPM_OK;
}

static fpm_status parse_axes(wloader *L)
{
  const fpm_ynode *seq = L->axes;
  char what[64];
  snprintf(what, sizeof what, "a sequence of 1 to %d axes", FPM_SWEEP_MAX_AXES);
  if (seq->kind != FPM_YSEQ || seq->n == 0 || seq->n > FPM_SWEEP_MAX_AXES)
    return fpm_sc_expected(&L->c, seq, "axes", what);
  L->sw->naxes = (int)seq->n;
  for (int a = 0; a < L->sw->naxes; a++) {
    fpm_status st = one_axis(L, a, seq->item[a]);
    if (st) return st;
  }
  return FPM_OK;
}

/* sweep.segments cuts the chained last axis: it needs one, with at least
 * as many numeric cases as segments. */
static fpm_status check_segments(const wloader *L)
{
  const fpm_sweep *sw = L->sw;
  const fpm_ynode *v = L->val[K_SEGMENTS];
  if (!v) return FPM_OK;
  if (!sw->study_path || !sw->warm_start)
    return fpm_sc_error(&L->c, v,
                        "sweep.segments: only for a sweep with reoptimize and "
                        "warm_start: neighbour (it cuts the chain of warm starts)");
  if (sw->lhs)
    return fpm_sc_error(&L->c, v,
                        "sweep.segments: a Latin hypercube is not chained (its "
                        "samples are not neighbours): nothing to cut");
  const fpm_sweep_axis *ax = &sw->ax[sw->naxes - 1];
  if (!ax->numeric)
    return fpm_sc_error(&L->c, v,
                        "sweep.segments: the last axis (%s) is categorical (materials "
                        "or names), so it is not chained: nothing to cut",
                        ax->name);
  int n = ax->ncases - ax->rigid;
  if (sw->segments > n)
    return fpm_sc_error(&L->c, v,
                        "sweep.segments: %d segments of the last axis (%s), which has "
                        "%d numeric cases: give 1 to %d",
                        sw->segments, ax->name, n, n);
  return FPM_OK;
}

/* ---- points ---------------------------------------------------------------- */

static fpm_status alloc_points(wloader *L, long n)
{
  fpm_sweep *sw = L->sw;
  if (n > FPM_SWEEP_MAX_POINTS)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0,
                         "%s: %ld points; at most %d (split the sweep)", L->path, n,
                         FPM_SWEEP_MAX_POINTS);
  sw->npoints = (int)n;
  sw->pt = calloc((size_t)n, sizeof *sw->pt);
  if (!sw->pt) return nomem(L);
  for (long k = 0; k < n; k++)
    if (!(sw->pt[k].all = calloc((size_t)(sw->ncfg_sets + sw->naxes), sizeof(const char *))))
      return nomem(L);
  return FPM_OK;
}

/* Each point's --set list: the sweep's own first, then one per axis. */
static void fill_sets(fpm_sweep *sw)
{
  for (int k = 0; k < sw->npoints; k++) {
    int n = 0;
    for (int i = 0; i < sw->ncfg_sets; i++)
      sw->pt[k].all[n++] = sw->cfg_sets[i];
    for (int a = 0; a < sw->naxes; a++)
      sw->pt[k].all[n++] = sw->pt[k].set[a];
  }
}

static fpm_status factorial_points(wloader *L)
{
  fpm_sweep *sw = L->sw;
  long n = 1;
  for (int a = 0; a < sw->naxes; a++)
    if ((n *= sw->ax[a].ncases) > FPM_SWEEP_MAX_POINTS) break;
  fpm_status st = alloc_points(L, n);
  if (st) return st;
  for (int k = 0; k < sw->npoints; k++) {
    long r = k;
    for (int a = sw->naxes - 1; a >= 0; a--) {
      int c = (int)(r % sw->ax[a].ncases);
      r /= sw->ax[a].ncases;
      fpm_sweep_point *p = &sw->pt[k];
      p->label[a] = dup_str(sw->ax[a].label[c]);
      p->set[a] = dup_str(sw->ax[a].set[c]);
      p->value[a] = sw->ax[a].value[c];
      if (!p->label[a] || !p->set[a]) return nomem(L);
    }
  }
  return FPM_OK;
}

static fpm_status lhs_points(wloader *L)
{
  fpm_sweep *sw = L->sw;
  uint64_t s = sw->seed;
  int n = (int)sw->samples;
  int *perm = malloc((size_t)n * sizeof *perm);
  fpm_status st = perm ? alloc_points(L, n) : nomem(L);
  for (int a = 0; st == FPM_OK && a < sw->naxes; a++) {
    fpm_sweep_axis *ax = &sw->ax[a];
    fpm_random_permutation(&s, perm, n); /* the same stream on every machine */
    for (int k = 0; k < n && st == FPM_OK; k++) {
      char num[40], set[160];
      double x = range_value(ax, (perm[k] + fpm_random_uniform(&s)) / n);
      fpm_num_text(x, num, sizeof num);
      snprintf(set, sizeof set, "%s=%s", ax->key, num);
      sw->pt[k].label[a] = dup_str(num);
      sw->pt[k].set[a] = dup_str(set);
      sw->pt[k].value[a] = x;
      if (!sw->pt[k].label[a] || !sw->pt[k].set[a]) st = nomem(L);
    }
  }
  free(perm);
  return st;
}

/* Load every point's config once: a bad value is bad input now, named with
 * the point, not a failed point later. */
/* The error E (status ST) of point K, with the axis whose value it is
 * about, if one is. */
static fpm_status point_error(const wloader *L, int k, fpm_status st, const fpm_error *e)
{
  const fpm_sweep *sw = L->sw;
  int bad = -1;
  for (int a = 0; a < sw->naxes; a++)
    if (strstr(e->msg, sw->pt[k].set[a])) bad = a;
  char where[512] = "";
  for (int a = 0; a < sw->naxes; a++)
    snprintf(where + strlen(where), sizeof where - strlen(where), "%s%s = %s", a ? ", " : "",
             sw->ax[a].name, sw->pt[k].label[a]);
  if (bad < 0)
    return fpm_error_set(L->c.err, st, -1, 0, "%s: point %d (%s): %s", L->path, k + 1, where,
                         e->msg);
  return fpm_error_set(L->c.err, st, -1, 0, "%s:%d:%d: axes[%d]: point %d (%s): %s", L->path,
                       sw->ax[bad].line, sw->ax[bad].col, bad + 1, k + 1, where, e->msg);
}

static fpm_status check_points(wloader *L)
{
  fpm_sweep *sw = L->sw;
  for (int k = 0; k < sw->npoints; k++) {
    fpm_config *cfg;
    fpm_error e;
    fpm_status st = fpm_sweep_point_config(sw, k, &cfg, &e);
    if (st) return point_error(L, k, st, &e);
    int r = fpm_config_params(cfg)->modes;
    if (r > sw->max_modes) sw->max_modes = r;
    sw->pt[k].rigid = r == 0;
    fpm_config_free(cfg);
    fpm_study *study = NULL; /* an axis of the study's keys: its values checked too */
    if (sw->study_axes && (st = point_study(sw, k, &study, &e)) != FPM_OK)
      return point_error(L, k, st, &e);
    fpm_study_free(study);
  }
  return FPM_OK;
}

/* ---- the source text ---------------------------------------------------------- */

static fpm_status make_source(wloader *L)
{
  fpm_sweep *sw = L->sw;
  fpm_config *cfg;
  fpm_error e;
  size_t size = 0;
  FILE *f = open_memstream(&sw->source, &size);
  if (!f) return nomem(L);
  fprintf(f, "# ---- %s ----\n", L->path);
  fwrite(L->text, 1, L->len, f);
  if (L->len && L->text[L->len - 1] != '\n') fputc('\n', f);
  if (fpm_config_load(sw->system_path, NULL, 0, &cfg, &e) == FPM_OK) {
    fputs(fpm_config_source_text(cfg), f);
    fpm_config_free(cfg);
  }
  for (int i = 0; i < sw->ncfg_sets; i++)
    fprintf(f, "# --set %s\n", sw->cfg_sets[i]);
  for (int i = 0; i < sw->nstudy_sets; i++)
    fprintf(f, "# --set %s\n", sw->study_sets[i]);
  int bad = ferror(f);
  if (fclose(f) || bad) return nomem(L);
  return FPM_OK;
}

/* ---- the sweep object ---------------------------------------------------------- */

fpm_status fpm_sweep_load(const char *path, const char *const *sets, int nsets, fpm_sweep **out,
                          fpm_error *err)
{
  if (!out || !path || nsets < 0 || (nsets && !sets))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_sweep_load: bad arguments");
  *out = NULL;
  wloader L;
  memset(&L, 0, sizeof L);
  L.c.err = err;
  L.c.file = path;
  L.path = path;
  L.sw = calloc(1, sizeof *L.sw);
  if (!L.sw) return nomem(&L);
  fpm_status st = read_sweep(&L, sets, nsets);
  if (!st) st = sweep_keys_values(&L);
  if (!st) st = parse_axes(&L);
  if (!st) st = L.sw->lhs ? lhs_points(&L) : factorial_points(&L);
  if (!st) fill_sets(L.sw);
  if (!st) st = check_segments(&L);
  if (!st) st = check_points(&L);
  /* After the points: the Eq. (34) margins of the largest r are metrics. */
  if (!st && L.spec)
    st = fpm_sweep_spec_parse(&L.c, L.spec, L.sw->lhs, FPM_M_EQ34_MARGIN + L.sw->max_modes,
                              &L.sw->spec);
  if (!st) st = make_source(&L);
  fpm_yarena_free(&L.docs);
  free(L.dir);
  free(L.text);
  if (st) {
    fpm_sweep_free(L.sw);
    return st;
  }
  if (err) fpm_error_clear(err);
  *out = L.sw;
  return FPM_OK;
}

void fpm_sweep_free(fpm_sweep *sw)
{
  if (!sw) return;
  for (int a = 0; a < sw->naxes; a++)
    for (int c = 0; c < sw->ax[a].ncases; c++) {
      free(sw->ax[a].label[c]);
      free(sw->ax[a].set[c]);
    }
  for (int k = 0; sw->pt && k < sw->npoints; k++) {
    for (int a = 0; a < sw->naxes; a++) {
      free(sw->pt[k].label[a]);
      free(sw->pt[k].set[a]);
    }
    free((void *)sw->pt[k].all);
  }
  free(sw->pt);
  free(sw->cfg_sets);
  free(sw->study_sets);
  free(sw->name);
  free(sw->system_path);
  free(sw->study_path);
  free(sw->source);
  free(sw);
}

/* The range value at u in [0, 1] (linear or logarithmic spacing). */
static double range_value(const fpm_sweep_axis *ax, double u)
{
  if (u <= 0.0) return ax->from;
  if (u >= 1.0) return ax->to;
  /* from · (to/from)^u: within a few ulps, where exp(log …) would lose
   * |ln x| ulps. */
  if (ax->log_spacing) return ax->from * pow(ax->to / ax->from, u);
  return ax->from + u * (ax->to - ax->from);
}

const char *fpm_sweep_name(const fpm_sweep *sw)
{
  return sw->name;
}
int fpm_sweep_npoints(const fpm_sweep *sw)
{
  return sw->npoints;
}
int fpm_sweep_naxes(const fpm_sweep *sw)
{
  return sw->naxes;
}
const char *fpm_sweep_axis_name(const fpm_sweep *sw, int a)
{
  return sw->ax[a].name;
}
const char *fpm_sweep_point_label(const fpm_sweep *sw, int k, int a)
{
  return sw->pt[k].label[a];
}
double fpm_sweep_point_value(const fpm_sweep *sw, int k, int a)
{
  return sw->pt[k].value[a];
}

int fpm_sweep_point_sets(const fpm_sweep *sw, int k, const char *const **sets)
{
  *sets = sw->pt[k].all;
  return sw->ncfg_sets + sw->naxes;
}

fpm_status fpm_sweep_point_config(const fpm_sweep *sw, int k, fpm_config **out, fpm_error *err)
{
  const char *const *all;
  int n = fpm_sweep_point_sets(sw, k, &all), m = 0;
  const char **sets = malloc(((size_t)n + 1) * sizeof *sets);
  if (!sets) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  for (int i = 0; i < n; i++)
    if (!study_key(all[i])) sets[m++] = all[i]; /* the study's keys are not the system's */
  fpm_status st = fpm_config_load(sw->system_path, sets, m, out, err);
  free(sets);
  return st;
}

const char **fpm_sweep_study_sets(const fpm_sweep *sw, int k, int *n, char **sysset)
{
  const char *const *psets;
  int np = fpm_sweep_point_sets(sw, k, &psets);
  const char **sets = malloc((size_t)(1 + sw->nstudy_sets + np) * sizeof *sets);
  *sysset = fpm_path_printf("study.system=%s", sw->system_path);
  if (!sets || !*sysset) {
    free(sets);
    free(*sysset);
    *sysset = NULL;
    return NULL;
  }
  /* The sweep's system, its study and optimizer --set, then the point's. */
  sets[0] = *sysset;
  memcpy(sets + 1, sw->study_sets, (size_t)sw->nstudy_sets * sizeof *sets);
  memcpy(sets + 1 + sw->nstudy_sets, psets, (size_t)np * sizeof *sets);
  *n = 1 + sw->nstudy_sets + np;
  return sets;
}

/* The re-optimized study of point k (sweep.reoptimize), loaded afresh: the
 * sweep's system under it, the sweep's study --set, then the point's. */
static fpm_status point_study(const fpm_sweep *sw, int k, fpm_study **out, fpm_error *err)
{
  char *sysset;
  int n;
  const char **sets = fpm_sweep_study_sets(sw, k, &n, &sysset);
  fpm_status st = sets ? fpm_study_load(sw->study_path, sets, n, out, err)
                       : fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  free(sets);
  free(sysset);
  return st;
}
