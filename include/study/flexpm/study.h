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
  double scale;        /* typical magnitude (> 0); 0 = automatic */
} fpm_study_var;

#define FPM_MAX_TERMS 8

typedef struct {
  int metric;          /* fpm_metric_id */
  double weight;       /* > 0 */
  double scale;        /* > 0: the term is weight · metric / scale */
} fpm_objective_term;

typedef struct {
  char name[64];
  char description[512];
  int nvars;
  fpm_study_var var[FPM_OPT_MAX_VARS];
  int nterms;          /* objective = Σ terms (minimized) */
  fpm_objective_term term[FPM_MAX_TERMS];
  /* Constraints, each optional (has_* = 0: absent). */
  int neq34;                      /* Eq. (34) margin ≥ 0 for these modes (1-based) */
  int eq34_modes[FPM_MAX_MODES];
  int has_patch_length;           /* patch_min ≤ a2 − a1 ≤ patch_max */
  double patch_min, patch_max;
  int has_voltage;                /* peak PZT voltage (KS) ≤ voltage_max [V] */
  double voltage_max;
  int has_force;                  /* peak actuator force (KS) ≤ force_max [N] */
  double force_max;
  int has_stress;                 /* peak bending stress (KS) ≤ yield / safety [Pa] */
  double yield_strength, stress_safety;
  int stress_yield_from_system;   /* 1: no `yield` given; yield_strength is the
                                     system's link.yield_strength */
  int has_buckling;               /* peak axial compression ≤ π²EI/l² / safety */
  double buckling_safety;
  int has_mass;                   /* moving mass ≤ mass_max [kg] */
  double mass_max;
  int has_stability;              /* every closed-loop damping ratio ≥ damping_min */
  double damping_min;
} fpm_problem_def;

typedef struct fpm_study fpm_study;

/* Load a study file; sets ("section.key=value") whose section is "study",
 * "optimizer" or "problem" apply to the study, all others to its system
 * config.  Paths in the study file are relative to the study file. */
fpm_status fpm_study_load(const char *path, const char *const *sets, int nsets,
                          fpm_study **out, fpm_error *err);
void fpm_study_free(fpm_study *s);

const char *fpm_study_name(const fpm_study *s);          /* study.name, or the file's base name */
const fpm_config *fpm_study_system(const fpm_study *s);  /* the system config, with its --set */
const fpm_problem_def *fpm_study_problem(const fpm_study *s);
const fpm_opt_settings *fpm_study_optimizer(const fpm_study *s);
/* Every text that made the study (study, problem and system files, --set). */
const char *fpm_study_source_text(const fpm_study *s);

#ifdef __cplusplus
}
#endif
#endif
