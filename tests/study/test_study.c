/* test_study.c — the study loader: the shipped studies with their problems
 * and systems, --set routing, the source text, and one test per class of
 * bad study or problem file (status, file:line:column, key path, what was
 * expected, what was given).
 *
 * Usage: test_study SOURCE_ROOT   (the folder holding configs/ and problems/)
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/study.h"

typedef struct {
  char root[2048]; /* absolute source root */
  char tmp[2048];  /* scratch folder for bad inputs */
} fixture;

static const fixture *fx_of(void **state)
{
  return (const fixture *)*state;
}

/* ---- helpers ----------------------------------------------------------- */

/* S with {T} (the scratch folder), {S} (its s.yaml), {P} (its p.yaml) and
 * {C} (the configs folder) replaced. */
static char *subst(const fixture *fx, const char *s)
{
  char configs[2100], study[2100], problem[2100];
  size_t cap = strlen(s) * 8 + 8192, n = 0;
  char *out = malloc(cap);
  assert_non_null(out);
  snprintf(configs, sizeof configs, "%s/configs", fx->root);
  snprintf(study, sizeof study, "%s/s.yaml", fx->tmp);
  snprintf(problem, sizeof problem, "%s/p.yaml", fx->tmp);
  while (*s) {
    const char *r = NULL;
    if (strncmp(s, "{T}", 3) == 0) r = fx->tmp;
    if (strncmp(s, "{S}", 3) == 0) r = study;
    if (strncmp(s, "{P}", 3) == 0) r = problem;
    if (strncmp(s, "{C}", 3) == 0) r = configs;
    if (r) {
      assert_true(n + strlen(r) < cap);
      memcpy(out + n, r, strlen(r));
      n += strlen(r);
      s += 3;
    } else {
      assert_true(n + 1 < cap);
      out[n++] = *s++;
    }
  }
  out[n] = '\0';
  return out;
}

static char *read_all(const char *path)
{
  FILE *f = fopen(path, "rb");
  char *s;
  long n;
  assert_non_null(f);
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  s = malloc((size_t)n + 1);
  assert_non_null(s);
  assert_int_equal(fread(s, 1, (size_t)n, f), (size_t)n);
  s[n] = '\0';
  fclose(f);
  return s;
}

static void write_tmp(const fixture *fx, const char *name, const char *text)
{
  char path[2100], *t = subst(fx, text);
  FILE *f;
  snprintf(path, sizeof path, "%s/%s", fx->tmp, name);
  f = fopen(path, "wb");
  assert_non_null(f);
  fputs(t, f);
  assert_int_equal(fclose(f), 0);
  free(t);
}

static fpm_study *load(const char *path, const char *const *sets, int nsets)
{
  fpm_study *s = NULL;
  fpm_error e;
  fpm_status st = fpm_study_load(path, sets, nsets, &s, &e);
  if (st) fprintf(stderr, "unexpected error: %s\n", e.msg);
  assert_int_equal(st, FPM_OK);
  assert_non_null(s);
  return s;
}

static fpm_study *load_shipped(const fixture *fx, const char *name, const char *const *sets,
                               int nsets)
{
  char path[2100];
  snprintf(path, sizeof path, "%s/configs/%s", fx->root, name);
  return load(path, sets, nsets);
}

/* The study s.yaml and problem p.yaml in the scratch folder. */
static void write_pair(const fixture *fx, const char *study, const char *problem)
{
  write_tmp(fx, "s.yaml", study);
  write_tmp(fx, "p.yaml", problem);
}

static void expect_error(void **state, const char *study, const char *problem,
                         const char *const *sets, int nsets, const char *want)
{
  const fixture *fx = fx_of(state);
  char path[2100], *w = subst(fx, want);
  fpm_study *s = (fpm_study *)1;
  fpm_error e;
  fpm_status st;
  const char *p;
  write_pair(fx, study, problem);
  snprintf(path, sizeof path, "%s/s.yaml", fx->tmp);
  st = fpm_study_load(path, sets, nsets, &s, &e);
  assert_int_equal(st, FPM_ERR_CONFIG);
  assert_int_equal(e.status, FPM_ERR_CONFIG);
  assert_null(s);
  for (p = e.msg; *p; p++)
    assert_true((unsigned char)*p >= 0x20);
  assert_string_equal(e.msg, w);
  free(w);
}

/* Lines 1-3 of a good study; tests append from line 4. */
#define STUDY "study:\n  system: {C}/paper.yaml\n  problem: p.yaml\n"
/* Lines 1-5 of a good problem; tests append from line 6. */
#define PROBLEM_HEAD "name: t\nvariables:\n"
#define VAR_KP "  - {name: control.kp, lower: 2000, upper: 40000}\n"
#define OBJECTIVE "objective:\n  - {metric: settling_surrogate, scale: 0.01}\n"
#define PROBLEM PROBLEM_HEAD VAR_KP OBJECTIVE

static void study_error(void **state, const char *extra, const char *want)
{
  char text[4096];
  snprintf(text, sizeof text, "%s%s", STUDY, extra);
  expect_error(state, text, PROBLEM, NULL, 0, want);
}

static void problem_error(void **state, const char *problem, const char *want)
{
  expect_error(state, STUDY, problem, NULL, 0, want);
}

static void set_error(void **state, const char *set, const char *want)
{
  const char *sets[1];
  sets[0] = set;
  expect_error(state, STUDY, PROBLEM, sets, 1, want);
}

/* ---- the shipped studies ----------------------------------------------- */

typedef struct {
  const char *name;
  double lower, upper, scale;
  int has_initial;
  double initial;
} var_spec;

/* The patch starts near the link tip, where every mode is damped (the
 * paper's placement makes mode 3 unstable): a 50 mm patch at 145 … 195 mm
 * for the placement problem, 150 … 190 mm with a1 up to 170 mm for the
 * co-design. */
static const var_spec A1 = {"pzt.a1", 0.005, 0.15, 0.05, 1, 0.145};
static const var_spec A2 = {"pzt.a2", 0.02, 0.195, 0.05, 1, 0.195};
static const var_spec A1_CO = {"pzt.a1", 0.005, 0.17, 0.05, 1, 0.15};
static const var_spec A2_CO = {"pzt.a2", 0.02, 0.195, 0.05, 1, 0.19};
static const var_spec KP = {"control.kp", 2000, 40000, 1e4, 0, 0};
static const var_spec KD = {"control.kd", 50, 2000, 500, 0, 0};
static const var_spec KF = {"pzt.kf", 0, 6000, 1500, 0, 0};
/* The link stays at least as wide as the 25 mm patch (pzt.width). */
static const var_spec WIDTH = {"link.width", 0.025, 0.05, 0.025, 0, 0};
static const var_spec THICK = {"link.thickness", 0.0008, 0.006, 0.0015, 0, 0};

static void assert_vars(const fpm_problem_def *d, const var_spec *const *v, int n)
{
  int i;
  assert_int_equal(d->nvars, n);
  for (i = 0; i < n; i++) {
    assert_int_equal(d->var[i].design, fpm_design_find(v[i]->name));
    assert_true(d->var[i].lower == v[i]->lower);
    assert_true(d->var[i].upper == v[i]->upper);
    assert_true(d->var[i].scale == v[i]->scale);
    assert_int_equal(d->var[i].has_initial, v[i]->has_initial);
    if (v[i]->has_initial) assert_true(d->var[i].initial == v[i]->initial);
  }
}

/* The objective of every shipped problem. */
static void assert_objective(const fpm_problem_def *d)
{
  assert_int_equal(d->nterms, 2);
  assert_int_equal(d->term[0].metric, FPM_M_SETTLING_SURROGATE);
  assert_true(d->term[0].weight == 1.0 && d->term[0].scale == 0.01);
  assert_int_equal(d->term[1].metric, FPM_M_RESIDUAL_RMS);
  assert_true(d->term[1].weight == 1.0 && d->term[1].scale == 2e-5);
}

/* The optimizer block of every shipped study; the rest are defaults. */
static void assert_optimizer(const fpm_opt_settings *o)
{
  fpm_opt_settings def;
  fpm_opt_settings_default(&def);
  assert_string_equal(o->algorithm, "LD_SLSQP");
  assert_string_equal(o->local_algorithm, def.local_algorithm);
  assert_true(o->xtol_rel == 1e-4 && o->ftol_rel == 1e-8);
  assert_true(o->ctol == def.ctol);
  assert_int_equal(o->max_evals, 80);
  assert_int_equal(o->multistart, def.multistart);
  assert_int_equal(o->seed, def.seed);
}

/* The system of a shipped study is the config NAME, unchanged. */
static void assert_system(const fixture *fx, const fpm_study *s, const char *name)
{
  char path[2100];
  fpm_config *c = NULL;
  fpm_error e;
  snprintf(path, sizeof path, "%s/configs/%s", fx->root, name);
  assert_int_equal(fpm_config_load(path, NULL, 0, &c, &e), FPM_OK);
  assert_string_equal(fpm_config_source_text(fpm_study_system(s)), fpm_config_source_text(c));
  assert_memory_equal(fpm_config_params(fpm_study_system(s)), fpm_config_params(c),
                      sizeof(fpm_params));
  assert_int_equal(fpm_config_params(fpm_study_system(s))->modes, 3);
  fpm_config_free(c);
}

static void assert_no_constraints_but(const fpm_problem_def *d, int eq34, int patch, int voltage,
                                      int force, int stress, int buckling, int mass)
{
  assert_int_equal(d->neq34, eq34 ? 2 : 0);
  assert_int_equal(d->has_patch_length, patch);
  assert_int_equal(d->has_voltage, voltage);
  assert_int_equal(d->has_force, force);
  assert_int_equal(d->has_stress, stress);
  assert_int_equal(d->has_buckling, buckling);
  assert_int_equal(d->has_mass, mass);
  assert_int_equal(d->has_stability, 1);
  assert_true(d->damping_min == 0.002);
  if (eq34) assert_true(d->eq34_modes[0] == 1 && d->eq34_modes[1] == 2);
  if (voltage) assert_true(d->voltage_max == 200);
  if (force) assert_true(d->force_max == 200);
  if (stress)
    assert_true(d->yield_strength == 276e6 && d->stress_safety == 2 &&
                !d->stress_yield_from_system);
  if (buckling) assert_true(d->buckling_safety == 3);
  if (mass) assert_true(d->mass_max == 1.6);
}

static void test_codesign(void **state)
{
  static const var_spec *const v[] = {&A1_CO, &A2_CO, &KP, &KD, &KF, &WIDTH, &THICK};
  fpm_study *s = load_shipped(fx_of(state), "codesign.yaml", NULL, 0);
  const fpm_problem_def *d = fpm_study_problem(s);
  assert_string_equal(fpm_study_name(s), "codesign");
  assert_string_equal(d->name, "codesign");
  assert_non_null(strstr(d->description, "Co-design of the PZT patch"));
  assert_vars(d, v, 7);
  assert_objective(d);
  assert_no_constraints_but(d, 1, 1, 1, 1, 1, 1, 1);
  assert_true(d->patch_min == 0.02 && d->patch_max == 0.08);
  assert_optimizer(fpm_study_optimizer(s));
  assert_system(fx_of(state), s, "paper.yaml");
  fpm_study_free(s);
}

static void test_pzt_placement(void **state)
{
  static const var_spec *const v[] = {&A1, &A2};
  fpm_study *s = load_shipped(fx_of(state), "study_pzt_placement.yaml", NULL, 0);
  const fpm_problem_def *d = fpm_study_problem(s);
  assert_string_equal(fpm_study_name(s), "pzt_placement");
  assert_string_equal(d->name, "pzt_placement");
  assert_vars(d, v, 2);
  assert_objective(d);
  assert_no_constraints_but(d, 1, 1, 0, 0, 0, 0, 0);
  assert_true(d->patch_min == 0.045 && d->patch_max == 0.055);
  assert_optimizer(fpm_study_optimizer(s));
  assert_system(fx_of(state), s, "paper.yaml");
  fpm_study_free(s);
}

static void test_gains(void **state)
{
  static const var_spec *const v[] = {&KP, &KD, &KF};
  fpm_study *s = load_shipped(fx_of(state), "study_gains.yaml", NULL, 0);
  const fpm_problem_def *d = fpm_study_problem(s);
  assert_string_equal(fpm_study_name(s), "gains");
  assert_string_equal(d->name, "gains");
  assert_vars(d, v, 3);
  assert_objective(d);
  assert_no_constraints_but(d, 0, 0, 1, 1, 0, 0, 0);
  assert_optimizer(fpm_study_optimizer(s));
  assert_system(fx_of(state), s, "tip_patch.yaml");
  fpm_study_free(s);
}

static void test_cross_section(void **state)
{
  static const var_spec *const v[] = {&WIDTH, &THICK};
  fpm_study *s = load_shipped(fx_of(state), "study_cross_section.yaml", NULL, 0);
  const fpm_problem_def *d = fpm_study_problem(s);
  assert_string_equal(fpm_study_name(s), "cross_section");
  assert_string_equal(d->name, "cross_section");
  assert_vars(d, v, 2);
  assert_objective(d);
  assert_no_constraints_but(d, 0, 0, 0, 0, 1, 1, 1);
  assert_optimizer(fpm_study_optimizer(s));
  assert_system(fx_of(state), s, "tip_patch.yaml");
  fpm_study_free(s);
}

/* ---- --set and the source text ------------------------------------------ */

static void test_sets(void **state)
{
  const char *sets[] = {"optimizer.algorithm=LD_MMA", "control.kp=20000", "optimizer.multistart=4",
                        "study.name=fast"};
  fpm_study *s = load_shipped(fx_of(state), "study_gains.yaml", sets, 4);
  const char *src = fpm_study_source_text(s);
  assert_string_equal(fpm_study_optimizer(s)->algorithm, "LD_MMA");
  assert_int_equal(fpm_study_optimizer(s)->multistart, 4);
  assert_string_equal(fpm_study_name(s), "fast");
  assert_true(fpm_config_params(fpm_study_system(s))->kp == 20000);
  assert_true(fpm_config_params(fpm_study_system(s))->kd == 500);
  assert_non_null(strstr(src, "\n# --set control.kp=20000\n"));
  assert_non_null(strstr(src, "\n# --set optimizer.algorithm=LD_MMA\n"));
  assert_non_null(strstr(src, "\n# --set study.name=fast\n"));
  fpm_study_free(s);
}

/* problem.* --set reach the problem file's keys: a limit (also one the
 * file does not have), a variable's bound, a term's weight; each is in the
 * source text, so that a resume sees it. */
static void test_problem_sets(void **state)
{
  const char *sets[] = {"problem.constraints.voltage_max=300", "problem.constraints.force_max=150",
                        "problem.variables.control.kd.upper=3000",
                        "problem.objective.residual_rms.weight=2.5", "problem.name=front"};
  fpm_study *s = load_shipped(fx_of(state), "study_gains.yaml", sets, 5);
  const fpm_problem_def *p = fpm_study_problem(s);
  assert_true(p->has_voltage && p->voltage_max == 300);
  assert_true(p->has_force && p->force_max == 150);
  int kd = -1, rms = -1;
  for (int i = 0; i < p->nvars; i++)
    if (p->var[i].design == FPM_DP_KD) kd = i;
  for (int i = 0; i < p->nterms; i++)
    if (p->term[i].metric == FPM_M_RESIDUAL_RMS) rms = i;
  assert_true(kd >= 0 && p->var[kd].upper == 3000);
  assert_true(rms >= 0 && p->term[rms].weight == 2.5);
  assert_string_equal(p->name, "front");
  assert_non_null(
    strstr(fpm_study_source_text(s), "\n# --set problem.constraints.voltage_max=300\n"));
  fpm_study_free(s);
}

/* The study, problem and system texts, in this order, each under its
 * "# ---- FILE ----" line. */
static void test_source_text(void **state)
{
  const fixture *fx = fx_of(state);
  const char *names[] = {"configs/codesign.yaml", "problems/codesign.yaml", "configs/paper.yaml"};
  char path[2100], head[2200];
  fpm_study *s = load_shipped(fx, "codesign.yaml", NULL, 0);
  const char *src = fpm_study_source_text(s), *at = src;
  int i;
  for (i = 0; i < 3; i++) {
    char *text;
    const char *h;
    snprintf(path, sizeof path, "%s/%s", fx->root, names[i]);
    text = read_all(path);
    /* The loader names files as it reached them (configs/../problems/...). */
    h = strstr(at, "# ---- ");
    assert_non_null(h);
    assert_non_null(strstr(h, text));
    assert_true(strstr(h, text) > h);
    at = strstr(h, text) + strlen(text);
    free(text);
  }
  snprintf(head, sizeof head, "# ---- %s/configs/codesign.yaml ----\n", fx->root);
  assert_memory_equal(src, head, strlen(head));
  snprintf(head, sizeof head, "# ---- %s/configs/../problems/codesign.yaml ----\n", fx->root);
  assert_non_null(strstr(src, head));
  snprintf(head, sizeof head, "# ---- %s/configs/paper.yaml ----\n", fx->root);
  assert_non_null(strstr(src, head));
  fpm_study_free(s);
}

/* No optimizer section: fpm_opt_settings_default; no study.name: the base
 * name; paths from --set are relative to the study file too. */
static void test_defaults(void **state)
{
  const fixture *fx = fx_of(state);
  const char *sets[] = {"study.problem=q.yaml"};
  char path[2100];
  fpm_opt_settings def;
  fpm_study *s;
  write_pair(fx, STUDY, PROBLEM);
  write_tmp(fx, "q.yaml",
            PROBLEM_HEAD
            "  - {name: control.kp, lower: 2000, upper: 40000, initial: 3000}\n" OBJECTIVE);
  snprintf(path, sizeof path, "%s/s.yaml", fx->tmp);
  s = load(path, sets, 1);
  fpm_opt_settings_default(&def);
  assert_memory_equal(fpm_study_optimizer(s), &def, sizeof def);
  assert_string_equal(fpm_study_name(s), "s");
  assert_int_equal(fpm_study_problem(s)->var[0].has_initial, 1);
  assert_true(fpm_study_problem(s)->var[0].initial == 3000);
  assert_true(fpm_study_problem(s)->var[0].scale == 0);
  assert_true(fpm_study_problem(s)->term[0].weight == 1);
  assert_string_equal(fpm_study_problem(s)->description, "");
  fpm_study_free(s);
}

/* constraints.stress without yield: the limit is the system's
 * link.yield_strength, so each material is held to its own strength. */
static void test_stress_default_yield(void **state)
{
  const fixture *fx = fx_of(state);
  const char *steel[] = {"link.material=steel"};
  const char *own[] = {"link.yield_strength=123e6"};
  char path[2100];
  fpm_material *list;
  fpm_error e;
  fpm_study *s;
  const fpm_problem_def *d;
  int n, i;
  write_pair(fx, STUDY, PROBLEM "constraints:\n  stress: {safety_factor: 2}\n");
  snprintf(path, sizeof path, "%s/s.yaml", fx->tmp);

  s = load(path, NULL, 0);
  d = fpm_study_problem(s);
  assert_true(d->has_stress && d->stress_yield_from_system);
  assert_true(d->yield_strength == 276e6 && d->stress_safety == 2); /* paper.yaml */
  fpm_study_free(s);

  s = load(path, steel, 1);
  d = fpm_study_problem(s);
  assert_int_equal(fpm_materials(&list, &n, &e), FPM_OK);
  for (i = 0; i < n && strcmp(list[i].name, "steel") != 0; i++)
    continue;
  assert_true(i < n);
  assert_true(d->yield_strength == list[i].yield_strength);
  assert_true(d->yield_strength == fpm_config_params(fpm_study_system(s))->yield_strength);
  free(list);
  fpm_study_free(s);

  s = load(path, own, 1);
  assert_true(fpm_study_problem(s)->yield_strength == 123e6);
  fpm_study_free(s);

  /* An explicit yield wins over the system's. */
  write_pair(fx, STUDY, PROBLEM "constraints:\n  stress: {yield: 2e8, safety_factor: 3}\n");
  s = load(path, steel, 1);
  d = fpm_study_problem(s);
  assert_true(d->yield_strength == 2e8 && d->stress_safety == 3 && !d->stress_yield_from_system);
  fpm_study_free(s);
}

/* ---- robust studies: scenarios, scatter, aggregate, start --------------- */

#define SC1 "scenarios:\n  - {name: a, set: [trajectory.direction_deg=1]}\n"

static void test_err_scenarios(void **state)
{
  study_error(state, "scenarios: 3\n",
              "{S}:4:12: scenarios: expected a list of 1 to 64 scenarios ({name, set}), got '3'");
  study_error(state, "scenarios:\n  - {name: a}\n",
              "{S}:5:5: scenarios[1].set: missing required value (a list of section.key=value "
              "overrides)");
  study_error(state, "scenarios:\n  - {name: a, set: [foo]}\n",
              "{S}:5:21: scenarios[1].set: expected a section.key=value override of the system, "
              "as for --set, got 'foo'");
  study_error(state, "scenarios:\n  - {name: a, set: [trajectory.direction_deg=abc]}\n",
              "{S}:5:5: scenarios[1] (case 'a'): --set 'trajectory.direction_deg=abc': "
              "trajectory.direction_deg: expected a finite number [deg], got 'abc'");
  study_error(state, SC1 "  - {name: a, set: [trajectory.direction_deg=2]}\n",
              "{S}:6:12: scenarios[2].name: 'a' names scenario 1 too: names must differ");
  study_error(state, "scenarios:\n  - {nam: a, set: [trajectory.direction_deg=1]}\n",
              "{S}:5:6: scenarios[1].nam: unknown key (the keys of a scenario are: name, set)");
}

static void test_err_aggregate_and_start(void **state)
{
  study_error(state, "  aggregate: worst\n",
              "{S}:4:14: study.aggregate: the study has no scenarios: and no scatter: to "
              "aggregate over");
  study_error(state, "  aggregate: max\n" SC1,
              "{S}:4:14: study.aggregate: expected worst (the worst case, a KS aggregate) or "
              "mean, got 'max'");
  study_error(state, "  ks_rho: 0\n" SC1, "{S}:4:11: study.ks_rho: expected a number > 0, got '0'");
  study_error(state, "  start: nothere.yaml\n",
              "{S}:4:10: study.start: cannot read '{T}/nothere.yaml': No such file or directory");
  study_error(
    state, "  start: {C}/servo_optimum.yaml\n",
    "{S}:4:10: study.start: '{C}/servo_optimum.yaml' has control.kp = 2.077e+06, outside the "
    "variable's bounds [2000, 40000]");
}

#define SCATTER "scatter:\n  samples: 4\n  keys:\n"

static void test_err_scatter(void **state)
{
  study_error(state, SCATTER "    link.foo: {distribution: uniform, min: 1, max: 2}\n",
              "{S}:7:5: scatter.keys.link.foo: not a design parameter (a scatter draws the "
              "design parameters of `flexpm gradcheck --params`: pzt.a1, link.thickness, "
              "link.youngs_modulus, manipulator.platform_mass, …)");
  study_error(state, SCATTER "    control.kp: {distribution: uniform, min: 1000, max: 2000}\n",
              "{S}:7:5: scatter.keys.control.kp: a design variable of the problem scatters "
              "about the value the optimizer chooses: give its scatter as factors, with "
              "relative: true");
  study_error(state,
              SCATTER "    link.thickness: {distribution: normal, min: 0.001, max: 0.002, "
                      "mean: 0.0015}\n",
              "{S}:7:36: scatter.keys.link.thickness.sd: missing required value (a number)");
  study_error(state,
              "scatter:\n  samples: 1\n  keys:\n    link.thickness: {distribution: "
              "uniform, min: 0.001, max: 0.002}\n",
              "{S}:5:12: scatter.samples: expected an integer from 2 to 64, got '1'");
  study_error(state,
              SCATTER "    link.thickness: {distribution: uniform, min: 0.002, max: 0.001}\n",
              "{S}:7:62: scatter.keys.link.thickness: min must be below max");
  study_error(state, SCATTER "    link.thickness: {distribution: lognormal, min: 1, max: 2}\n",
              "{S}:7:36: scatter.keys.link.thickness.distribution: expected uniform or normal, "
              "got 'lognormal'");
  study_error(state,
              "scatter:\n  samples: 40\n  keys:\n    link.thickness: {distribution: "
              "uniform, min: 0.001, max: 0.002}\n" SC1
              "  - {name: b, set: [trajectory.direction_deg=2]}\n",
              "{S}:7:5: 2 scenarios × 40 samples = 80 cases: at most 64");
  /* a drawn value the config refuses names its sample and key */
  study_error(state,
              SCATTER "    link.thickness: {distribution: uniform, min: -0.002, max: 0.001}\n",
              "{S}:7:5: scatter, sample 1 (case 'sample_1'): --set "
              "'link.thickness=-0.0001667305872081711': link.thickness: expected a number > 0 "
              "[m], got '-0.0001667305872081711'");
}

/* ---- bad study files --------------------------------------------------- */

static void test_err_study_unknown_key(void **state)
{
  expect_error(state, "study:\n  sytem: x\n", PROBLEM, NULL, 0,
               "{S}:2:3: study.sytem: unknown key (the keys of study are: name, "
               "system, problem, aggregate, ks_rho, start)");
}

static void test_err_optimizer_unknown_key(void **state)
{
  study_error(state, "optimizer:\n  maxevals: 3\n",
              "{S}:5:3: optimizer.maxevals: unknown key (the keys of optimizer are: "
              "algorithm, local_algorithm, xtol_rel, ftol_rel, ctol, max_evals, "
              "multistart, seed)");
}

static void test_err_unknown_section(void **state)
{
  study_error(state, "control:\n  kp: 1\n",
              "{S}:4:1: unknown section 'control' (known: study, optimizer, scenarios, scatter)");
}

static void test_err_study_shape(void **state)
{
  expect_error(
    state, "- study\n", PROBLEM, NULL, 0,
    "{S}:1:1: expected a mapping of sections (study, optimizer, scenarios, scatter), got a "
    "sequence of 1 item");
  expect_error(
    state, "study: paper.yaml\n", PROBLEM, NULL, 0,
    "{S}:1:8: study: expected a mapping of keys (name, system, problem, aggregate, ks_rho, start), "
    "got 'paper.yaml'");
  study_error(state, "study:\n  name: x\n",
              "{S}:4:1: study: duplicate section (first at line 1, column 1)");
  expect_error(state, "study:\n  problem: p.yaml\n  problem: q.yaml\n", PROBLEM, NULL, 0,
               "{S}:3:3: study.problem: duplicate key (first at line 2, column 3)");
  study_error(state, "optimizer:\n  max_evals: 3\n  max_evals: 4\n",
              "{S}:6:3: optimizer.max_evals: duplicate key (first at line 5, column 3)");
}

static void test_err_wrong_type(void **state)
{
  study_error(state, "optimizer:\n  max_evals: [80]\n",
              "{S}:5:14: optimizer.max_evals: expected an integer >= 1, got a sequence "
              "of 1 item");
  study_error(state, "optimizer:\n  xtol_rel: {a: 1}\n",
              "{S}:5:13: optimizer.xtol_rel: expected a number > 0, got a mapping");
  expect_error(state, "study:\n  system: [a, b]\n  problem: p.yaml\n", PROBLEM, NULL, 0,
               "{S}:2:11: study.system: expected a file name, got a sequence of 2 items");
  problem_error(state, "name: t\nvariables:\n  kp: 1\n" OBJECTIVE,
                "{P}:3:3: variables: expected a sequence of 1 to 32 variables, got a "
                "mapping");
  problem_error(state, "name: t\nvariables: []\n" OBJECTIVE,
                "{P}:2:12: variables: expected a sequence of 1 to 32 variables, got a "
                "sequence of 0 items");
  problem_error(state, PROBLEM_HEAD "  - control.kp\n" OBJECTIVE,
                "{P}:3:5: variables[1]: expected a mapping of keys (name, lower, upper, "
                "initial, scale), got 'control.kp'");
  problem_error(state,
                PROBLEM_HEAD VAR_KP
                "objective:\n  - {metric: settling_surrogate, weight: heavy, scale: 0.01}\n",
                "{P}:5:42: objective[1].weight: expected a number > 0, got 'heavy'");
  problem_error(state, PROBLEM "constraints:\n  stress: 276e6\n",
                "{P}:7:11: constraints.stress: expected a mapping of keys (yield, "
                "safety_factor), got '276e6'");
  problem_error(state, PROBLEM "constraints:\n  eq34_modes: 1\n",
                "{P}:7:15: constraints.eq34_modes: expected a sequence of distinct "
                "integers from 1 to 8, got '1'");
  study_error(state, "  name: a/b\n",
              "{S}:4:9: study.name: expected a name of 1 to 63 letters, digits, '_', "
              "'-' or '.', got 'a/b'");
}

static void test_err_lax_number(void **state)
{
  study_error(state, "optimizer:\n  xtol_rel: 12abc\n",
              "{S}:5:13: optimizer.xtol_rel: expected a number > 0, got '12abc'");
  study_error(state, "optimizer:\n  ftol_rel: nan\n",
              "{S}:5:13: optimizer.ftol_rel: expected a number > 0, got 'nan'");
  study_error(state, "optimizer:\n  ctol: .inf\n",
              "{S}:5:9: optimizer.ctol: expected a number > 0, got '.inf'");
  study_error(state, "optimizer:\n  xtol_rel: \"1e-4\"\n",
              "{S}:5:13: optimizer.xtol_rel: expected a number > 0, got '\"1e-4\"' (a "
              "quoted string)");
  study_error(state, "optimizer:\n  max_evals: 8.0\n",
              "{S}:5:14: optimizer.max_evals: expected an integer >= 1, got '8.0'");
  study_error(state, "optimizer:\n  seed: -1\n",
              "{S}:5:9: optimizer.seed: expected an integer >= 0, got '-1'");
  study_error(state, "optimizer:\n  max_evals: 3000000000\n",
              "{S}:5:14: optimizer.max_evals: expected an integer from 1 to 2147483647, "
              "got '3000000000'");
  problem_error(state, PROBLEM_HEAD "  - {name: control.kp, lower: 010, upper: 40000}\n" OBJECTIVE,
                "{P}:3:31: variables[1].lower: expected a number >= 0 [N/m], got '010'");
}

static void test_err_missing(void **state)
{
  expect_error(state, "study:\n  problem: p.yaml\n", PROBLEM, NULL, 0,
               "{S}: study.system: missing required value (a file name, relative to the "
               "study file)");
  expect_error(state, "study:\n  system: {C}/paper.yaml\n", PROBLEM, NULL, 0,
               "{S}: study.problem: missing required value (a file name, relative to the "
               "study file)");
  expect_error(state, "optimizer:\n  max_evals: 3\n", PROBLEM, NULL, 0,
               "{S}: study.system: missing required value (a file name, relative to the "
               "study file)");
  problem_error(state, "name: t\n" OBJECTIVE,
                "{P}: variables: missing required value (a sequence of variables)");
  problem_error(state, PROBLEM_HEAD VAR_KP,
                "{P}: objective: missing required value (a sequence of objective terms)");
  problem_error(state, "variables:\n" VAR_KP OBJECTIVE,
                "{P}: name: missing required value (a name of 1 to 63 letters, digits, "
                "'_', '-' or '.')");
  problem_error(state, PROBLEM_HEAD "  - {name: control.kp, upper: 40000}\n" OBJECTIVE,
                "{P}:3:5: variables[1].lower: missing required value (a number >= 0 "
                "[N/m])");
  problem_error(state, PROBLEM_HEAD VAR_KP "objective:\n  - {metric: residual_rms}\n",
                "{P}:5:5: objective[1].scale: missing required value (a number > 0 [m])");
  problem_error(state, PROBLEM "constraints:\n  stress: {yield: 276e6}\n",
                "{P}:7:11: constraints.stress.safety_factor: missing required value (a "
                "number > 0)");
  problem_error(state, "",
                "{P}:1:1: expected a mapping of keys (name, description, variables, "
                "objective, constraints), got an empty value");
}

static void test_err_files(void **state)
{
  const fixture *fx = fx_of(state);
  char dir[2100], path[2100], want[4400];
  fpm_study *s = (fpm_study *)1;
  fpm_error e;
  expect_error(state, "study:\n  system: nope.yaml\n  problem: p.yaml\n", PROBLEM, NULL, 0,
               "{S}:2:11: study.system: cannot read '{T}/nope.yaml': No such file or "
               "directory");
  expect_error(state, STUDY "  problem: nope.yaml\n", PROBLEM, NULL, 0,
               "{S}:4:3: study.problem: duplicate key (first at line 3, column 3)");
  expect_error(state, "study:\n  system: {C}/paper.yaml\n  problem: nope.yaml\n", PROBLEM, NULL, 0,
               "{S}:3:12: study.problem: cannot read '{T}/nope.yaml': No such file or "
               "directory");
  /* A folder cannot be read as a file (permissions do not stop root). */
  snprintf(dir, sizeof dir, "%s/sub", fx->tmp);
  assert_int_equal(mkdir(dir, 0700), 0);
  expect_error(state, "study:\n  system: {C}/paper.yaml\n  problem: sub\n", PROBLEM, NULL, 0,
               "{S}:3:12: study.problem: cannot read '{T}/sub': Is a directory");
  expect_error(state, "study:\n  system: sub\n  problem: p.yaml\n", PROBLEM, NULL, 0,
               "{S}:2:11: study.system: cannot read '{T}/sub': Is a directory");
  assert_int_equal(rmdir(dir), 0);
  /* The study file itself. */
  snprintf(path, sizeof path, "%s/none.yaml", fx->tmp);
  snprintf(want, sizeof want, "%s: cannot read: No such file or directory", path);
  assert_int_equal(fpm_study_load(path, NULL, 0, &s, &e), FPM_ERR_CONFIG);
  assert_null(s);
  assert_string_equal(e.msg, want);
}

/* An error in the system config is the config layer's own message. */
static void test_err_system(void **state)
{
  const char *sets[] = {"control.kp=-1"};
  expect_error(state, STUDY, PROBLEM, sets, 1,
               "--set 'control.kp=-1': control.kp: expected a number >= 0 [N/m], got '-1'");
}

/* docs/servo.md §4: a study needs the continuous controller. */
static void test_err_sampled_system(void **state)
{
  const char *sets[] = {"control.sample_rate=10000"};
  expect_error(state, STUDY, PROBLEM, sets, 1,
               "{S}:2:11: study.system: control.sample_rate = 10000 Hz: a study needs the "
               "continuous controller, because its gradients come from forward sensitivities, "
               "which cannot follow the jump of the held command at every sample; optimize with "
               "sample_rate 0 (the continuous model; add 1/(2 f_s) to control.loop_delay) and "
               "check the optimum with `flexpm simulate DIR/design.yaml --set "
               "control.sample_rate=...`");
}

/* docs/servo.md §6: k_i, tau_f and tau_v are states only for positive values. */
static void test_err_servo_lower_bound(void **state)
{
  problem_error(
    state, PROBLEM_HEAD "  - {name: control.ki, lower: 0, upper: 2e6, initial: 1e5}\n" OBJECTIVE,
    "{P}:3:31: variables[1].lower (0) must be > 0: control.ki is a state of the "
    "model only for positive values, and its derivative at 0 is one-sided "
    "(docs/servo.md §6)");
}

/* ---- bad problem files ------------------------------------------------- */

static void test_err_problem_unknown_keys(void **state)
{
  problem_error(state, PROBLEM "constraint:\n  force_max: 1\n",
                "{P}:6:1: constraint: unknown key (the keys of a problem are: name, "
                "description, variables, objective, constraints)");
  problem_error(state, PROBLEM_HEAD "  - {name: control.kp, lower: 2000, uper: 40000}\n" OBJECTIVE,
                "{P}:3:37: variables[1].uper: unknown key (the keys of a variable are: "
                "name, lower, upper, initial, scale)");
  problem_error(state,
                PROBLEM_HEAD VAR_KP "objective:\n  - {metric: settling_surrogate, scael: 0.01}\n",
                "{P}:5:34: objective[1].scael: unknown key (the keys of an objective term "
                "are: metric, weight, scale)");
  problem_error(state, PROBLEM "constraints:\n  voltage: 200\n",
                "{P}:7:3: constraints.voltage: unknown key (the keys of constraints are: "
                "eq34_modes, patch_length, voltage_max, force_max, stress, "
                "buckling_safety_factor, moving_mass_max, stability_margin)");
  problem_error(state, PROBLEM "constraints:\n  patch_length: {min: 0.02, mx: 0.08}\n",
                "{P}:7:29: constraints.patch_length.mx: unknown key (the keys of "
                "constraints.patch_length are: min, max)");
  problem_error(state, PROBLEM "name: u\n",
                "{P}:6:1: name: duplicate key (first at line 1, column 1)");
}

static void test_err_unknown_design(void **state)
{
  problem_error(state, PROBLEM_HEAD "  - {name: control.kz, lower: 1, upper: 2}\n" OBJECTIVE,
                "{P}:3:12: variables[1].name: expected one of the design parameters "
                "(pzt.a1, pzt.a2, control.kp, control.kd, pzt.kf, link.width, "
                "link.thickness, link.youngs_modulus, link.density, "
                "manipulator.platform_mass, manipulator.slider_mass, control.ki, "
                "control.derivative_filter_tau, pzt.amplifier_tau), got 'control.kz'");
}

static void test_err_unknown_metric(void **state)
{
  char want[2048];
  size_t n;
  int i;
  n = (size_t)snprintf(want, sizeof want,
                       "{P}:5:14: objective[1].metric: expected one of the metrics (");
  for (i = 0; i < FPM_M_EQ34_MARGIN; i++)
    n += (size_t)snprintf(want + n, sizeof want - n, "%s, ", fpm_metric_name((fpm_metric_id)i));
  snprintf(want + n, sizeof want - n, "eq34_margin_1 to eq34_margin_%d), got 'settling'",
           FPM_MAX_MODES);
  assert_non_null(strstr(want, "settling_time, residual_rms, settling_surrogate, "));
  problem_error(state, PROBLEM_HEAD VAR_KP "objective:\n  - {metric: settling, scale: 1}\n", want);
  problem_error(state,
                PROBLEM_HEAD VAR_KP "objective:\n  - {metric: residual_rms, scale: 1}\n"
                                    "  - {metric: residual_rms, scale: 2}\n",
                "{P}:6:14: objective[2].metric: duplicate metric residual_rms (first at "
                "line 5, column 14)");
}

static void test_err_unknown_algorithm(void **state)
{
  const char *what =
    "an algorithm of fpm_optimize (an NLopt name such as LD_SLSQP, LD_MMA, LD_CCSAQ, "
    "LN_COBYLA, LN_BOBYQA, GN_ISRES, G_MLSL_LDS, G_MLSL, or IPOPT)";
  char want[1024];
  snprintf(want, sizeof want, "{S}:5:14: optimizer.algorithm: expected %s, got 'LD_FOO'", what);
  study_error(state, "optimizer:\n  algorithm: LD_FOO\n", want);
  snprintf(want, sizeof want,
           "--set 'optimizer.local_algorithm=slsqp': "
           "optimizer.local_algorithm: expected %s, got 'slsqp'",
           what);
  set_error(state, "optimizer.local_algorithm=slsqp", want);
}

static void test_err_bounds(void **state)
{
  problem_error(state, PROBLEM_HEAD "  - {name: control.kp, lower: 40000, upper: 2000}\n" OBJECTIVE,
                "{P}:3:45: variables[1].lower (40000) must be less than variables[1].upper "
                "(2000)");
  problem_error(state, PROBLEM_HEAD "  - {name: control.kp, lower: 2000, upper: 2000}\n" OBJECTIVE,
                "{P}:3:44: variables[1].lower (2000) must be less than variables[1].upper "
                "(2000)");
  problem_error(state, PROBLEM_HEAD "  - {name: link.width, lower: 0, upper: 0.05}\n" OBJECTIVE,
                "{P}:3:31: variables[1].lower: expected a number > 0 [m], got '0'");
  problem_error(
    state, PROBLEM_HEAD "  - {name: control.kp, lower: 2000, upper: 40000, scale: 0}\n" OBJECTIVE,
    "{P}:3:58: variables[1].scale: expected a number > 0 [N/m], got '0'");
}

static void test_err_initial(void **state)
{
  problem_error(state,
                PROBLEM_HEAD
                "  - {name: control.kp, lower: 2000, upper: 40000, initial: 50000}\n" OBJECTIVE,
                "{P}:3:60: variables[1].initial (50000) must lie within the bounds of "
                "control.kp, [2000, 40000]");
  problem_error(state,
                PROBLEM_HEAD "  - {name: control.kp, lower: 20000, upper: 40000}\n" OBJECTIVE,
                "{P}:3:5: variables[1]: the initial value of control.kp from the system "
                "config '{C}/paper.yaml' (10000) must lie within the bounds [20000, 40000]; "
                "give variables[1].initial");
}

static void test_err_duplicate_variable(void **state)
{
  problem_error(
    state, PROBLEM_HEAD VAR_KP "  - {name: control.kd, lower: 50, upper: 2000}\n" VAR_KP OBJECTIVE,
    "{P}:5:12: variables[3].name: duplicate variable control.kp (first at line "
    "3, column 12)");
}

static void test_err_eq34(void **state)
{
  const char *sets[] = {"model.modes=1"};
  problem_error(state, PROBLEM "constraints:\n  eq34_modes: [1, 9]\n",
                "{P}:7:19: constraints.eq34_modes (item 2): expected an integer from 1 to "
                "8, got '9'");
  problem_error(state, PROBLEM "constraints:\n  eq34_modes: [2, 2]\n",
                "{P}:7:19: constraints.eq34_modes (item 2): duplicate mode 2 (first at line "
                "7, column 16)");
  expect_error(state, STUDY, PROBLEM "constraints:\n  eq34_modes: [1, 2]\n", sets, 1,
               "{P}:7:19: constraints.eq34_modes (item 2): mode 2 exceeds model.modes (1) "
               "of the system config '{C}/paper.yaml'");
}

static void test_err_limits(void **state)
{
  problem_error(state, PROBLEM "constraints:\n  stress: {yield: 0, safety_factor: 2}\n",
                "{P}:7:19: constraints.stress.yield: expected a number > 0 [Pa], got '0'");
  problem_error(state, PROBLEM "constraints:\n  stress: {}\n",
                "{P}:7:11: constraints.stress.safety_factor: missing required value (a "
                "number > 0)");
  problem_error(state, PROBLEM "constraints:\n  stress: {yield: 276e6, safety_factor: -2}\n",
                "{P}:7:41: constraints.stress.safety_factor: expected a number > 0, got "
                "'-2'");
  problem_error(state, PROBLEM "constraints:\n  stability_margin: 1\n",
                "{P}:7:21: constraints.stability_margin: expected a number >= 0 and < 1, "
                "got '1'");
  problem_error(state, PROBLEM "constraints:\n  voltage_max: 0\n",
                "{P}:7:16: constraints.voltage_max: expected a number > 0 [V], got '0'");
  problem_error(state, PROBLEM "constraints:\n  patch_length: {min: 0.08, max: 0.02}\n",
                "{P}:7:34: constraints.patch_length.min (0.08) must not exceed "
                "constraints.patch_length.max (0.02)");
}

/* Checks against the system config. */
static void test_err_system_checks(void **state)
{
  const char *off[] = {"pzt.enabled=false"};
  expect_error(state, STUDY,
               PROBLEM_HEAD "  - {name: pzt.a1, lower: 0.005, upper: 0.1}\n" OBJECTIVE, off, 1,
               "{P}:3:12: variables[1].name: pzt.a1 needs pzt.enabled: true in the system "
               "config '{C}/paper.yaml'");
  expect_error(state, STUDY, PROBLEM "constraints:\n  patch_length: {min: 0.02, max: 0.08}\n", off,
               1,
               "{P}:7:17: constraints.patch_length: the patch length needs pzt.enabled: "
               "true in the system config '{C}/paper.yaml'");
  expect_error(state, STUDY, PROBLEM "constraints:\n  voltage_max: 100\n", off, 1,
               "{P}:7:16: constraints.voltage_max: a voltage limit needs pzt.enabled: true "
               "in the system config '{C}/paper.yaml'");
  problem_error(state, PROBLEM_HEAD "  - {name: pzt.a2, lower: 0.11, upper: 0.25}\n" OBJECTIVE,
                "{P}:3:40: variables[1].upper (0.25) must not exceed "
                "manipulator.link_length (0.2) of the system config '{C}/paper.yaml': "
                "patch outside the link");
  problem_error(state,
                PROBLEM_HEAD "  - {name: pzt.a1, lower: 0.005, upper: 0.15}\n"
                             "  - {name: pzt.a2, lower: 0.02, upper: 0.195}\n" OBJECTIVE,
                "{P}:4:5: variables[2]: pzt.a1 (at most 0.15) and pzt.a2 (at least 0.02) "
                "may cross: add constraints.patch_length to keep pzt.a1 < pzt.a2");
  problem_error(state, PROBLEM "constraints:\n  patch_length: {min: 0.06, max: 0.08}\n",
                "{P}:7:17: constraints.patch_length: neither pzt.a1 nor pzt.a2 is a "
                "variable, and the patch length of the system config '{C}/paper.yaml' "
                "(0.05) is outside [0.06, 0.08]");
}

static void test_err_bad_set(void **state)
{
  set_error(state, "study.foo=1",
            "--set 'study.foo=1': study.foo: unknown key (the keys of study are: name, "
            "system, problem, aggregate, ks_rho, start)");
  set_error(state, "optimizer.max_evals=0",
            "--set 'optimizer.max_evals=0': optimizer.max_evals: expected an integer >= 1, "
            "got '0'");
  set_error(state, "problem.stability_margin=0.01",
            "--set 'problem.stability_margin=0.01': problem.stability_margin: expected name, "
            "description, constraints.KEY[.FIELD], variables.NAME.FIELD or "
            "objective.METRIC.FIELD");
  set_error(state, "problem.variables.control.kx.upper=1",
            "--set 'problem.variables.control.kx.upper=1': problem.variables.control.kx.upper: "
            "the problem has no variable 'control.kx' (its variables: control.kp)");
  set_error(state, "problem.constraints.voltage_max=lots",
            "--set 'problem.constraints.voltage_max=lots': constraints.voltage_max: expected a "
            "number > 0 [V], got 'lots'");
  set_error(state, "contrl.kp=1",
            "--set 'contrl.kp=1': unknown section 'contrl' (known: study, optimizer, problem, "
            "manipulator, link, model, control, pzt, trajectory, simulation, metrics)");
  set_error(state, "kp=1", "--set 'kp=1': expected section.key=value");
  set_error(state, "study.problem=nope.yaml",
            "--set 'study.problem=nope.yaml': study.problem: cannot read '{T}/nope.yaml': "
            "No such file or directory");
}

/* ---- main -------------------------------------------------------------- */

int main(int argc, char **argv)
{
  fixture fx;
  char cwd[1024], path[2200];
  int rc;
  if (argc != 2 || !getcwd(cwd, sizeof cwd)) {
    fprintf(stderr, "usage: %s SOURCE_ROOT\n", argv[0]);
    return 2;
  }
  if (argv[1][0] == '/')
    snprintf(fx.root, sizeof fx.root, "%s", argv[1]);
  else
    snprintf(fx.root, sizeof fx.root, "%s/%s", cwd, argv[1]);
  snprintf(fx.tmp, sizeof fx.tmp, "/tmp/fpm_study_XXXXXX");
  if (!mkdtemp(fx.tmp)) {
    perror("mkdtemp");
    return 2;
  }
  {
    const struct CMUnitTest tests[] = {
      cmocka_unit_test_prestate(test_codesign, &fx),
      cmocka_unit_test_prestate(test_pzt_placement, &fx),
      cmocka_unit_test_prestate(test_gains, &fx),
      cmocka_unit_test_prestate(test_cross_section, &fx),
      cmocka_unit_test_prestate(test_sets, &fx),
      cmocka_unit_test_prestate(test_problem_sets, &fx),
      cmocka_unit_test_prestate(test_source_text, &fx),
      cmocka_unit_test_prestate(test_defaults, &fx),
      cmocka_unit_test_prestate(test_stress_default_yield, &fx),
      cmocka_unit_test_prestate(test_err_study_unknown_key, &fx),
      cmocka_unit_test_prestate(test_err_scenarios, &fx),
      cmocka_unit_test_prestate(test_err_aggregate_and_start, &fx),
      cmocka_unit_test_prestate(test_err_scatter, &fx),
      cmocka_unit_test_prestate(test_err_optimizer_unknown_key, &fx),
      cmocka_unit_test_prestate(test_err_unknown_section, &fx),
      cmocka_unit_test_prestate(test_err_study_shape, &fx),
      cmocka_unit_test_prestate(test_err_wrong_type, &fx),
      cmocka_unit_test_prestate(test_err_lax_number, &fx),
      cmocka_unit_test_prestate(test_err_missing, &fx),
      cmocka_unit_test_prestate(test_err_files, &fx),
      cmocka_unit_test_prestate(test_err_system, &fx),
      cmocka_unit_test_prestate(test_err_problem_unknown_keys, &fx),
      cmocka_unit_test_prestate(test_err_unknown_design, &fx),
      cmocka_unit_test_prestate(test_err_sampled_system, &fx),
      cmocka_unit_test_prestate(test_err_servo_lower_bound, &fx),
      cmocka_unit_test_prestate(test_err_unknown_metric, &fx),
      cmocka_unit_test_prestate(test_err_unknown_algorithm, &fx),
      cmocka_unit_test_prestate(test_err_bounds, &fx),
      cmocka_unit_test_prestate(test_err_initial, &fx),
      cmocka_unit_test_prestate(test_err_duplicate_variable, &fx),
      cmocka_unit_test_prestate(test_err_eq34, &fx),
      cmocka_unit_test_prestate(test_err_limits, &fx),
      cmocka_unit_test_prestate(test_err_system_checks, &fx),
      cmocka_unit_test_prestate(test_err_bad_set, &fx),
    };
    rc = cmocka_run_group_tests(tests, NULL, NULL);
  }
  snprintf(path, sizeof path, "%s/s.yaml", fx.tmp);
  unlink(path);
  snprintf(path, sizeof path, "%s/p.yaml", fx.tmp);
  unlink(path);
  snprintf(path, sizeof path, "%s/q.yaml", fx.tmp);
  unlink(path);
  snprintf(path, sizeof path, "%s/sub", fx.tmp);
  rmdir(path);
  rmdir(fx.tmp);
  return rc;
}
