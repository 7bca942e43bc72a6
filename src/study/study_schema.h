/* study_schema.h — internal to the study layer: the problem file
 * (variables, objective, constraints) checked against its system
 * (problem.c).  Messages have the config layer's form (flexpm/yaml_read.h).
 */
#ifndef FLEXPM_STUDY_STUDY_SCHEMA_H
#define FLEXPM_STUDY_STUDY_SCHEMA_H

#include "flexpm/study.h"
#include "flexpm/yaml_read.h"

/* The problem file whose root is ROOT, checked against the system
 * parameters SYS (loaded from SYS_PATH, named in messages). */
fpm_status fpm_problem_parse(const fpm_sctx *c, const fpm_ynode *root,
                             const fpm_params *sys, const char *sys_path,
                             fpm_problem_def *d);

#endif
