/* cases.c — the cases of a robust study (flexpm/study.h): the study file's
 * `scenarios:` (named lists of --set overrides of the system) and
 * `scatter:` (design parameters drawn from uniform or truncated normal
 * distributions on a Latin hypercube), checked like every key, and every
 * case's system loaded through the config layer, so that a bad override is
 * bad input now, named with its scenario or sample, not a failed run later.
 *
 *   scenarios:
 *     - {name: x_plus, set: [trajectory.direction_deg=0]}
 *   scatter:
 *     samples: 16
 *     seed: 1
 *     keys:
 *       link.youngs_modulus: {distribution: normal, mean: 73e9, sd: 1e9, min: 70e9, max: 76e9}
 *       link.thickness: {distribution: uniform, min: 0.98, max: 1.02, relative: true}
 *
 * The cases are every scenario (or the system alone) with every sample (or
 * none).  A relative scatter multiplies the nominal value; it is the only
 * kind a design variable of the problem takes (a tolerance of manufacture
 * on whatever value the optimizer chooses: the case evaluates
 * p_k = factor_k x_k).
 */
#include "study_cases.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/numbers.h"
#include "flexpm/random.h"

static const char *const scenario_keys[] = {"name", "set", NULL};
static const char *const scatter_keys[] = {"samples", "seed", "keys", NULL};
static const char *const dist_keys[] = {"distribution", "min",      "max", "mean",
                                        "sd",           "relative", NULL};
enum { D_DIST, D_MIN, D_MAX, D_MEAN, D_SD, D_REL };

/* Keys that change the move only, not the machine at its home pose: cases
 * that differ in these alone share the static constraints. */
static const char *const move_prefixes[] = {"trajectory.stroke=",
                                            "trajectory.duration=",
                                            "trajectory.direction_deg=",
                                            "simulation.",
                                            "metrics.",
                                            NULL};

typedef struct {
  int design; /* fpm_design_id */
  int normal, relative;
  double lo, hi, mean, sd;
  int variable; /* index among the problem's variables, or −1 */
  const fpm_ynode *at;
} scatter_key;

typedef struct {
  const fpm_sctx *c;
  const char *sys_path;
  const char *const *sys_sets;
  int nsys;
  const fpm_problem_def *pb;
  /* scenarios */
  int nscen;
  char names[FPM_MAX_CASES][64];
  const fpm_ynode *scen_at[FPM_MAX_CASES];
  const fpm_ynode *set_seq[FPM_MAX_CASES]; /* a sequence, or one scalar */
  /* scatter */
  int nkeys, samples;
  unsigned long seed;
  scatter_key key[FPM_MAX_SCATTER];
  double *sample; /* samples × nkeys */
  fpm_study_case *out;
  int n;
} cloader;

static fpm_status nomem(const cloader *L)
{
  return fpm_error_set(L->c->err, FPM_ERR_NOMEM, -1, 0, "out of memory");
}

/* ---- scenarios --------------------------------------------------------- */

static int is_text(const fpm_ynode *v)
{
  return v && v->kind == FPM_YSCALAR && v->len > 0 && v->len == strlen(v->text);
}

static fpm_status one_scenario(cloader *L, const fpm_ynode *item, int k)
{
  const fpm_ynode *val[2];
  char path[FPM_SPATH_LEN];
  snprintf(path, sizeof path, "scenarios[%d]", k + 1);
  fpm_status st = fpm_sc_fields(L->c, item, path, "a scenario", scenario_keys, NULL, val);
  if (st) return st;
  snprintf(path, sizeof path, "scenarios[%d].name", k + 1);
  if (!val[0]) return fpm_sc_missing(L->c, item, path, FPM_SNAME_WHAT);
  if ((st = fpm_sc_name(L->c, val[0], path, L->names[k]))) return st;
  for (int q = 0; q < k; q++)
    if (!strcmp(L->names[q], L->names[k]))
      return fpm_sc_error(L->c, val[0], "%s: '%s' names scenario %d too: names must differ", path,
                          L->names[k], q + 1);
  snprintf(path, sizeof path, "scenarios[%d].set", k + 1);
  const fpm_ynode *s = val[1];
  if (!s) return fpm_sc_missing(L->c, item, path, "a list of section.key=value overrides");
  int n = s->kind == FPM_YSEQ ? (int)s->n : 1;
  for (int i = 0; i < n; i++) {
    const fpm_ynode *v = s->kind == FPM_YSEQ ? s->item[i] : s;
    if (!is_text(v) || !strchr(v->text, '=') || !strchr(v->text, '.'))
      return fpm_sc_expected(L->c, v, path,
                             "a section.key=value override of the system, "
                             "as for --set");
  }
  L->scen_at[k] = item;
  L->set_seq[k] = s;
  return FPM_OK;
}

static fpm_status parse_scenarios(cloader *L, const fpm_ynode *seq)
{
  char got[FPM_YESC_LEN];
  if (seq->kind != FPM_YSEQ || seq->n < 1 || seq->n > FPM_MAX_CASES)
    return fpm_sc_error(L->c, seq,
                        "scenarios: expected a list of 1 to %d scenarios "
                        "({name, set}), got %s",
                        FPM_MAX_CASES, fpm_ydescribe(seq, got, sizeof got));
  L->nscen = (int)seq->n;
  for (int k = 0; k < L->nscen; k++) {
    fpm_status st = one_scenario(L, seq->item[k], k);
    if (st) return st;
  }
  return FPM_OK;
}

/* ---- scatter ----------------------------------------------------------- */

static fpm_status get_relative(const cloader *L, const fpm_ynode *v, const char *path, int *rel)
{
  *rel = 0;
  if (!v) return FPM_OK;
  if (v->kind == FPM_YSCALAR && (!strcmp(v->text, "true") || !strcmp(v->text, "false"))) {
    *rel = v->text[0] == 't';
    return FPM_OK;
  }
  return fpm_sc_expected(L->c, v, path, "true or false");
}

static fpm_status dist_number(const cloader *L, const fpm_ynode *const *val, int id,
                              const char *kpath, int need, double *x)
{
  char path[FPM_SPATH_LEN + 16];
  fpm_bound none = {FPM_BD_NONE, 0.0}, gt0 = {FPM_BD_EXCL, 0.0};
  snprintf(path, sizeof path, "%s.%s", kpath, dist_keys[id]);
  if (!val[id]) return need ? fpm_sc_missing(L->c, val[D_DIST], path, "a number") : FPM_OK;
  return fpm_sc_number(L->c, val[id], path, id == D_SD ? gt0 : none, none, "", x);
}

/* The index of design parameter ID among the problem's variables, or −1. */
static int variable_of(const fpm_problem_def *pb, int id)
{
  for (int k = 0; k < pb->nvars; k++)
    if (pb->var[k].design == id) return k;
  return -1;
}

static fpm_status one_key(cloader *L, const fpm_ynode *k, const fpm_ynode *map, scatter_key *K)
{
  const fpm_ynode *val[7];
  char kpath[FPM_SPATH_LEN], e[FPM_YESC_LEN];
  snprintf(kpath, sizeof kpath, "scatter.keys.%s", fpm_yescape(k->text, k->len, 60, e, sizeof e));
  K->design = fpm_design_find(k->text);
  if (K->design < 0)
    return fpm_sc_error(L->c, k,
                        "%s: not a design parameter (a scatter draws the design "
                        "parameters of `flexpm gradcheck --params`: pzt.a1, link.thickness, "
                        "link.youngs_modulus, manipulator.platform_mass, …)",
                        kpath);
  fpm_status st = fpm_sc_fields(L->c, map, kpath, kpath, dist_keys, NULL, val);
  if (st) return st;
  char path[FPM_SPATH_LEN + 16];
  snprintf(path, sizeof path, "%s.distribution", kpath);
  if (!val[D_DIST]) return fpm_sc_missing(L->c, map, path, "uniform or normal");
  if (val[D_DIST]->kind != FPM_YSCALAR ||
      (strcmp(val[D_DIST]->text, "uniform") && strcmp(val[D_DIST]->text, "normal")))
    return fpm_sc_expected(L->c, val[D_DIST], path, "uniform or normal");
  K->normal = val[D_DIST]->text[0] == 'n';
  K->at = k;
  if ((st = dist_number(L, val, D_MIN, kpath, 1, &K->lo)) ||
      (st = dist_number(L, val, D_MAX, kpath, 1, &K->hi)))
    return st;
  if (!(K->lo < K->hi)) return fpm_sc_error(L->c, val[D_MAX], "%s: min must be below max", kpath);
  if (K->normal) {
    if ((st = dist_number(L, val, D_MEAN, kpath, 1, &K->mean)) ||
        (st = dist_number(L, val, D_SD, kpath, 1, &K->sd)))
      return st;
    if (K->mean < K->lo || K->mean > K->hi)
      return fpm_sc_error(L->c, val[D_MEAN], "%s: the mean must lie within [min, max]", kpath);
  } else if (val[D_MEAN] || val[D_SD]) {
    return fpm_sc_error(L->c, val[D_MEAN] ? val[D_MEAN] : val[D_SD],
                        "%s: mean and sd are for distribution: normal", kpath);
  }
  snprintf(path, sizeof path, "%s.relative", kpath);
  if ((st = get_relative(L, val[D_REL], path, &K->relative))) return st;
  K->variable = variable_of(L->pb, K->design);
  if (K->variable >= 0 && !K->relative)
    return fpm_sc_error(L->c, k,
                        "%s: a design variable of the problem scatters about the value "
                        "the optimizer chooses: give its scatter as factors, with relative: true",
                        kpath);
  if (K->relative && !(K->lo > 0.0))
    return fpm_sc_error(L->c, val[D_MIN], "%s: relative: the factors must be > 0", kpath);
  return FPM_OK;
}

static fpm_status parse_keys(cloader *L, const fpm_ynode *map)
{
  char got[FPM_YESC_LEN];
  if (map->kind != FPM_YMAP || map->n < 2 || map->n / 2 > FPM_MAX_SCATTER)
    return fpm_sc_error(L->c, map,
                        "scatter.keys: expected a mapping of 1 to %d design "
                        "parameters to their distributions, got %s",
                        FPM_MAX_SCATTER, fpm_ydescribe(map, got, sizeof got));
  for (size_t i = 0; i + 1 < map->n; i += 2) {
    const fpm_ynode *k = map->item[i];
    if (!is_text(k)) return fpm_sc_expected(L->c, k, "scatter.keys", "a design parameter name");
    for (int q = 0; q < L->nkeys; q++)
      if (!strcmp(fpm_design_info_of((fpm_design_id)L->key[q].design)->name, k->text))
        return fpm_sc_error(L->c, k, "scatter.keys.%s: duplicate key", k->text);
    fpm_status st = one_key(L, k, map->item[i + 1], &L->key[L->nkeys]);
    if (st) return st;
    L->nkeys++;
  }
  return FPM_OK;
}

static fpm_status parse_scatter(cloader *L, const fpm_ynode *map)
{
  const fpm_ynode *val[3];
  fpm_bound two = {FPM_BD_INCL, 2}, max = {FPM_BD_INCL, FPM_MAX_CASES};
  fpm_bound zero = {FPM_BD_INCL, 0}, umax = {FPM_BD_INCL, 4294967295.0};
  long samples = 0, seed = 1;
  fpm_status st = fpm_sc_fields(L->c, map, "scatter", "scatter", scatter_keys, NULL, val);
  if (st) return st;
  if (!val[0]) return fpm_sc_missing(L->c, map, "scatter.samples", "the number of samples");
  if (!val[2]) return fpm_sc_missing(L->c, map, "scatter.keys", "the parameters to scatter");
  if ((st = fpm_sc_long(L->c, val[0], "scatter.samples", two, max, &samples)) ||
      (val[1] && (st = fpm_sc_long(L->c, val[1], "scatter.seed", zero, umax, &seed))) ||
      (st = parse_keys(L, val[2])))
    return st;
  L->samples = (int)samples;
  L->seed = (unsigned long)seed;
  return FPM_OK;
}

/* ---- the Latin hypercube ----------------------------------------------- */

/* The value of key K at the quantile u ∈ (0, 1). */
static double draw(const scatter_key *K, double u)
{
  if (!K->normal) return K->lo + u * (K->hi - K->lo);
  double a = fpm_normal_cdf((K->lo - K->mean) / K->sd),
         b = fpm_normal_cdf((K->hi - K->mean) / K->sd);
  double x = K->mean + K->sd * fpm_normal_quantile(a + u * (b - a));
  return fmin(fmax(x, K->lo), K->hi);
}

static fpm_status sample(cloader *L)
{
  int n = L->samples, *perm = malloc((size_t)n * sizeof *perm);
  L->sample = malloc((size_t)n * (size_t)L->nkeys * sizeof *L->sample);
  if (!perm || !L->sample) {
    free(perm);
    return nomem(L);
  }
  uint64_t s = L->seed;
  for (int a = 0; a < L->nkeys; a++) {
    fpm_random_permutation(&s, perm, n);
    for (int i = 0; i < n; i++)
      L->sample[i * L->nkeys + a] = draw(&L->key[a], (perm[i] + fpm_random_uniform(&s)) / n);
  }
  free(perm);
  return FPM_OK;
}

/* ---- the cases --------------------------------------------------------- */

static int is_move_set(const char *set)
{
  for (int i = 0; move_prefixes[i]; i++)
    if (!strncmp(set, move_prefixes[i], strlen(move_prefixes[i]))) return 1;
  return 0;
}

/* The group of case C: its overrides that change the machine, and its scatter. */
static char *group_of(const fpm_study_case *c)
{
  size_t size = 0;
  char *g = NULL;
  FILE *f = open_memstream(&g, &size);
  if (!f) return NULL;
  for (int i = 0; i < c->nsets; i++)
    if (!is_move_set(c->sets[i])) fprintf(f, "%s\n", c->sets[i]);
  for (int a = 0; a < c->nscatter; a++)
    fprintf(f, "%d=%.17g\n", c->scatter_design[a], c->scatter_value[a]);
  if (fclose(f)) {
    free(g);
    return NULL;
  }
  return g;
}

/* Load the system of case C with its extra overrides EXTRA (nextra). */
static fpm_status load_case(cloader *L, fpm_study_case *c, char **extra, int nextra,
                            const fpm_ynode *at, const char *what)
{
  int n = L->nsys + c->nsets + nextra;
  const char **sets = malloc(((size_t)n + 1) * sizeof *sets);
  fpm_config *cfg = NULL;
  fpm_error e;
  if (!sets) return nomem(L);
  for (int i = 0; i < L->nsys; i++)
    sets[i] = L->sys_sets[i];
  for (int i = 0; i < c->nsets; i++)
    sets[L->nsys + i] = c->sets[i];
  for (int i = 0; i < nextra; i++)
    sets[L->nsys + c->nsets + i] = extra[i];
  fpm_status st = fpm_config_load(L->sys_path, sets, n, &cfg, &e);
  free(sets);
  if (st == FPM_ERR_NOMEM) return nomem(L);
  if (st != FPM_OK) return fpm_sc_error(L->c, at, "%s (case '%s'): %s", what, c->name, e.msg);
  c->params = *fpm_config_params(cfg);
  fpm_config_free(cfg);
  return FPM_OK;
}

static fpm_status scenario_sets(cloader *L, int s, fpm_study_case *c)
{
  const fpm_ynode *q = s >= 0 ? L->set_seq[s] : NULL;
  c->nsets = !q ? 0 : q->kind == FPM_YSEQ ? (int)q->n : 1;
  if (!c->nsets) return FPM_OK;
  if (!(c->sets = calloc((size_t)c->nsets, sizeof *c->sets))) return nomem(L);
  for (int i = 0; i < c->nsets; i++)
    if (!(c->sets[i] = strdup((q->kind == FPM_YSEQ ? q->item[i] : q)->text))) return nomem(L);
  return FPM_OK;
}

/* Case C: scenario S (−1: the system), sample I (−1: none). */
static fpm_status make_case(cloader *L, int s, int i, fpm_study_case *c)
{
  char *extra[FPM_MAX_SCATTER] = {0};
  int nextra = 0;
  fpm_status st;
  if (s >= 0 && i >= 0)
    snprintf(c->name, sizeof c->name, "%.50s/%d", L->names[s], i + 1);
  else if (s >= 0)
    snprintf(c->name, sizeof c->name, "%s", L->names[s]);
  else
    snprintf(c->name, sizeof c->name, "sample_%d", i + 1);
  for (int k = 0; k < FPM_OPT_MAX_VARS; k++)
    c->factor[k] = 1.0;
  if ((st = scenario_sets(L, s, c))) return st;
  const fpm_ynode *at = s >= 0 ? L->scen_at[s] : L->key[0].at;
  char what[FPM_SPATH_LEN];
  snprintf(what, sizeof what, s >= 0 ? "scenarios[%d]" : "scatter", s + 1);
  if ((st = load_case(L, c, NULL, 0, at, what))) return st;
  for (int a = 0; i >= 0 && a < L->nkeys && st == FPM_OK; a++) {
    const scatter_key *K = &L->key[a];
    double v = L->sample[i * L->nkeys + a];
    c->scatter_design[c->nscatter] = K->design;
    c->scatter_value[c->nscatter] = v;
    c->scatter_relative[c->nscatter++] = K->relative;
    if (K->variable >= 0) {
      c->factor[K->variable] = v;
      continue;
    }
    char num[FPM_NUM_LEN];
    double x = K->relative ? v * fpm_design_get(&c->params, (fpm_design_id)K->design) : v;
    const char *name = fpm_design_info_of((fpm_design_id)K->design)->name;
    if (!(extra[nextra] = malloc(strlen(name) + sizeof num + 2)))
      st = nomem(L);
    else
      sprintf(extra[nextra++], "%s=%s", name, fpm_num_text(x, num, sizeof num));
  }
  if (st == FPM_OK && nextra) {
    snprintf(what, sizeof what, "scatter, sample %d", i + 1);
    st = load_case(L, c, extra, nextra, L->key[0].at, what);
  }
  for (int a = 0; a < nextra; a++)
    free(extra[a]);
  if (st == FPM_OK && !(c->group = group_of(c))) st = nomem(L);
  return st;
}

static fpm_status make_cases(cloader *L)
{
  int ns = L->nscen ? L->nscen : 1, ni = L->samples ? L->samples : 1;
  if (ns * ni > FPM_MAX_CASES)
    return fpm_sc_error(L->c, L->key[0].at, "%d scenarios × %d samples = %d cases: at most %d", ns,
                        ni, ns * ni, FPM_MAX_CASES);
  if (!(L->out = calloc((size_t)(ns * ni), sizeof *L->out))) return nomem(L);
  for (int s = 0; s < ns; s++)
    for (int i = 0; i < ni; i++) {
      fpm_status st = make_case(L, L->nscen ? s : -1, L->samples ? i : -1, &L->out[L->n++]);
      if (st) return st;
    }
  return FPM_OK;
}

fpm_status fpm_cases_load(const fpm_sctx *c, const fpm_ynode *scenarios, const fpm_ynode *scatter,
                          const char *sys_path, const char *const *sys_sets, int nsys,
                          const fpm_problem_def *pb, fpm_study_case **out, int *ncases)
{
  cloader L;
  memset(&L, 0, sizeof L);
  L.c = c;
  L.sys_path = sys_path;
  L.sys_sets = sys_sets;
  L.nsys = nsys;
  L.pb = pb;
  *out = NULL;
  *ncases = 0;
  if (!scenarios && !scatter) return FPM_OK;
  fpm_status st = FPM_OK;
  if (scenarios) st = parse_scenarios(&L, scenarios);
  if (st == FPM_OK && scatter && (st = parse_scatter(&L, scatter)) == FPM_OK) st = sample(&L);
  if (st == FPM_OK) st = make_cases(&L);
  free(L.sample);
  if (st != FPM_OK) {
    fpm_cases_free(L.out, L.n);
    return st;
  }
  *out = L.out;
  *ncases = L.n;
  return FPM_OK;
}

void fpm_cases_free(fpm_study_case *cs, int n)
{
  for (int k = 0; cs && k < n; k++) {
    for (int i = 0; i < cs[k].nsets; i++)
      free(cs[k].sets[i]);
    free(cs[k].sets);
    free(cs[k].group);
  }
  free(cs);
}
