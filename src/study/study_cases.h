/* study_cases.h — internal to the study layer: the cases of a robust study
 * from the study file's scenarios: and scatter: sections (cases.c). */
#ifndef FLEXPM_STUDY_STUDY_CASES_H
#define FLEXPM_STUDY_STUDY_CASES_H

#include "flexpm/study.h"
#include "flexpm/yaml_read.h"

/* The cases of SCENARIOS and SCATTER (either may be NULL; both NULL: none)
 * on the system SYS_PATH with its overrides SYS_SETS, for problem PB:
 * *out holds *ncases of them (free with fpm_cases_free). */
fpm_status fpm_cases_load(const fpm_sctx *c, const fpm_ynode *scenarios, const fpm_ynode *scatter,
                          const char *sys_path, const char *const *sys_sets, int nsys,
                          const fpm_problem_def *pb, fpm_study_case **out, int *ncases);
void fpm_cases_free(fpm_study_case *cs, int n);

#endif
