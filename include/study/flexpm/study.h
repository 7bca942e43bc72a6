/* flexpm/study.h — optimization studies: a study file names the system
 * config, the problem (a YAML file in problems/: design variables, objective,
 * constraints) and the optimizer settings.  Loading validates all three
 * with the same strictness as configs (file:line:column, key, value, what
 * was expected).
 */
#ifndef FLEXPM_STUDY_H
#define FLEXPM_STUDY_H

#include "flexpm/config.h"
#include "flexpm/opt.h"
#include "flexpm/metrics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int design;          /* fpm_design_id */
  double lower, upper; /* bounds */
  int has_initial;     /* 0: start from the system config's value */
  double initial;
  double scale; /* typical magnitude (> 0); 0 = automatic */
} fpm_study_var;

#define FPM_MAX_TERMS 8

typedef struct {
  int metric;    /* fpm_metric_id */
  double weight; /* > 0 */
  double scale;  /* > 0: the term is weight · metric / scale */
} fpm_objective_term;

typedef struct {
  char name[64];
  char description[512];
  int nvars;
  fpm_study_var var[FPM_OPT_MAX_VARS];
  int nterms; /* objective = Σ terms (minimized) */
  fpm_objective_term term[FPM_MAX_TERMS];
  /* Constraints, each optional (has_* = 0: absent). */
  int neq34; /* Eq. (34) margin ≥ 0 for these modes (1-based) */
  int eq34_modes[FPM_MAX_MODES];
  int has_patch_length; /* patch_min ≤ a2 − a1 ≤ patch_max */
  double patch_min, patch_max;
  int has_voltage; /* peak PZT voltage (KS) ≤ voltage_max [V] */
  double voltage_max;
  int has_force; /* peak actuator force (KS) ≤ force_max [N] */
  double force_max;
  int has_stress; /* peak bending stress (KS) ≤ yield / safety [Pa] */
  double yield_strength, stress_safety;
  int stress_yield_from_system; /* 1: no `yield` given; yield_strength is the
                                     system's link.yield_strength */
  int has_buckling;             /* peak axial compression ≤ π²EI/l² / safety */
  double buckling_safety;
  int has_mass; /* moving mass ≤ mass_max [kg] */
  double mass_max;
  int has_stability; /* every closed-loop damping ratio ≥ damping_min */
  double damping_min;
} fpm_problem_def;

/* ---- cases: scenarios and a scatter (robust studies) --------------------
 *
 * A study may list `scenarios:` (named sets of --set overrides of the
 * system: a move direction, a start point, a payload) and a `scatter:` of
 * design parameters (uniform or truncated normal, on a Latin hypercube of
 * `samples` points from `seed`).  Its cases are every scenario (or the
 * system alone) with every sample (or none); the objective aggregates over
 * them (study.aggregate: worst or mean) and every constraint holds in every
 * case (docs/studies.md, "Robust studies").  A study with neither has one
 * case, the system, and is the nominal study it always was. */

#define FPM_MAX_CASES 64
#define FPM_MAX_SCATTER 8

typedef enum { FPM_AGG_WORST, FPM_AGG_MEAN } fpm_aggregate;

typedef struct {
  char name[64]; /* "x_plus", "x_plus/3" (sample 3), "sample_3" */
  int nsets;     /* the scenario's --set overrides of the system */
  char **sets;
  fpm_params params; /* the system with them and the scatter of the
                             parameters that are not design variables */
  /* The scatter of this case: parameter, sampled value (a factor of the
   * nominal value where relative), relative or not. */
  int nscatter;
  int scatter_design[FPM_MAX_SCATTER];
  double scatter_value[FPM_MAX_SCATTER];
  int scatter_relative[FPM_MAX_SCATTER];
  double factor[FPM_OPT_MAX_VARS]; /* per design variable: p_k = factor_k x_k */
  char *group;                     /* cases with the same group differ only in their
                             move and share the constraints that do not
                             depend on it (fpm_design_eval_con_static) */
} fpm_study_case;

typedef struct fpm_study fpm_study;

/* Load a study file; sets ("section.key=value") whose section is "study",
 * "optimizer" or "problem" apply to the study, all others to its system
 * config.  Paths in the study file are relative to the study file. */
fpm_status fpm_study_load(const char *path, const char *const *sets, int nsets, fpm_study **out,
                          fpm_error *err);
void fpm_study_free(fpm_study *s);

const char *fpm_study_name(const fpm_study *s);         /* study.name, or the file's base name */
const fpm_config *fpm_study_system(const fpm_study *s); /* the system config, with its --set */
const fpm_problem_def *fpm_study_problem(const fpm_study *s);
const fpm_opt_settings *fpm_study_optimizer(const fpm_study *s);
/* The cases (FPM_MAX_CASES at most); 0 for a nominal study, whose one
 * case is the system. */
int fpm_study_ncases(const fpm_study *s);
const fpm_study_case *fpm_study_case_at(const fpm_study *s, int k);
fpm_aggregate fpm_study_aggregate(const fpm_study *s);
const char *fpm_aggregate_name(fpm_aggregate a); /* "worst", "mean" */
/* The sharpness ρ of the worst-case aggregate, in 1/(objective units):
 * f = max_s f_s + ln Σ_s exp(ρ (f_s − max)) / ρ, within ln(S)/ρ of the worst. */
double fpm_study_ks_rho(const fpm_study *s);
/* Every text that made the study (study, problem and system files, --set). */
const char *fpm_study_source_text(const fpm_study *s);

#ifdef __cplusplus
}
#endif
#endif
