/* study.c — load a study: the study file (study: name, system, problem;
 * optimizer: settings) with its --set overrides, the system config it
 * names (through fpm_config_load, with the other --set overrides) and the
 * problem file (checked by study/study_schema.c against the system), and
 * keep every text that made the study.
 *
 * --set routing: sections study and optimizer are the study's, problem is
 * refused (a problem is edited in its file), the config sections go to
 * the system config unchanged and in order.  A path given by --set is, like
 * one in the file, relative to the study file.
 */
#include "flexpm/study.h"

#include <errno.h>
#include <stdarg.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "flexpm/schema.h"
#include "study_cases.h"
#include "study_schema.h"
#include "flexpm/yaml_tree.h"

static fpm_status aggregate_parse(const char *text, fpm_aggregate *a);

struct fpm_study {
  char *name;
  fpm_config *system;
  fpm_problem_def problem;
  fpm_opt_settings opt;
  char *source;
  fpm_study_case *cases; /* robust studies (cases.c); NULL: nominal */
  int ncases;
  fpm_aggregate aggregate;
  double ks_rho;
};

/* The default sharpness of the worst-case aggregate: with the objective's
 * terms of order 0.1–1, within ln(24)/2000 = 0.0016 of the worst of 24. */
#define FPM_KS_RHO_DEFAULT 2000.0

/* ---- the keys of a study file ------------------------------------------ */

enum { K_NAME, K_SYSTEM, K_PROBLEM, K_AGGREGATE, K_KS_RHO, K_START, K_NSTUDY = 6 };
enum { K_ALGORITHM = K_NSTUDY, K_LOCAL, K_XTOL, K_FTOL, K_CTOL, K_EVALS, K_STARTS, K_SEED, K_N };

static const char *const study_keys[] = {"name",   "system", "problem", "aggregate",
                                         "ks_rho", "start",  NULL};
static const char *const opt_keys[] = {"algorithm", "local_algorithm", "xtol_rel",   "ftol_rel",
                                       "ctol",      "max_evals",       "multistart", "seed",
                                       NULL};

/* For messages: fpm_opt_algorithm_known accepts any NLopt name. */
#define FPM_ALGORITHM_WHAT                                                                         \
  "an algorithm of fpm_optimize (an NLopt name such as LD_SLSQP, LD_MMA, "                         \
  "LD_CCSAQ, LN_COBYLA, LN_BOBYQA, GN_ISRES, G_MLSL_LDS, G_MLSL, or IPOPT)"

/* ---- the loader -------------------------------------------------------- */

typedef struct {
  fpm_sctx c; /* messages about the study file */
  const char *path;
  char *dir;  /* the study file's directory with '/', or "" */
  char *text; /* the study file as read */
  size_t len;
  fpm_yarena docs;                      /* the study file and the --set values */
  const fpm_ynode *val[K_N];            /* winning node per key, NULL = unset */
  const fpm_ynode *scenarios, *scatter; /* the sections of a robust study */
  const char **sys_sets;                /* the --set overrides of the system */
  int nsys;
  const char **prob_sets; /* and of the problem (problem.*) */
  int nprob;
  const char *const *sets; /* all of them, for the source text */
  int nsets;
  char *sys_path, *prob_path, *prob_text;
  size_t prob_len;
} sloader;

static fpm_status nomem(const sloader *L)
{
  return fpm_error_set(L->c.err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

static void loader_free(sloader *L)
{
  fpm_yarena_free(&L->docs);
  free(L->dir);
  free(L->text);
  free(L->sys_sets);
  free(L->prob_sets);
  free(L->sys_path);
  free(L->prob_path);
  free(L->prob_text);
}

/* Parse TEXT into a document the loader keeps until the end. */
static fpm_status parse_doc(sloader *L, const char *text, size_t len, const char *name, int has_pos,
                            fpm_ydoc **out)
{
  return fpm_yarena_parse(&L->docs, text, len, name, has_pos, out, L->c.err);
}

/* ---- files ------------------------------------------------------------- */

/* The base name of PATH without directory and .yaml/.yml. */
static char *base_name(const char *path)
{
  const char *slash = strrchr(path, '/'), *b = slash ? slash + 1 : path;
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

/* Read the file named by key KEY (node V) relative to the study file. */
static fpm_status read_named(sloader *L, const fpm_ynode *v, const char *key, char **path,
                             char **text, size_t *len)
{
  char n[FPM_YESC_LEN];
  int e;
  if (!(*path = fpm_path_join(L->dir, v->text))) return nomem(L);
  if ((e = fpm_file_read(*path, text, len, NULL)) == ENOMEM) return nomem(L);
  if (e)
    return fpm_sc_error(&L->c, v, "study.%s: cannot read '%s': %s", key,
                        fpm_yescape(*path, strlen(*path), FPM_YNAME_MAX, n, sizeof n),
                        fpm_file_strerror(e));
  return FPM_OK;
}

/* ---- the study file ---------------------------------------------------- */

static fpm_status study_section(sloader *L, const fpm_ynode *k, const fpm_ynode *v)
{
  int opt = strcmp(k->text, "optimizer") == 0;
  const fpm_ynode **val = L->val + (opt ? K_NSTUDY : 0);
  return fpm_sc_fields(&L->c, v, k->text, k->text, opt ? opt_keys : study_keys, NULL, val);
}

static const char *const sections[] = {"study", "optimizer", "scenarios", "scatter", NULL};

static fpm_status study_root(sloader *L, const fpm_ynode *root)
{
  const fpm_ynode *seen[4] = {NULL, NULL, NULL, NULL};
  char got[FPM_YESC_LEN], name[FPM_YESC_LEN];
  size_t i;
  if (root->kind != FPM_YMAP)
    return fpm_sc_error(&L->c, root,
                        "expected a mapping of sections (study, optimizer, "
                        "scenarios, scatter), got %s",
                        fpm_ydescribe(root, got, sizeof got));
  for (i = 0; i + 1 < root->n; i += 2) {
    const fpm_ynode *k = root->item[i];
    int s;
    fpm_status st;
    if (k->kind != FPM_YSCALAR || k->len != strlen(k->text))
      return fpm_sc_error(&L->c, k, "expected a key name, got %s",
                          fpm_ydescribe(k, got, sizeof got));
    for (s = 0; sections[s] && strcmp(k->text, sections[s]) != 0; s++) {
    }
    if (!sections[s])
      return fpm_sc_error(&L->c, k,
                          "unknown section '%s' (known: study, optimizer, scenarios, "
                          "scatter)",
                          fpm_yescape(k->text, k->len, FPM_YVALUE_MAX, name, sizeof name));
    if (seen[s])
      return fpm_sc_error(&L->c, k, "%s: duplicate section (first at line %d, column %d)", k->text,
                          seen[s]->line, seen[s]->col);
    seen[s] = k;
    if (s == 2)
      L->scenarios = root->item[i + 1];
    else if (s == 3)
      L->scatter = root->item[i + 1];
    else if ((st = study_section(L, k, root->item[i + 1])))
      return st;
  }
  return FPM_OK;
}

/* ---- --set ------------------------------------------------------------- */

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static fpm_status
set_error(const sloader *L, const char *label, const char *fmt, ...)
{
  char msg[FPM_ERRMSG_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0, "%s: %s", label, msg);
}

/* A --set of study.KEY or optimizer.KEY (KEY is N bytes at key). */
static fpm_status study_set(sloader *L, const char *label, int opt, const char *key, size_t n,
                            const char *value)
{
  const char *const *keys = opt ? opt_keys : study_keys;
  const char *sec = opt ? "optimizer" : "study";
  char known[FPM_ERRMSG_LEN], e[FPM_YESC_LEN];
  fpm_ydoc *doc = NULL;
  fpm_status st;
  int i;
  for (i = 0; keys[i]; i++)
    if (strlen(keys[i]) == n && strncmp(keys[i], key, n) == 0) break;
  if (!keys[i]) {
    fpm_sc_join(keys, known, sizeof known);
    return set_error(L, label, "%s.%s: unknown key (the keys of %s are: %s)", sec,
                     fpm_yescape(key, n, FPM_YVALUE_MAX, e, sizeof e), sec, known);
  }
  if ((st = parse_doc(L, value, strlen(value), label, 0, &doc))) return st;
  L->val[(opt ? K_NSTUDY : 0) + i] = doc->root;
  return FPM_OK;
}

static fpm_status route_set(sloader *L, const char *set)
{
  char label[FPM_YESC_LEN], e[FPM_YESC_LEN], known[FPM_ERRMSG_LEN];
  const char *eq = strchr(set, '=');
  const char *dot = eq ? memchr(set, '.', (size_t)(eq - set)) : NULL;
  size_t ns = dot ? (size_t)(dot - set) : 0;
  char sec[64];
  snprintf(label, sizeof label, "--set '%s'", fpm_yescape(set, strlen(set), 120, e, sizeof e));
  if (!dot) return set_error(L, label, "expected section.key=value");
  snprintf(sec, sizeof sec, "%.*s", (int)(ns < 63 ? ns : 63), set);
  if (ns < 63 && (strcmp(sec, "study") == 0 || strcmp(sec, "optimizer") == 0))
    return study_set(L, label, sec[0] == 'o', dot + 1, (size_t)(eq - dot - 1), eq + 1);
  if (ns < 63 && strcmp(sec, "problem") == 0) {
    L->prob_sets[L->nprob++] = set;
    return FPM_OK;
  }
  if (ns < 63 && fpm_section_find(sec) >= 0) {
    L->sys_sets[L->nsys++] = set;
    return FPM_OK;
  }
  fpm_section_names(known, sizeof known);
  return set_error(L, label, "unknown section '%s' (known: study, optimizer, problem, %s)",
                   fpm_yescape(sec, strlen(sec), FPM_YVALUE_MAX, e, sizeof e), known);
}

static fpm_status route_sets(sloader *L)
{
  int i;
  if (L->nsets &&
      (!(L->sys_sets = malloc((size_t)L->nsets * sizeof *L->sys_sets)) ||
       !(L->prob_sets = malloc((size_t)L->nsets * sizeof *L->prob_sets))))
    return nomem(L);
  for (i = 0; i < L->nsets; i++) {
    fpm_status st = route_set(L, L->sets[i]);
    if (st) return st;
  }
  return FPM_OK;
}

/* ---- the values -------------------------------------------------------- */

static void key_path(int id, char *buf)
{
  if (id < K_NSTUDY)
    fpm_sc_path(buf, "study", study_keys[id]);
  else
    fpm_sc_path(buf, "optimizer", opt_keys[id - K_NSTUDY]);
}

static fpm_status get_algorithm(const sloader *L, int id, char *dst, size_t size)
{
  const fpm_ynode *v = L->val[id];
  char path[FPM_SPATH_LEN];
  if (!v) return FPM_OK;
  if (fpm_sc_is_word(v) && v->len < size && fpm_opt_algorithm_known(v->text)) {
    memcpy(dst, v->text, v->len + 1);
    return FPM_OK;
  }
  key_path(id, path);
  return fpm_sc_expected(&L->c, v, path, FPM_ALGORITHM_WHAT);
}

static fpm_status get_positive(const sloader *L, int id, double *x)
{
  char path[FPM_SPATH_LEN];
  fpm_bound gt0 = {FPM_BD_EXCL, 0.0}, none = {FPM_BD_NONE, 0.0};
  if (!L->val[id]) return FPM_OK;
  key_path(id, path);
  return fpm_sc_number(&L->c, L->val[id], path, gt0, none, "", x);
}

/* An integer >= LO; a value beyond HI is reported with both bounds. */
static fpm_status get_int(const sloader *L, int id, long lo, long hi, long *x)
{
  char path[FPM_SPATH_LEN];
  fpm_bound blo = {FPM_BD_INCL, (double)lo}, bhi = {FPM_BD_INCL, (double)hi};
  fpm_bound none = {FPM_BD_NONE, 0.0};
  fpm_status st;
  if (!L->val[id]) return FPM_OK;
  key_path(id, path);
  if ((st = fpm_sc_long(&L->c, L->val[id], path, blo, none, x))) return st;
  return *x <= hi ? FPM_OK : fpm_sc_long(&L->c, L->val[id], path, blo, bhi, x);
}

static fpm_status get_optimizer(const sloader *L, fpm_opt_settings *o)
{
  long evals = 0, starts = 0, seed = 0;
  fpm_status st;
  fpm_opt_settings_default(o);
  evals = o->max_evals;
  starts = o->multistart;
  seed = (long)o->seed;
  if ((st = get_algorithm(L, K_ALGORITHM, o->algorithm, sizeof o->algorithm)) ||
      (st = get_algorithm(L, K_LOCAL, o->local_algorithm, sizeof o->local_algorithm)) ||
      (st = get_positive(L, K_XTOL, &o->xtol_rel)) ||
      (st = get_positive(L, K_FTOL, &o->ftol_rel)) || (st = get_positive(L, K_CTOL, &o->ctol)) ||
      (st = get_int(L, K_EVALS, 1, INT_MAX, &evals)) ||
      (st = get_int(L, K_STARTS, 1, INT_MAX, &starts)) ||
      (st = get_int(L, K_SEED, 0, (long)(UINT_MAX < LONG_MAX ? UINT_MAX : LONG_MAX), &seed)))
    return st;
  o->max_evals = (int)evals;
  o->multistart = (int)starts;
  o->seed = (unsigned)seed;
  return FPM_OK;
}

/* A required file name (study.system, study.problem). */
static fpm_status get_file(const sloader *L, int id)
{
  char path[FPM_SPATH_LEN];
  key_path(id, path);
  if (!L->val[id])
    return fpm_sc_missing(&L->c, NULL, path, "a file name, relative to the study file");
  if (!fpm_sc_is_word(L->val[id])) return fpm_sc_expected(&L->c, L->val[id], path, "a file name");
  return FPM_OK;
}

static fpm_status get_name(const sloader *L, fpm_study *s)
{
  char name[64];
  fpm_status st;
  if (!L->val[K_NAME]) {
    s->name = base_name(L->path);
    return s->name ? FPM_OK : nomem(L);
  }
  if ((st = fpm_sc_name(&L->c, L->val[K_NAME], "study.name", name))) return st;
  if (!(s->name = malloc(strlen(name) + 1))) return nomem(L);
  strcpy(s->name, name);
  return FPM_OK;
}

/* ---- system and problem ------------------------------------------------ */

static fpm_status load_system(sloader *L, fpm_study *s)
{
  char *text;
  size_t len;
  fpm_status st = read_named(L, L->val[K_SYSTEM], "system", &L->sys_path, &text, &len);
  if (st) return st;
  free(text); /* read to report a missing file at its reference */
  st = fpm_config_load(L->sys_path, L->sys_sets, L->nsys, &s->system, L->c.err);
  if (st == FPM_OK && fpm_config_params(s->system)->sample_rate > 0.0)
    /* docs/servo.md §4: the sampled controller is for checking a design */
    return fpm_sc_error(&L->c, L->val[K_SYSTEM],
                        "study.system: control.sample_rate = %g Hz: a study needs the "
                        "continuous controller, because its gradients come from forward "
                        "sensitivities, which cannot follow the jump of the held command at "
                        "every sample; optimize with sample_rate 0 (the continuous model; "
                        "add 1/(2 f_s) to control.loop_delay) and check the optimum with "
                        "`flexpm simulate DIR/design.yaml --set control.sample_rate=...`",
                        fpm_config_params(s->system)->sample_rate);
  return st;
}

static fpm_status load_problem(sloader *L, fpm_study *s)
{
  fpm_ydoc *doc = NULL;
  fpm_sctx pc;
  fpm_status st =
    read_named(L, L->val[K_PROBLEM], "problem", &L->prob_path, &L->prob_text, &L->prob_len);
  if (st || (st = parse_doc(L, L->prob_text, L->prob_len, L->prob_path, 1, &doc))) return st;
  pc.err = L->c.err;
  pc.file = L->prob_path;
  for (int i = 0; i < L->nprob; i++) {
    char label[FPM_YESC_LEN], e[FPM_YESC_LEN];
    snprintf(label, sizeof label, "--set '%s'",
             fpm_yescape(L->prob_sets[i], strlen(L->prob_sets[i]), 120, e, sizeof e));
    if ((st = fpm_problem_set(&pc, &L->docs, doc->root, L->prob_sets[i], label))) return st;
  }
  return fpm_problem_parse(&pc, doc->root, fpm_config_params(s->system), L->sys_path, &s->problem);
}

/* ---- robust studies ---------------------------------------------------- */

static fpm_status get_robust(const sloader *L, fpm_study *s)
{
  fpm_bound gt0 = {FPM_BD_EXCL, 0.0}, none = {FPM_BD_NONE, 0.0};
  fpm_status st;
  s->aggregate = FPM_AGG_WORST;
  s->ks_rho = FPM_KS_RHO_DEFAULT;
  for (int id = K_AGGREGATE; id <= K_KS_RHO; id++)
    if (L->val[id] && !s->ncases)
      return fpm_sc_error(&L->c, L->val[id],
                          "study.%s: the study has no scenarios: and no "
                          "scatter: to aggregate over",
                          study_keys[id]);
  const fpm_ynode *a = L->val[K_AGGREGATE];
  if (a && (a->kind != FPM_YSCALAR || aggregate_parse(a->text, &s->aggregate) != FPM_OK))
    return fpm_sc_expected(&L->c, a, "study.aggregate",
                           "worst (the worst case, a KS aggregate) or mean");
  if (L->val[K_KS_RHO] &&
      (st = fpm_sc_number(&L->c, L->val[K_KS_RHO], "study.ks_rho", gt0, none, "", &s->ks_rho)))
    return st;
  return FPM_OK;
}

static fpm_status load_cases(sloader *L, fpm_study *s)
{
  return fpm_cases_load(&L->c, L->scenarios, L->scatter, L->sys_path, L->sys_sets, L->nsys,
                        &s->problem, &s->cases, &s->ncases);
}

/* study.start: the design variables start from the values of a config. */
static fpm_status load_start(sloader *L, fpm_study *s)
{
  const fpm_ynode *v = L->val[K_START];
  char *path, *text, e[FPM_YESC_LEN];
  size_t len;
  fpm_config *cfg = NULL;
  fpm_error ce;
  if (!v) return FPM_OK;
  if (!fpm_sc_is_word(v)) return fpm_sc_expected(&L->c, v, "study.start", "a config file name");
  fpm_status st = read_named(L, v, "start", &path, &text, &len);
  free(text);
  if (st == FPM_OK && (st = fpm_config_load(path, NULL, 0, &cfg, &ce)) != FPM_OK)
    st = fpm_sc_error(&L->c, v, "study.start: %s", ce.msg);
  for (int k = 0; st == FPM_OK && k < s->problem.nvars; k++) {
    fpm_study_var *x = &s->problem.var[k];
    double val = fpm_design_get(fpm_config_params(cfg), (fpm_design_id)x->design);
    if (val < x->lower || val > x->upper)
      st =
        fpm_sc_error(&L->c, v,
                     "study.start: '%s' has %s = %g, outside the variable's bounds "
                     "[%g, %g]",
                     fpm_yescape(path, strlen(path), FPM_YNAME_MAX, e, sizeof e),
                     fpm_design_info_of((fpm_design_id)x->design)->name, val, x->lower, x->upper);
    x->has_initial = 1;
    x->initial = val;
  }
  fpm_config_free(cfg);
  free(path);
  return st;
}

/* ---- the source text --------------------------------------------------- */

/* S with control characters as \xNN, so that a name cannot end its line. */
static void put_escaped(FILE *f, const char *s)
{
  for (; *s; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch < 0x20 || ch == 0x7f)
      fprintf(f, "\\x%02X", ch);
    else
      fputc(ch, f);
  }
}

static void put_file(FILE *f, const char *name, const char *text, size_t len)
{
  fputs("# ---- ", f);
  put_escaped(f, name);
  fputs(" ----\n", f);
  fwrite(text, 1, len, f);
  if (len && text[len - 1] != '\n') fputc('\n', f);
}

static fpm_status make_source(const sloader *L, fpm_study *s)
{
  size_t size = 0;
  FILE *f = open_memstream(&s->source, &size);
  int i, bad;
  if (!f) return nomem(L);
  put_file(f, L->path, L->text, L->len);
  put_file(f, L->prob_path, L->prob_text, L->prob_len);
  fputs(fpm_config_source_text(s->system), f);
  for (i = 0; i < L->nsets; i++) {
    const char *dot = strchr(L->sets[i], '.');
    size_t ns = dot ? (size_t)(dot - L->sets[i]) : 0;
    if ((ns == 5 && strncmp(L->sets[i], "study", 5) == 0) ||
        (ns == 9 && strncmp(L->sets[i], "optimizer", 9) == 0) ||
        (ns == 7 && strncmp(L->sets[i], "problem", 7) == 0)) {
      fputs("# --set ", f);
      put_escaped(f, L->sets[i]);
      fputc('\n', f);
    }
  }
  bad = ferror(f);
  if (fclose(f) || bad) return nomem(L);
  return FPM_OK;
}

/* ---- the study object -------------------------------------------------- */

static fpm_status check_args(const char *path, const char *const *sets, int nsets, fpm_study **out,
                             fpm_error *err)
{
  int i;
  if (out) *out = NULL;
  if (!out || !path || nsets < 0 || (nsets > 0 && !sets))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_study_load: bad arguments");
  for (i = 0; i < nsets; i++)
    if (!sets[i])
      return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_study_load: sets[%d] is NULL", i);
  return FPM_OK;
}

/* Read and parse the study file itself. */
static fpm_status read_study(sloader *L)
{
  char n[FPM_YESC_LEN];
  fpm_ydoc *doc = NULL;
  fpm_status st;
  int e = fpm_file_read(L->path, &L->text, &L->len, NULL);
  if (e == ENOMEM) return nomem(L);
  if (e)
    return fpm_error_set(L->c.err, FPM_ERR_CONFIG, -1, 0, "%s: cannot read: %s",
                         fpm_yescape(L->path, strlen(L->path), FPM_YNAME_MAX, n, sizeof n),
                         fpm_file_strerror(e));
  if (!(L->dir = fpm_path_dir(L->path))) return nomem(L);
  if ((st = parse_doc(L, L->text, L->len, L->path, 1, &doc))) return st;
  return study_root(L, doc->root);
}

static fpm_status build(sloader *L, fpm_study *s)
{
  fpm_status st;
  if ((st = read_study(L)) || (st = route_sets(L)) || (st = get_name(L, s)) ||
      (st = get_file(L, K_SYSTEM)) || (st = get_file(L, K_PROBLEM)) ||
      (st = get_optimizer(L, &s->opt)) || (st = load_system(L, s)) || (st = load_problem(L, s)) ||
      (st = load_start(L, s)) || (st = load_cases(L, s)) || (st = get_robust(L, s)))
    return st;
  return make_source(L, s);
}

fpm_status fpm_study_load(const char *path, const char *const *sets, int nsets, fpm_study **out,
                          fpm_error *err)
{
  sloader L;
  fpm_study *s;
  fpm_status st = check_args(path, sets, nsets, out, err);
  if (st) return st;
  memset(&L, 0, sizeof L);
  L.c.err = err;
  L.c.file = path;
  L.path = path;
  L.sets = sets;
  L.nsets = nsets;
  if (!(s = calloc(1, sizeof *s))) return nomem(&L);
  st = build(&L, s);
  loader_free(&L);
  if (st) {
    fpm_study_free(s);
    return st;
  }
  if (err) fpm_error_clear(err);
  *out = s;
  return FPM_OK;
}

void fpm_study_free(fpm_study *s)
{
  if (!s) return;
  free(s->name);
  fpm_config_free(s->system);
  fpm_cases_free(s->cases, s->ncases);
  free(s->source);
  free(s);
}

const char *fpm_study_name(const fpm_study *s)
{
  return s->name;
}

const fpm_config *fpm_study_system(const fpm_study *s)
{
  return s->system;
}

const fpm_problem_def *fpm_study_problem(const fpm_study *s)
{
  return &s->problem;
}

const fpm_opt_settings *fpm_study_optimizer(const fpm_study *s)
{
  return &s->opt;
}

const char *fpm_study_source_text(const fpm_study *s)
{
  return s->source;
}

int fpm_study_ncases(const fpm_study *s)
{
  return s->ncases;
}

const fpm_study_case *fpm_study_case_at(const fpm_study *s, int k)
{
  return &s->cases[k];
}

fpm_aggregate fpm_study_aggregate(const fpm_study *s)
{
  return s->aggregate;
}

double fpm_study_ks_rho(const fpm_study *s)
{
  return s->ks_rho;
}

static const char *const aggregate_names[] = {[FPM_AGG_WORST] = "worst", [FPM_AGG_MEAN] = "mean"};

const char *fpm_aggregate_name(fpm_aggregate a)
{
  return aggregate_names[a];
}

/* The aggregate named TEXT: FPM_OK, or FPM_ERR_CONFIG for another name. */
static fpm_status aggregate_parse(const char *text, fpm_aggregate *a)
{
  for (int k = 0; k < 2; k++)
    if (!strcmp(text, aggregate_names[k])) {
      *a = (fpm_aggregate)k;
      return FPM_OK;
    }
  return FPM_ERR_CONFIG;
}
