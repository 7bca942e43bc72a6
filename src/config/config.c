/* config.c — load a config: read the file and its chain of bases, merge
 * them key by key with the --set overrides, validate every key against the
 * schema (study/schema.h), run the cross-key checks, and print a config
 * back (fpm_config_write_yaml).
 *
 * Merging keeps, for every schema key, the YAML node that set it last; the
 * node carries its file, line and column, so a value is checked only once
 * (where it wins) and every message points at the text that caused it.
 *
 * A layer is one file or one --set, applied base first.  Within a layer,
 * link.material: NAME first stores the nodes of the library entry NAME
 * (study/materials.h) for density, youngs_modulus and yield_strength, and
 * then the layer's own keys are stored over them.  So a later layer's
 * material beats an earlier layer's explicit density, and an explicit key
 * beats the material of its own layer.
 */
#include "flexpm/config.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "flexpm/files.h"
#include "flexpm/numbers.h"
#include "materials.h"
#include "flexpm/schema.h"
#include "flexpm/yaml_tree.h"

/* A config may name a base, which may name a base, ... up to this depth. */
#define FPM_MAX_BASE_DEPTH 8
/* A config is a page of text; anything far larger is not one. */

struct fpm_config {
  fpm_params params;
  char *name;
  char *source;
};

/* ---- growing string ---------------------------------------------------- */

typedef struct {
  char *s;
  size_t len, cap;
  int failed; /* an allocation failed; checked once at the end */
} strbuf;

static void sb_add(strbuf *b, const char *s, size_t n)
{
  if (b->failed) return;
  if (b->len + n + 1 > b->cap) {
    size_t cap = b->cap ? b->cap : 1024;
    char *t;
    while (cap < b->len + n + 1)
      cap *= 2;
    if (!(t = realloc(b->s, cap))) {
      b->failed = 1;
      return;
    }
    b->s = t;
    b->cap = cap;
  }
  memcpy(b->s + b->len, s, n);
  b->len += n;
  b->s[b->len] = '\0';
}

static void sb_puts(strbuf *b, const char *s)
{
  sb_add(b, s, strlen(s));
}

/* Append S with control characters as \xNN, so that a --set value or a file
 * name cannot end the comment line it is put on. */
static void sb_escaped(strbuf *b, const char *s)
{
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    char hex[5];
    if (c < 0x20 || c == 0x7f) {
      snprintf(hex, sizeof hex, "\\x%02X", c);
      sb_puts(b, hex);
    } else {
      sb_add(b, s, 1);
    }
  }
}

/* ---- the loader -------------------------------------------------------- */

typedef fpm_file_id file_id;

typedef struct {
  fpm_yarena docs;                 /* every document read; val[] points into them */
  const fpm_ynode *val[FPM_NKEYS]; /* winning node per key, NULL = unset */
  long order[FPM_NKEYS];           /* when val[i] was set (1, 2, ...) */
  long nset;
  const char *top;                           /* name of the top config, for messages */
  const char *chain[FPM_MAX_BASE_DEPTH + 1]; /* files being loaded */
  file_id id[FPM_MAX_BASE_DEPTH + 1];        /* and their identities */
  strbuf src;
  fpm_ydoc *lib; /* the material library, once named */
  fpm_error *err;
} loader;

static void loader_free(loader *ld)
{
  fpm_yarena_free(&ld->docs);
  free(ld->src.s);
}

static fpm_status nomem(loader *ld)
{
  return fpm_error_set(ld->err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

/* Parse TEXT as a document the loader keeps until the end. */
static fpm_status parse_doc(loader *ld, const char *text, size_t len, const char *name, int has_pos,
                            fpm_ydoc **out)
{
  return fpm_yarena_parse(&ld->docs, text, len, name, has_pos, out, ld->err);
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
/* "LOC: message" for node N of the input, or "TOP: message" when N is NULL
 * (a value that no file set, like a missing key). */
static fpm_status
node_error(loader *ld, const fpm_ynode *n, const char *fmt, ...)
{
  char loc[FPM_YESC_LEN], msg[FPM_ERRMSG_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (n)
    fpm_yloc(n, loc, sizeof loc);
  else
    fpm_yescape(ld->top, strlen(ld->top), FPM_YNAME_MAX, loc, sizeof loc);
  return fpm_error_set(ld->err, FPM_ERR_CONFIG, -1, 0, "%s: %s", loc, msg);
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
/* "--set '...': message". */
static fpm_status
set_error(loader *ld, const char *label, const char *fmt, ...)
{
  char msg[FPM_ERRMSG_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return fpm_error_set(ld->err, FPM_ERR_CONFIG, -1, 0, "%s: %s", label, msg);
}

static char *esc(const char *s, char *buf, size_t size)
{
  return fpm_yescape(s, strlen(s), FPM_YVALUE_MAX, buf, size);
}

static char *esc_name(const char *s, char *buf, size_t size)
{
  return fpm_yescape(s, strlen(s), FPM_YNAME_MAX, buf, size);
}

static void set_value(loader *ld, int key, const fpm_ynode *v)
{
  ld->val[key] = v;
  ld->order[key] = ++ld->nset;
}

/* ---- the material library --------------------------------------------- */

/* The built-in library, parsed and checked when a config first names a
 * material; kept with the documents, since its nodes become values. */
static fpm_status library(loader *ld)
{
  size_t len;
  const char *text = fpm_matlib_text(&len);
  fpm_status st;
  fpm_ydoc *lib;
  if (ld->lib) return FPM_OK;
  if ((st = fpm_matlib_parse(text, len, &lib, ld->err)) ||
      (st = fpm_yarena_keep(&ld->docs, lib, ld->err)))
    return st;
  ld->lib = lib;
  return FPM_OK;
}

static fpm_status unknown_material(loader *ld, const fpm_ynode *v)
{
  char names[FPM_ERRMSG_LEN / 2], got[FPM_YESC_LEN];
  fpm_matlib_names(ld->lib, names, sizeof names);
  return node_error(ld, v,
                    "link.material: expected one of the materials in %s (%s) "
                    "or custom, got %s",
                    FPM_MATLIB_NAME, names, fpm_ydescribe(v, got, sizeof got));
}

/* Value V of link.material (key KEY) in the layer being applied: store the
 * library values of that material, which the layer's own link keys then
 * override.  custom stores nothing, so the values stay as they were. */
static fpm_status apply_material(loader *ld, int key, const fpm_ynode *v)
{
  fpm_params label;
  const fpm_ynode *entry;
  fpm_status st = fpm_key_store(&fpm_keys[key], v, &label, ld->err);
  int i;
  if (st) return st;
  if (strcmp(label.material, "custom") == 0) return FPM_OK;
  if ((st = library(ld))) return st;
  entry = fpm_matlib_find(ld->lib, label.material, strlen(label.material));
  if (!entry) return unknown_material(ld, v);
  for (i = 0; fpm_matlib_keys[i]; i++)
    set_value(ld, fpm_key_find("link", fpm_matlib_keys[i]),
              fpm_matlib_value(entry, fpm_matlib_keys[i]));
  return FPM_OK;
}

/* ---- applying one document --------------------------------------------- */

/* Keys must be plain strings; anything else is reported at the key. */
static fpm_status check_key_node(loader *ld, const fpm_ynode *k)
{
  char got[FPM_YESC_LEN];
  if (k->kind == FPM_YSCALAR && k->len == strlen(k->text)) return FPM_OK;
  return node_error(ld, k, "expected a key name, got %s", fpm_ydescribe(k, got, sizeof got));
}

/* Check the keys of section SEC, then store its values: the material's
 * first (apply_material), so that the section's own keys override them. */
static fpm_status apply_section(loader *ld, const char *sec, const fpm_ynode *map)
{
  const fpm_ynode *seen[FPM_NKEYS] = {0}, *val[FPM_NKEYS];
  char known[FPM_ERRMSG_LEN], name[FPM_YESC_LEN];
  int keys[FPM_NKEYS], n = 0, j, material = fpm_key_find("link", "material");
  size_t i;
  for (i = 0; i + 1 < map->n; i += 2) {
    const fpm_ynode *k = map->item[i];
    fpm_status st = check_key_node(ld, k);
    int key;
    if (st) return st;
    key = fpm_key_find(sec, k->text);
    if (key < 0) {
      fpm_section_keys(sec, known, sizeof known);
      return node_error(ld, k, "%s.%s: unknown key (the keys of %s are: %s)", sec,
                        esc(k->text, name, sizeof name), sec, known);
    }
    /* Unknown keys fail first, so this loop sees at most FPM_NKEYS keys. */
    if (seen[key])
      return node_error(ld, k, "%s.%s: duplicate key (first at line %d, column %d)", sec, k->text,
                        seen[key]->line, seen[key]->col);
    seen[key] = k;
    keys[n] = key;
    val[n++] = map->item[i + 1];
  }
  for (j = 0; j < n; j++)
    if (keys[j] == material) {
      fpm_status st = apply_material(ld, material, val[j]);
      if (st) return st;
    }
  for (j = 0; j < n; j++)
    set_value(ld, keys[j], val[j]);
  return FPM_OK;
}

static fpm_status apply_sections(loader *ld, const fpm_ynode *root)
{
  const fpm_ynode *seen[FPM_NSECTIONS] = {0};
  char known[FPM_ERRMSG_LEN], name[FPM_YESC_LEN], got[FPM_YESC_LEN];
  size_t i;
  for (i = 0; i + 1 < root->n; i += 2) {
    const fpm_ynode *k = root->item[i], *v = root->item[i + 1];
    fpm_status st;
    int s;
    if (strcmp(k->text, "base") == 0) continue; /* read by find_base */
    if ((s = fpm_section_find(k->text)) < 0) {
      fpm_section_names(known, sizeof known);
      return node_error(ld, k, "unknown section '%s' (known: base, %s)",
                        esc(k->text, name, sizeof name), known);
    }
    if (seen[s])
      return node_error(ld, k, "%s: duplicate section (first at line %d, column %d)", k->text,
                        seen[s]->line, seen[s]->col);
    seen[s] = k;
    if (v->kind != FPM_YMAP) {
      fpm_section_keys(k->text, known, sizeof known);
      return node_error(ld, v, "%s: expected a mapping of keys (%s), got %s", k->text, known,
                        fpm_ydescribe(v, got, sizeof got));
    }
    if ((st = apply_section(ld, k->text, v))) return st;
  }
  return FPM_OK;
}

/* The root must be a mapping of sections; an empty document is one too. */
static fpm_status check_root(loader *ld, const fpm_ynode *root)
{
  char got[FPM_YESC_LEN], known[FPM_ERRMSG_LEN];
  size_t i;
  if (root->kind != FPM_YMAP) {
    fpm_section_names(known, sizeof known);
    return node_error(ld, root, "expected a mapping of sections (base, %s), got %s", known,
                      fpm_ydescribe(root, got, sizeof got));
  }
  for (i = 0; i + 1 < root->n; i += 2) {
    fpm_status st = check_key_node(ld, root->item[i]);
    if (st) return st;
  }
  return FPM_OK;
}

static int is_empty_doc(const fpm_ynode *root)
{
  return root->kind == FPM_YSCALAR && root->style == FPM_YPLAIN && root->len == 0;
}

/* The value node of `base:`, or NULL; a second `base:` is an error. */
static fpm_status find_base(loader *ld, const fpm_ynode *root, const fpm_ynode **base)
{
  const fpm_ynode *key = NULL;
  char got[FPM_YESC_LEN];
  size_t i;
  *base = NULL;
  for (i = 0; i + 1 < root->n; i += 2) {
    const fpm_ynode *k = root->item[i];
    if (strcmp(k->text, "base") != 0) continue;
    if (key)
      return node_error(ld, k, "base: duplicate key (first at line %d, column %d)", key->line,
                        key->col);
    key = k;
    *base = root->item[i + 1];
  }
  if (*base &&
      ((*base)->kind != FPM_YSCALAR || (*base)->style == FPM_YBLOCK || (*base)->len == 0 ||
       (*base)->len != strlen((*base)->text)))
    return node_error(ld, *base, "base: expected a file name, got %s",
                      fpm_ydescribe(*base, got, sizeof got));
  return FPM_OK;
}

/* ---- files and bases --------------------------------------------------- */

static fpm_status load_text(loader *ld, const char *text, size_t len, const char *name,
                            const char *dir, int depth);

/* A base that is already being loaded closes a cycle. */
static fpm_status check_cycle(loader *ld, const fpm_ynode *from, const char *path, file_id id,
                              int depth)
{
  char chain[FPM_ERRMSG_LEN] = "", n[FPM_YESC_LEN];
  int i, hit = -1;
  for (i = 0; i < depth; i++)
    if (id.known && ld->id[i].known && id.dev == ld->id[i].dev && id.ino == ld->id[i].ino) hit = i;
  if (hit < 0) return FPM_OK;
  for (i = hit; i < depth; i++) {
    size_t used = strlen(chain);
    snprintf(chain + used, sizeof chain - used, "%s -> ", esc_name(ld->chain[i], n, sizeof n));
  }
  {
    size_t used = strlen(chain);
    snprintf(chain + used, sizeof chain - used, "%s", esc_name(path, n, sizeof n));
  }
  return node_error(ld, from, "base: cycle of bases: %s", chain);
}

/* Load the base file PATH named by node FROM at nesting DEPTH (>= 1). */
static fpm_status load_base(loader *ld, const char *path, const fpm_ynode *from, int depth)
{
  char *text, *dir, n[FPM_YESC_LEN];
  size_t len;
  file_id id;
  fpm_status st;
  int e = fpm_file_read(path, &text, &len, &id);
  if (e == ENOMEM) return nomem(ld);
  if (e)
    return node_error(ld, from, "base: cannot read '%s': %s", esc_name(path, n, sizeof n),
                      fpm_file_strerror(e));
  dir = fpm_path_dir(path);
  st = dir ? check_cycle(ld, from, path, id, depth) : nomem(ld);
  if (st == FPM_OK) {
    ld->id[depth] = id;
    st = load_text(ld, text, len, path, dir, depth);
  }
  free(dir);
  free(text);
  return st;
}

/* Resolve and load the base named by node BASE of a file at DEPTH. */
static fpm_status load_named_base(loader *ld, const fpm_ynode *base, const char *dir, int depth)
{
  char *path;
  fpm_status st;
  if (depth >= FPM_MAX_BASE_DEPTH)
    return node_error(ld, base, "base: more than %d levels of base files", FPM_MAX_BASE_DEPTH);
  if (!(path = fpm_path_join(dir, base->text))) return nomem(ld);
  st = load_base(ld, path, base, depth + 1);
  free(path);
  return st;
}

static void add_source(loader *ld, const char *text, size_t len, const char *name)
{
  sb_puts(&ld->src, "# ---- ");
  sb_escaped(&ld->src, name);
  sb_puts(&ld->src, " ----\n");
  sb_add(&ld->src, text, len);
  if (len && text[len - 1] != '\n') sb_puts(&ld->src, "\n");
}

/* Load one config text NAME (its base first), relative paths from DIR. */
static fpm_status load_text(loader *ld, const char *text, size_t len, const char *name,
                            const char *dir, int depth)
{
  fpm_ydoc *doc;
  const fpm_ynode *base;
  fpm_status st = parse_doc(ld, text, len, name, 1, &doc);
  if (st) return st;
  ld->chain[depth] = doc->name;
  if (is_empty_doc(doc->root)) {
    add_source(ld, text, len, name);
    return FPM_OK;
  }
  if ((st = check_root(ld, doc->root))) return st;
  if ((st = find_base(ld, doc->root, &base))) return st;
  if (base && (st = load_named_base(ld, base, dir, depth))) return st;
  add_source(ld, text, len, name);
  return apply_sections(ld, doc->root);
}

/* ---- --set ------------------------------------------------------------- */

/* Find section.key of a --set; LHS is the text before '=' (N bytes). */
static fpm_status set_target(loader *ld, const char *label, const char *lhs, size_t n, int *key)
{
  char sec[64], name[64], known[FPM_ERRMSG_LEN], e[FPM_YESC_LEN];
  const char *dot = memchr(lhs, '.', n);
  size_t ns = dot ? (size_t)(dot - lhs) : 0, nk = dot ? n - ns - 1 : 0;
  *key = -1;
  if (!dot) return set_error(ld, label, "expected section.key=value");
  snprintf(sec, sizeof sec, "%.*s", (int)(ns < 63 ? ns : 63), lhs);
  snprintf(name, sizeof name, "%.*s", (int)(nk < 63 ? nk : 63), dot + 1);
  if (ns > 63 || fpm_section_find(sec) < 0) {
    fpm_section_names(known, sizeof known);
    return set_error(ld, label, "unknown section '%s' (known: %s)", esc(sec, e, sizeof e), known);
  }
  *key = nk > 63 ? -1 : fpm_key_find(sec, name);
  if (*key < 0) {
    fpm_section_keys(sec, known, sizeof known);
    return set_error(ld, label, "%s.%s: unknown key (the keys of %s are: %s)", sec,
                     esc(name, e, sizeof e), sec, known);
  }
  return FPM_OK;
}

static fpm_status apply_set(loader *ld, const char *set)
{
  char label[FPM_YESC_LEN], e[FPM_YESC_LEN];
  const char *eq = strchr(set, '=');
  fpm_ydoc *doc;
  fpm_status st;
  int key;
  snprintf(label, sizeof label, "--set '%s'", fpm_yescape(set, strlen(set), 120, e, sizeof e));
  if (!eq) return set_error(ld, label, "expected section.key=value");
  if ((st = set_target(ld, label, set, (size_t)(eq - set), &key))) return st;
  st = parse_doc(ld, eq + 1, strlen(eq + 1), label, 0, &doc);
  if (st) return st;
  /* One --set is one layer: a material's values, then nothing to override
   * them but later --set options. */
  if (key == fpm_key_find("link", "material") && (st = apply_material(ld, key, doc->root)))
    return st;
  set_value(ld, key, doc->root);
  sb_puts(&ld->src, "# --set ");
  sb_escaped(&ld->src, set);
  sb_puts(&ld->src, "\n");
  return FPM_OK;
}

/* ---- validation -------------------------------------------------------- */

static fpm_status store_default(loader *ld, int key, fpm_params *p)
{
  const fpm_key *k = &fpm_keys[key];
  char name[128];
  fpm_ydoc *doc;
  fpm_status st;
  snprintf(name, sizeof name, "default of %s.%s", k->section, k->name);
  if ((st = parse_doc(ld, k->def, strlen(k->def), name, 0, &doc))) return st;
  return fpm_key_store(k, doc->root, p, ld->err);
}

static fpm_status store_all(loader *ld, fpm_params *p)
{
  char what[256];
  int i;
  memset(p, 0, sizeof *p); /* also eta0: the move starts undeformed */
  for (i = 0; i < FPM_NKEYS; i++) {
    const fpm_key *k = &fpm_keys[i];
    fpm_status st;
    if (ld->val[i])
      st = fpm_key_store(k, ld->val[i], p, ld->err);
    else if (k->def)
      st = store_default(ld, i, p);
    else {
      fpm_key_describe(k, what, sizeof what);
      st = node_error(ld, NULL, "%s.%s: missing required value (%s)", k->section, k->name, what);
    }
    if (st) return st;
  }
  return FPM_OK;
}

/* Relations between keys that single-key bounds cannot express.  The
 * pose itself (inverse kinematics, singularity) is checked by the model. */
typedef struct {
  const char *sec_a, *key_a, *sec_b, *key_b;
  int strict; /* 1: a < b, 0: a <= b */
  const char *why;
} cross_check;

static const cross_check cross_checks[] = {
  {"pzt", "a1", "pzt", "a2", 1, NULL},
  {"pzt", "a2", "manipulator", "link_length", 0, "patch outside the link"},
  {"pzt", "width", "link", "width", 0, "patch wider than the link"},
  {"simulation", "output_dt", "simulation", "horizon", 0, NULL},
  {"trajectory", "duration", "simulation", "horizon", 0, NULL},
};

/* The value of a key as written, or as stored when it came from a
 * default (then it has no text). */
static char *written(loader *ld, int key, double v, char *buf, size_t size)
{
  const fpm_ynode *n = ld->val[key];
  if (n && n->kind == FPM_YSCALAR) return fpm_yescape(n->text, n->len, FPM_YVALUE_MAX, buf, size);
  return fpm_num_text(v, buf, size);
}

static fpm_status check_pair(loader *ld, const cross_check *c, const fpm_params *p)
{
  int a = fpm_key_find(c->sec_a, c->key_a), b = fpm_key_find(c->sec_b, c->key_b);
  double va = *(const double *)((const char *)p + fpm_keys[a].offset);
  double vb = *(const double *)((const char *)p + fpm_keys[b].offset);
  char ta[FPM_YESC_LEN], tb[FPM_YESC_LEN];
  if (c->strict ? va < vb : va <= vb) return FPM_OK;
  /* Point at whichever of the two keys was set last: that is the edit
   * that broke the relation. */
  return node_error(ld, ld->val[ld->order[a] >= ld->order[b] ? a : b],
                    "%s.%s (%s) must %s %s.%s (%s)%s%s", c->sec_a, c->key_a,
                    written(ld, a, va, ta, sizeof ta), c->strict ? "be less than" : "not exceed",
                    c->sec_b, c->key_b, written(ld, b, vb, tb, sizeof tb), c->why ? ": " : "",
                    c->why ? c->why : "");
}

/* The trajectory table is held in memory: bound its size. */
static fpm_status check_samples(loader *ld, const fpm_params *p)
{
  int a = fpm_key_find("simulation", "output_dt"), b = fpm_key_find("simulation", "horizon");
  double n = p->horizon / p->output_dt;
  char ta[FPM_YESC_LEN], tb[FPM_YESC_LEN];
  if (n <= FPM_MAX_SAMPLES) return FPM_OK;
  return node_error(ld, ld->val[ld->order[a] >= ld->order[b] ? a : b],
                    "simulation.output_dt (%s) gives %.0f samples over simulation.horizon "
                    "(%s); at most %d are allowed",
                    written(ld, a, p->output_dt, ta, sizeof ta), n,
                    written(ld, b, p->horizon, tb, sizeof tb), FPM_MAX_SAMPLES);
}

/* The sampled controller needs at least 10 samples in the move
 * (docs/servo.md 4); 0 is the continuous controller. */
static fpm_status check_sample_rate(loader *ld, const fpm_params *p)
{
  int a = fpm_key_find("control", "sample_rate"), b = fpm_key_find("trajectory", "duration");
  char ta[FPM_YESC_LEN], tb[FPM_YESC_LEN];
  if (p->sample_rate == 0.0 || p->sample_rate * p->duration >= 10.0) return FPM_OK;
  return node_error(ld, ld->val[a],
                    "control.sample_rate: expected 0 (continuous) or a number "
                    ">= 10/trajectory.duration = %.6g [Hz], got %s (trajectory.duration %s)",
                    10.0 / p->duration, written(ld, a, p->sample_rate, ta, sizeof ta),
                    written(ld, b, p->duration, tb, sizeof tb));
}

static fpm_status check_all(loader *ld, const fpm_params *p)
{
  size_t i;
  fpm_status st;
  for (i = 0; i < sizeof cross_checks / sizeof cross_checks[0]; i++) {
    st = check_pair(ld, &cross_checks[i], p);
    if (st) return st;
  }
  if ((st = check_sample_rate(ld, p))) return st;
  return check_samples(ld, p);
}

/* ---- the config object ------------------------------------------------- */

/* The base name of NAME without directory and .yaml/.yml. */
static char *config_name(const char *name)
{
  const char *slash = strrchr(name, '/');
  const char *b = slash ? slash + 1 : name;
  size_t n = strlen(b);
  char *s;
  if (n > 5 && strcmp(b + n - 5, ".yaml") == 0)
    n -= 5;
  else if (n > 4 && strcmp(b + n - 4, ".yml") == 0)
    n -= 4;
  if (!(s = malloc(n + 1))) return NULL;
  memcpy(s, b, n);
  s[n] = '\0';
  return s;
}

/* After the top text is loaded: --set, validation, the config object. */
static fpm_status finish(loader *ld, const char *const *sets, int nsets, fpm_config **out)
{
  fpm_config *c;
  fpm_status st;
  int i;
  for (i = 0; i < nsets; i++)
    if ((st = apply_set(ld, sets[i]))) return st;
  if (!(c = calloc(1, sizeof *c))) return nomem(ld);
  if ((st = store_all(ld, &c->params)) || (st = check_all(ld, &c->params))) {
    free(c);
    return st;
  }
  c->name = config_name(ld->top);
  if (!c->name || ld->src.failed) {
    fpm_config_free(c);
    return nomem(ld);
  }
  c->source = ld->src.s;
  ld->src.s = NULL;
  *out = c;
  return FPM_OK;
}

static fpm_status check_args(const char *const *sets, int nsets, fpm_config **out, fpm_error *err)
{
  int i;
  if (out) *out = NULL;
  if (!out || nsets < 0 || (nsets > 0 && !sets))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_config_load: bad arguments");
  for (i = 0; i < nsets; i++)
    if (!sets[i])
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_config_load: sets[%d] is NULL", i);
  return FPM_OK;
}

fpm_status fpm_config_load(const char *path, const char *const *sets, int nsets, fpm_config **out,
                           fpm_error *err)
{
  loader ld;
  char *text = NULL, *dir = NULL, n[FPM_YESC_LEN];
  size_t len;
  fpm_status st = check_args(sets, nsets, out, err);
  int e;
  if (st) return st;
  if (!path) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_config_load: no path");
  memset(&ld, 0, sizeof ld);
  ld.err = err;
  ld.top = path;
  if ((e = fpm_file_read(path, &text, &len, &ld.id[0])))
    return e == ENOMEM ? nomem(&ld)
                       : fpm_error_set(err, FPM_ERR_CONFIG, -1, 0, "%s: cannot read: %s",
                                       esc_name(path, n, sizeof n), fpm_file_strerror(e));
  if (!(dir = fpm_path_dir(path)))
    st = nomem(&ld);
  else if (!(st = load_text(&ld, text, len, path, dir, 0)))
    st = finish(&ld, sets, nsets, out);
  free(dir);
  free(text);
  loader_free(&ld);
  return st;
}

fpm_status fpm_config_load_string(const char *text, const char *name, const char *const *sets,
                                  int nsets, fpm_config **out, fpm_error *err)
{
  loader ld;
  fpm_status st = check_args(sets, nsets, out, err);
  if (st) return st;
  if (!text) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_config_load_string: no text");
  memset(&ld, 0, sizeof ld);
  ld.err = err;
  ld.top = name ? name : "<string>";
  /* A base named in a string is relative to the current directory. */
  if (!(st = load_text(&ld, text, strlen(text), ld.top, "", 0))) st = finish(&ld, sets, nsets, out);
  loader_free(&ld);
  return st;
}

void fpm_config_free(fpm_config *c)
{
  if (!c) return;
  free(c->name);
  free(c->source);
  free(c);
}

const fpm_params *fpm_config_params(const fpm_config *c)
{
  return &c->params;
}

const char *fpm_config_name(const fpm_config *c)
{
  return c->name;
}

const char *fpm_config_source_text(const fpm_config *c)
{
  return c->source;
}

/* ---- writing ----------------------------------------------------------- */

static int write_key(const fpm_key *k, const fpm_params *p, FILE *f)
{
  fpm_params def;
  fpm_params_default(&def);
  if (k->optional && fpm_key_same(k, p, &def)) return 0; /* at its default */
  if (fprintf(f, "  %s: ", k->name) < 0 || fpm_key_print(k, p, f) < 0) return -1;
  if (k->unit[0] && fprintf(f, "  # [%s] %s\n", k->unit, k->help) < 0) return -1;
  if (!k->unit[0] && fprintf(f, "  # %s\n", k->help) < 0) return -1;
  return 0;
}

int fpm_config_write_yaml(const fpm_params *p, FILE *f)
{
  int s, i;
  if (!p || !f) return -1;
  if (fputs("# flexpm config: every key, resolved (fpm_config_write_yaml).\n", f) == EOF) return -1;
  for (s = 0; fpm_sections[s]; s++) {
    if (fprintf(f, "\n%s:\n", fpm_sections[s]) < 0) return -1;
    for (i = 0; i < FPM_NKEYS; i++)
      if (strcmp(fpm_keys[i].section, fpm_sections[s]) == 0 && write_key(&fpm_keys[i], p, f))
        return -1;
  }
  return fflush(f) == EOF || ferror(f) ? -1 : 0;
}

char *fpm_config_yaml_text(const fpm_params *p)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  int bad = fpm_config_write_yaml(p, f) != 0;
  if (fclose(f) != 0) bad = 1;
  if (bad) {
    free(buf);
    buf = NULL;
  }
  return buf;
}
