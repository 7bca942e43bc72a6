/* problem.c — the problem file of a study: design variables, objective
 * terms and constraints, checked against its system parameters
 * (fpm_problem_parse, study_schema.h).  Messages have the config layer's
 * form (flexpm/yaml_read.h).
 */
#include "study_schema.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NONE ((fpm_bound){FPM_BD_NONE, 0.0})
#define GT(x) ((fpm_bound){FPM_BD_EXCL, (x)})
#define GE(x) ((fpm_bound){FPM_BD_INCL, (x)})
#define LE(x) ((fpm_bound){FPM_BD_INCL, (x)})
#define LT(x) ((fpm_bound){FPM_BD_EXCL, (x)})

/* ---- the problem file -------------------------------------------------- */

typedef struct {
  const fpm_sctx *c;
  const fpm_params *sys;
  const char *sys_path;
  fpm_problem_def *d;
  const fpm_ynode *var_at[FPM_OPT_MAX_VARS];   /* each variable's mapping */
  const fpm_ynode *var_name[FPM_OPT_MAX_VARS]; /* and its name's value */
  const fpm_ynode *patch;                      /* constraints.patch_length */
} pctx;

/* The system file's name, escaped, for messages. */
static char *sys_name(const pctx *p, char *buf, size_t size)
{
  return fpm_yescape(p->sys_path, strlen(p->sys_path), FPM_YNAME_MAX, buf, size);
}

static fpm_status needs_pzt(const pctx *p, const fpm_ynode *at, const char *path, const char *what)
{
  char n[FPM_YESC_LEN];
  if (p->sys->pzt_enabled) return FPM_OK;
  return fpm_sc_error(p->c, at, "%s: %s needs pzt.enabled: true in the system config '%s'", path,
                      what, sys_name(p, n, sizeof n));
}

/* The config key of a design parameter, for its bounds and unit. */
static const fpm_key *design_key(int id)
{
  char sec[64];
  const char *name = fpm_design_info_of((fpm_design_id)id)->name;
  const char *dot = strchr(name, '.');
  int k;
  if (!dot || dot - name >= (long)sizeof sec) return NULL;
  snprintf(sec, sizeof sec, "%.*s", (int)(dot - name), name);
  k = fpm_key_find(sec, dot + 1);
  return k < 0 ? NULL : &fpm_keys[k];
}

static void design_list(char *buf, size_t size)
{
  size_t used = 0;
  int i;
  buf[0] = '\0';
  for (i = 0; i < FPM_NDESIGN && used < size; i++)
    used += (size_t)snprintf(buf + used, size - used, "%s%s", i ? ", " : "",
                             fpm_design_info_of((fpm_design_id)i)->name);
}

/* Design parameter of variable I from its name node V (not NULL). */
static fpm_status var_design(pctx *p, int i, const fpm_ynode *v, const char *path, int *id)
{
  char what[FPM_ERRMSG_LEN], list[FPM_ERRMSG_LEN - 64];
  const char *name;
  int j;
  design_list(list, sizeof list);
  snprintf(what, sizeof what, "one of the design parameters (%s)", list);
  if (!fpm_sc_is_word(v) || (*id = fpm_design_find(v->text)) < 0)
    return fpm_sc_expected(p->c, v, path, what);
  name = fpm_design_info_of((fpm_design_id)*id)->name;
  for (j = 0; j < i; j++)
    if (p->d->var[j].design == *id)
      return fpm_sc_error(p->c, v, "%s: duplicate variable %s (first at line %d, column %d)", path,
                          name, p->var_name[j]->line, p->var_name[j]->col);
  if (strncmp(name, "pzt.", 4) == 0) return needs_pzt(p, v, path, name);
  return FPM_OK;
}

/* A bound or initial value: a number the config key of the parameter
 * accepts. */
static fpm_status design_value(const pctx *p, const fpm_ynode *v, int id, const char *path,
                               double *x)
{
  const fpm_key *k = design_key(id);
  if (k) return fpm_sc_number(p->c, v, path, k->lo, k->hi, k->unit, x);
  return fpm_sc_number(p->c, v, path, NONE, NONE, fpm_design_info_of((fpm_design_id)id)->unit, x);
}

static fpm_status design_missing(const pctx *p, const fpm_ynode *at, int id, const char *path)
{
  const fpm_key *k = design_key(id);
  char what[256];
  if (k)
    fpm_key_describe(k, what, sizeof what);
  else
    fpm_sc_describe(FPM_KT_NUMBER, NONE, NONE, fpm_design_info_of((fpm_design_id)id)->unit, what,
                    sizeof what);
  return fpm_sc_missing(p->c, at, path, what);
}

/* lower and upper (V[1], V[2]) of the variable at AT. */
static fpm_status var_bounds(const pctx *p, fpm_study_var *var, const fpm_ynode *at,
                             const fpm_ynode *const *v, const char *path)
{
  char kl[FPM_SPATH_LEN], ku[FPM_SPATH_LEN], a[FPM_YESC_LEN], b[FPM_YESC_LEN], n[FPM_YESC_LEN];
  fpm_status st;
  fpm_sc_path(kl, path, "lower");
  fpm_sc_path(ku, path, "upper");
  if (!v[1]) return design_missing(p, at, var->design, kl);
  if (!v[2]) return design_missing(p, at, var->design, ku);
  if ((st = design_value(p, v[1], var->design, kl, &var->lower)) ||
      (st = design_value(p, v[2], var->design, ku, &var->upper)))
    return st;
  if (!(var->lower < var->upper))
    return fpm_sc_error(p->c, v[2], "%s (%s) must be less than %s (%s)", kl,
                        fpm_sc_written(v[1], a, sizeof a), ku, fpm_sc_written(v[2], b, sizeof b));
  if ((var->design == FPM_DP_KI || var->design == FPM_DP_TAU_F || var->design == FPM_DP_TAU_V) &&
      !(var->lower > 0.0))
    return fpm_sc_error(p->c, v[1],
                        "%s (%s) must be > 0: %s is a state of the model only "
                        "for positive values, and its derivative at 0 is one-sided "
                        "(docs/servo.md §6)",
                        kl, fpm_sc_written(v[1], a, sizeof a),
                        fpm_design_info_of((fpm_design_id)var->design)->name);
  if (var->design == FPM_DP_A2 && var->upper > p->sys->link_length)
    return fpm_sc_error(p->c, v[2],
                        "%s (%s) must not exceed manipulator.link_length (%s) "
                        "of the system config '%s': patch outside the link",
                        ku, fpm_sc_written(v[2], a, sizeof a),
                        fpm_num_text(p->sys->link_length, b, sizeof b), sys_name(p, n, sizeof n));
  return FPM_OK;
}

/* The initial value V[3], or the system's value, within the bounds. */
static fpm_status var_initial(const pctx *p, fpm_study_var *var, const fpm_ynode *at,
                              const fpm_ynode *const *v, const char *path)
{
  char k[FPM_SPATH_LEN], x[FPM_YESC_LEN], lo[FPM_YESC_LEN], hi[FPM_YESC_LEN], n[FPM_YESC_LEN];
  const char *name = fpm_design_info_of((fpm_design_id)var->design)->name;
  fpm_status st;
  double x0;
  fpm_sc_written(v[1], lo, sizeof lo);
  fpm_sc_written(v[2], hi, sizeof hi);
  if (v[3]) {
    if ((st = design_value(p, v[3], var->design, fpm_sc_path(k, path, "initial"), &x0))) return st;
    if (x0 < var->lower || x0 > var->upper)
      return fpm_sc_error(p->c, v[3], "%s (%s) must lie within the bounds of %s, [%s, %s]", k,
                          fpm_sc_written(v[3], x, sizeof x), name, lo, hi);
    var->has_initial = 1;
    var->initial = x0;
    return FPM_OK;
  }
  x0 = fpm_design_get(p->sys, (fpm_design_id)var->design);
  if (x0 < var->lower || x0 > var->upper)
    return fpm_sc_error(p->c, at,
                        "%s: the initial value of %s from the system config '%s' "
                        "(%s) must lie within the bounds [%s, %s]; give %s.initial",
                        path, name, sys_name(p, n, sizeof n), fpm_num_text(x0, x, sizeof x), lo, hi,
                        path);
  return FPM_OK;
}

static fpm_status parse_var(pctx *p, int i, const fpm_ynode *item)
{
  static const char *const keys[] = {"name", "lower", "upper", "initial", "scale", NULL};
  const fpm_ynode *v[5];
  char path[FPM_SPATH_LEN], k[FPM_SPATH_LEN];
  fpm_study_var *var = &p->d->var[i];
  fpm_status st;
  snprintf(path, sizeof path, "variables[%d]", i + 1);
  if ((st = fpm_sc_fields(p->c, item, path, "a variable", keys, NULL, v))) return st;
  if (!v[0]) return fpm_sc_missing(p->c, item, fpm_sc_path(k, path, "name"), "a design parameter");
  p->var_at[i] = item;
  p->var_name[i] = v[0];
  if ((st = var_design(p, i, v[0], fpm_sc_path(k, path, "name"), &var->design)) ||
      (st = var_bounds(p, var, item, v, path)) || (st = var_initial(p, var, item, v, path)))
    return st;
  if (v[4])
    return fpm_sc_number(p->c, v[4], fpm_sc_path(k, path, "scale"), GT(0), NONE,
                         fpm_design_info_of((fpm_design_id)var->design)->unit, &var->scale);
  return FPM_OK;
}

/* A sequence of 1 ... MAX items (named NOUN in the message). */
static fpm_status check_seq(const pctx *p, const fpm_ynode *v, const char *path, int max,
                            const char *noun)
{
  char what[128];
  if (v->kind == FPM_YSEQ && v->n >= 1 && v->n <= (size_t)max) return FPM_OK;
  snprintf(what, sizeof what, "a sequence of 1 to %d %s", max, noun);
  return fpm_sc_expected(p->c, v, path, what);
}

static fpm_status parse_vars(pctx *p, const fpm_ynode *seq)
{
  fpm_status st = check_seq(p, seq, "variables", FPM_OPT_MAX_VARS, "variables");
  size_t i;
  if (st) return st;
  for (i = 0; i < seq->n; i++)
    if ((st = parse_var(p, (int)i, seq->item[i]))) return st;
  p->d->nvars = (int)seq->n;
  return FPM_OK;
}

/* "one of the metrics (settling_time, ..., eq34_margin_1 to eq34_margin_8)" */
static void metric_what(char *buf, size_t size)
{
  size_t used = (size_t)snprintf(buf, size, "one of the metrics (");
  int i;
  for (i = 0; i < FPM_M_EQ34_MARGIN && used < size; i++)
    used += (size_t)snprintf(buf + used, size - used, "%s, ", fpm_metric_name((fpm_metric_id)i));
  if (used < size)
    snprintf(buf + used, size - used, "%s to %s)", fpm_metric_name(FPM_M_EQ34_MARGIN),
             fpm_metric_name((fpm_metric_id)(FPM_NMETRICS - 1)));
}

static fpm_status term_metric(const pctx *p, int i, const fpm_ynode *const *names, const char *path,
                              int *id)
{
  char what[FPM_ERRMSG_LEN - 64];
  const fpm_ynode *v = names[i];
  int j;
  metric_what(what, sizeof what);
  if (!fpm_sc_is_word(v) || (*id = fpm_metric_find(v->text)) < 0)
    return fpm_sc_expected(p->c, v, path, what);
  for (j = 0; j < i; j++)
    if (p->d->term[j].metric == *id)
      return fpm_sc_error(p->c, v, "%s: duplicate metric %s (first at line %d, column %d)", path,
                          v->text, names[j]->line, names[j]->col);
  return FPM_OK;
}

static fpm_status parse_term(pctx *p, int i, const fpm_ynode *item, const fpm_ynode **names)
{
  static const char *const keys[] = {"metric", "weight", "scale", NULL};
  const fpm_ynode *v[3];
  char path[FPM_SPATH_LEN], k[FPM_SPATH_LEN], what[128];
  fpm_objective_term *t = &p->d->term[i];
  const char *unit;
  fpm_status st;
  snprintf(path, sizeof path, "objective[%d]", i + 1);
  if ((st = fpm_sc_fields(p->c, item, path, "an objective term", keys, NULL, v))) return st;
  if (!v[0]) return fpm_sc_missing(p->c, item, fpm_sc_path(k, path, "metric"), "a metric");
  names[i] = v[0];
  if ((st = term_metric(p, i, names, fpm_sc_path(k, path, "metric"), &t->metric))) return st;
  unit = fpm_metric_unit((fpm_metric_id)t->metric);
  t->weight = 1.0;
  if (v[1] &&
      (st = fpm_sc_number(p->c, v[1], fpm_sc_path(k, path, "weight"), GT(0), NONE, "", &t->weight)))
    return st;
  if (!v[2]) {
    fpm_sc_describe(FPM_KT_NUMBER, GT(0), NONE, unit, what, sizeof what);
    return fpm_sc_missing(p->c, item, fpm_sc_path(k, path, "scale"), what);
  }
  return fpm_sc_number(p->c, v[2], fpm_sc_path(k, path, "scale"), GT(0), NONE, unit, &t->scale);
}

static fpm_status parse_objective(pctx *p, const fpm_ynode *seq)
{
  const fpm_ynode *names[FPM_MAX_TERMS];
  fpm_status st = check_seq(p, seq, "objective", FPM_MAX_TERMS, "objective terms");
  size_t i;
  if (st) return st;
  for (i = 0; i < seq->n; i++)
    if ((st = parse_term(p, (int)i, seq->item[i], names))) return st;
  p->d->nterms = (int)seq->n;
  return FPM_OK;
}

/* ---- constraints ------------------------------------------------------- */

static fpm_status eq34_mode(pctx *p, const fpm_ynode *seq, size_t i)
{
  char path[FPM_SPATH_LEN], n[FPM_YESC_LEN];
  fpm_problem_def *d = p->d;
  fpm_status st;
  long m;
  size_t j;
  snprintf(path, sizeof path, "constraints.eq34_modes (item %zu)", i + 1);
  if ((st = fpm_sc_long(p->c, seq->item[i], path, GE(1), LE(FPM_MAX_MODES), &m))) return st;
  for (j = 0; j < i; j++)
    if (d->eq34_modes[j] == m)
      return fpm_sc_error(p->c, seq->item[i],
                          "%s: duplicate mode %ld (first at line %d, column %d)", path, m,
                          seq->item[j]->line, seq->item[j]->col);
  if (m > p->sys->modes)
    return fpm_sc_error(p->c, seq->item[i],
                        "%s: mode %ld exceeds model.modes (%d) of the "
                        "system config '%s'",
                        path, m, p->sys->modes, sys_name(p, n, sizeof n));
  d->eq34_modes[i] = (int)m; /* i < FPM_MAX_MODES: a further item repeats one */
  d->neq34 = (int)i + 1;
  return FPM_OK;
}

static fpm_status parse_eq34(pctx *p, const fpm_ynode *seq)
{
  char what[96];
  size_t i;
  if (seq->kind != FPM_YSEQ) {
    snprintf(what, sizeof what, "a sequence of distinct integers from 1 to %d", FPM_MAX_MODES);
    return fpm_sc_expected(p->c, seq, "constraints.eq34_modes", what);
  }
  for (i = 0; i < seq->n; i++) {
    fpm_status st = eq34_mode(p, seq, i);
    if (st) return st;
  }
  return FPM_OK;
}

/* A mapping of two required numbers > 0 (K[0], K[1]) at PATH. */
static fpm_status number_pair(const pctx *p, const fpm_ynode *map, const char *path,
                              const char *const *keys, const char *const *units, double *x,
                              const fpm_ynode **v)
{
  char k[FPM_SPATH_LEN], what[128];
  fpm_status st;
  int i;
  if ((st = fpm_sc_fields(p->c, map, path, path, keys, NULL, v))) return st;
  for (i = 0; i < 2; i++) {
    fpm_sc_path(k, path, keys[i]);
    if (!v[i]) {
      fpm_sc_describe(FPM_KT_NUMBER, GT(0), NONE, units[i], what, sizeof what);
      return fpm_sc_missing(p->c, map, k, what);
    }
    if ((st = fpm_sc_number(p->c, v[i], k, GT(0), NONE, units[i], &x[i]))) return st;
  }
  return FPM_OK;
}

static fpm_status parse_patch(pctx *p, const fpm_ynode *map)
{
  static const char *const keys[] = {"min", "max", NULL};
  static const char *const units[] = {"m", "m"};
  const char *path = "constraints.patch_length";
  const fpm_ynode *v[2];
  char a[FPM_YESC_LEN], b[FPM_YESC_LEN];
  double x[2];
  fpm_status st = number_pair(p, map, path, keys, units, x, v);
  if (st) return st;
  if (x[0] > x[1])
    return fpm_sc_error(p->c, v[1], "%s.min (%s) must not exceed %s.max (%s)", path,
                        fpm_sc_written(v[0], a, sizeof a), path, fpm_sc_written(v[1], b, sizeof b));
  if ((st = needs_pzt(p, map, path, "the patch length"))) return st;
  p->patch = map;
  p->d->has_patch_length = 1;
  p->d->patch_min = x[0];
  p->d->patch_max = x[1];
  return FPM_OK;
}

/* stress: {yield, safety_factor}.  Without yield the limit is the system's
 * link.yield_strength, so a problem run on each material of the library
 * (configs/materials.yaml) is held to that material's strength. */
static fpm_status parse_stress(pctx *p, const fpm_ynode *map)
{
  static const char *const keys[] = {"yield", "safety_factor", NULL};
  const char *path = "constraints.stress";
  const fpm_ynode *v[2];
  char k[FPM_SPATH_LEN], what[128];
  fpm_status st;
  if ((st = fpm_sc_fields(p->c, map, path, path, keys, NULL, v))) return st;
  p->d->yield_strength = p->sys->yield_strength;
  p->d->stress_yield_from_system = !v[0];
  if (v[0] &&
      (st = fpm_sc_number(p->c, v[0], fpm_sc_path(k, path, "yield"), GT(0), NONE, "Pa",
                          &p->d->yield_strength)))
    return st;
  fpm_sc_path(k, path, "safety_factor");
  if (!v[1]) {
    fpm_sc_describe(FPM_KT_NUMBER, GT(0), NONE, "", what, sizeof what);
    return fpm_sc_missing(p->c, map, k, what);
  }
  if ((st = fpm_sc_number(p->c, v[1], k, GT(0), NONE, "", &p->d->stress_safety))) return st;
  p->d->has_stress = 1;
  return FPM_OK;
}

/* A single number constraint at V: sets *flag and *x. */
static fpm_status one_limit(const pctx *p, const fpm_ynode *v, const char *key, fpm_bound lo,
                            fpm_bound hi, const char *unit, int *flag, double *x)
{
  char path[FPM_SPATH_LEN];
  fpm_status st;
  if (!v) return FPM_OK;
  if ((st = fpm_sc_number(p->c, v, fpm_sc_path(path, "constraints", key), lo, hi, unit, x)))
    return st;
  *flag = 1;
  return FPM_OK;
}

static fpm_status parse_constraints(pctx *p, const fpm_ynode *map)
{
  static const char *const keys[] = {
    "eq34_modes",      "patch_length",     "voltage_max",
    "force_max",       "stress",           "buckling_safety_factor",
    "moving_mass_max", "stability_margin", NULL};
  const fpm_ynode *v[8];
  fpm_problem_def *d = p->d;
  fpm_status st;
  if ((st = fpm_sc_fields(p->c, map, "constraints", "constraints", keys, NULL, v)) ||
      (v[0] && (st = parse_eq34(p, v[0]))) || (v[1] && (st = parse_patch(p, v[1]))) ||
      (st = one_limit(p, v[2], keys[2], GT(0), NONE, "V", &d->has_voltage, &d->voltage_max)) ||
      (v[2] && (st = needs_pzt(p, v[2], "constraints.voltage_max", "a voltage limit"))) ||
      (st = one_limit(p, v[3], keys[3], GT(0), NONE, "N", &d->has_force, &d->force_max)) ||
      (v[4] && (st = parse_stress(p, v[4]))) ||
      (st = one_limit(p, v[5], keys[5], GT(0), NONE, "", &d->has_buckling, &d->buckling_safety)) ||
      (st = one_limit(p, v[6], keys[6], GT(0), NONE, "kg", &d->has_mass, &d->mass_max)))
    return st;
  return one_limit(p, v[7], keys[7], GE(0), LT(1), "", &d->has_stability, &d->damping_min);
}

/* ---- the patch, across variables and constraints ----------------------- */

static int var_index(const fpm_problem_def *d, int design)
{
  int i;
  for (i = 0; i < d->nvars; i++)
    if (d->var[i].design == design) return i;
  return -1;
}

/* The patch ends must not cross (the model needs a1 < a2): either the
 * bounds keep them apart or patch_length (min > 0) does.  With neither end
 * a variable the patch length is fixed and must meet patch_length. */
static fpm_status check_patch(const pctx *p)
{
  const fpm_problem_def *d = p->d;
  int i1 = var_index(d, FPM_DP_A1), i2 = var_index(d, FPM_DP_A2);
  double a1max = i1 >= 0 ? d->var[i1].upper : p->sys->a1;
  double a2min = i2 >= 0 ? d->var[i2].lower : p->sys->a2;
  double len = p->sys->a2 - p->sys->a1;
  char a[64], b[64], n[FPM_YESC_LEN];
  if (i1 < 0 && i2 < 0) {
    if (!d->has_patch_length || (len >= d->patch_min && len <= d->patch_max)) return FPM_OK;
    return fpm_sc_error(p->c, p->patch,
                        "constraints.patch_length: neither pzt.a1 nor pzt.a2 "
                        "is a variable, and the patch length of the system config '%s' "
                        "(%g) is outside [%g, %g]",
                        sys_name(p, n, sizeof n), len, d->patch_min, d->patch_max);
  }
  if (a1max < a2min || d->has_patch_length) return FPM_OK;
  i1 = i2 >= 0 ? i2 : i1;
  return fpm_sc_error(p->c, p->var_at[i1],
                      "variables[%d]: pzt.a1 (at most %s) and pzt.a2 "
                      "(at least %s) may cross: add constraints.patch_length to keep "
                      "pzt.a1 < pzt.a2",
                      i1 + 1, fpm_num_text(a1max, a, sizeof a), fpm_num_text(a2min, b, sizeof b));
}

/* ---- the file ---------------------------------------------------------- */

static fpm_status parse_text(const pctx *p, const fpm_ynode *v, char *dst, size_t size)
{
  size_t n = v->kind == FPM_YSCALAR ? v->len : 0, i;
  char what[96];
  int ok = v->kind == FPM_YSCALAR;
  while (n > 0 && (v->text[n - 1] == '\n' || v->text[n - 1] == ' '))
    n--;
  for (i = 0; ok && i < n; i++) {
    unsigned char ch = (unsigned char)v->text[i];
    ok = (ch >= 0x20 && ch != 0x7f) || ch == '\n' || ch == '\t';
  }
  if (!ok || n >= size) {
    snprintf(what, sizeof what, "a text of at most %zu bytes without control characters", size - 1);
    return fpm_sc_expected(p->c, v, "description", what);
  }
  memcpy(dst, v->text, n);
  dst[n] = '\0';
  return FPM_OK;
}

fpm_status fpm_problem_parse(const fpm_sctx *c, const fpm_ynode *root, const fpm_params *sys,
                             const char *sys_path, fpm_problem_def *d)
{
  static const char *const keys[] = {"name",      "description", "variables",
                                     "objective", "constraints", NULL};
  const fpm_ynode *v[5];
  pctx p;
  fpm_status st;
  memset(d, 0, sizeof *d);
  memset(&p, 0, sizeof p);
  p.c = c;
  p.sys = sys;
  p.sys_path = sys_path;
  p.d = d;
  if ((st = fpm_sc_fields(c, root, "", "a problem", keys, NULL, v))) return st;
  if (!v[0]) return fpm_sc_missing(c, NULL, "name", FPM_SNAME_WHAT);
  if (!v[2]) return fpm_sc_missing(c, NULL, "variables", "a sequence of variables");
  if (!v[3]) return fpm_sc_missing(c, NULL, "objective", "a sequence of objective terms");
  if ((st = fpm_sc_name(c, v[0], "name", d->name)) ||
      (v[1] && (st = parse_text(&p, v[1], d->description, sizeof d->description))) ||
      (st = parse_vars(&p, v[2])) || (st = parse_objective(&p, v[3])) ||
      (v[4] && (st = parse_constraints(&p, v[4]))))
    return st;
  return check_patch(&p);
}
