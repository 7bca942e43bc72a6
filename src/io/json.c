/* json.c — exact numbers in the JSON that flexpm writes (json.h). */
#include "flexpm/json.h"

#include "flexpm/numbers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* X in its shortest round-trip form; JSON has no non-finite numbers. */
static void exact_text(double x, char *buf, size_t size)
{
  if (isfinite(x))
    fpm_num_text(x, buf, size);
  else
    snprintf(buf, size, "null");
}

/* Turn every number under ITEM into a raw item holding its exact text;
 * returns 0 when out of memory. */
static int make_exact(cJSON *item)
{
  for (; item; item = item->next) {
    if (cJSON_IsNumber(item)) {
      char buf[FPM_NUM_LEN];
      exact_text(item->valuedouble, buf, sizeof buf);
      char *text = cJSON_malloc(strlen(buf) + 1);
      if (!text) return 0;
      strcpy(text, buf);
      item->type = cJSON_Raw;
      item->valuestring = text;
    } else if (item->child && !make_exact(item->child)) {
      return 0;
    }
  }
  return 1;
}

char *fpm_json_print(cJSON *root, int formatted)
{
  if (!root || !make_exact(root->child)) return NULL;
  return formatted ? cJSON_Print(root) : cJSON_PrintUnformatted(root);
}

cJSON *fpm_json_add_int(cJSON *obj, const char *name, long long v)
{
  char text[24];
  snprintf(text, sizeof text, "%lld", v);
  return cJSON_AddRawToObject(obj, name, text);
}
