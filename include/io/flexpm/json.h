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

#endif
