/* flexpm/json.h — printing result JSON with every number exact. */
#ifndef FLEXPM_JSON_H
#define FLEXPM_JSON_H

#include <cjson/cJSON.h>

/* Print ROOT (indented when FORMATTED) with each number written in the
 * fewest digits that read back to the same double: cJSON's own printer
 * accepts 15 digits when they come within an ulp, which would move a
 * design read back from optimum.json by that ulp.  Non-finite numbers are
 * null.  ROOT's number items become raw items; the caller frees the text
 * (cJSON_free) and ROOT as before. */
char *fpm_json_print(cJSON *root, int formatted);

/* Add integer V to OBJ as NAME, written as the integer it is (a double
 * would turn 2^63 - 1 into 9.223372036854776e+18).  NULL when out of
 * memory. */
cJSON *fpm_json_add_int(cJSON *obj, const char *name, long long v);

#endif
