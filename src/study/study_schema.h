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
fpm_status fpm_problem_parse(const fpm_sctx *c, const fpm_ynode *root, const fpm_params *sys,
                             const char *sys_path, fpm_problem_def *d);

/* Apply SET ("problem.PATH=VALUE", named LABEL in messages) to the
 * problem file's tree ROOT before it is parsed: VALUE is parsed into DOCS
 * and grafted at PATH (problem_set.c has the paths). */
fpm_status fpm_problem_set(const fpm_sctx *c, fpm_yarena *docs, fpm_ynode *root, const char *set,
                           const char *label);

#endif
