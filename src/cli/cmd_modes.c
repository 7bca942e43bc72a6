/* cmd_modes.c — `flexpm modes`: frequencies and damping at the home pose. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>

#include "flexpm/json.h"
#include "cli.h"
#include "flexpm/sim.h"

static const char usage[] = "flexpm modes CONFIG [--set section.key=value ...]";

static const char help[] =
  "Linearize the model about the home pose and print, as JSON on stdout, the\n"
  "natural frequencies [Hz] and damping ratios of\n"
  "  locked       the sliders locked, inputs off (the chains' own modes)\n"
  "  closed_loop  with the configured PD servo and PZT feedback (and the\n"
  "               controller states of the servo as built, docs/servo.md §5; a\n"
  "               sampled controller as its continuous model, delay T + 1/(2 f_s))\n"
  "sorted by frequency; overdamped (real) poles go to real_poles_per_s.\n"
  "A closed loop with a negative damping ratio is unstable: it is flagged in\n"
  "the JSON (\"closed_loop_stable\": false) and with a warning on stderr.\n";

static cJSON *modes_json(const fpm_modes *md)
{
  cJSON *o = cJSON_CreateObject(), *list = cJSON_AddArrayToObject(o, "modes");
  for (int k = 0; k < md->nmodes; k++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "freq_hz", md->freq_hz[k]);
    cJSON_AddNumberToObject(e, "damping_ratio", md->damping_ratio[k]);
    cJSON_AddItemToArray(list, e);
  }
  cJSON *rp = cJSON_AddArrayToObject(o, "real_poles_per_s");
  for (int k = 0; k < md->nreal; k++)
    cJSON_AddItemToArray(rp, cJSON_CreateNumber(md->real_poles[k]));
  return o;
}

static void warn_unstable(const fpm_modes *md)
{
  fprintf(stderr, "flexpm modes: WARNING: the closed loop is UNSTABLE at the home pose:\n");
  for (int k = 0; k < md->nmodes; k++)
    if (md->damping_ratio[k] < 0.0)
      fprintf(stderr, "  mode at %.6g Hz has damping ratio %.4g (grows as exp(%.4g t))\n",
              md->freq_hz[k], md->damping_ratio[k],
              -md->damping_ratio[k] * 2.0 * 3.141592653589793 * md->freq_hz[k]);
  for (int k = 0; k < md->nreal; k++)
    if (md->real_poles[k] > 0.0) fprintf(stderr, "  real pole at +%.6g 1/s\n", md->real_poles[k]);
}

int fpm_cmd_modes(int argc, char **argv)
{
  fpm_cli_args a;
  fpm_config *cfg = NULL;
  const fpm_cli_command c = {"modes", usage, help, 0};
  int rc = fpm_cli_begin(&c, argc, argv, &a, &cfg);
  if (rc >= 0) return rc;
  fpm_error err;
  fpm_error_clear(&err);
  fpm_model *m = NULL;
  fpm_modes locked, closed;
  fpm_status st = fpm_model_create(fpm_config_params(cfg), &m, &err);
  if (st == FPM_OK) st = fpm_linearize_modes(m, &locked, &closed, &err);
  if (st == FPM_OK) {
    cJSON *j = cJSON_CreateObject();
    cJSON *l = modes_json(&locked), *c = modes_json(&closed);
    cJSON_AddStringToObject(j, "config_name", fpm_config_name(cfg));
    cJSON_AddItemToObject(j, "locked", cJSON_DetachItemFromObject(l, "modes"));
    cJSON_AddItemToObject(j, "locked_real_poles_per_s",
                          cJSON_DetachItemFromObject(l, "real_poles_per_s"));
    cJSON_AddItemToObject(j, "closed_loop", cJSON_DetachItemFromObject(c, "modes"));
    cJSON_AddItemToObject(j, "real_poles_per_s", cJSON_DetachItemFromObject(c, "real_poles_per_s"));
    cJSON_AddBoolToObject(j, "closed_loop_stable", closed.stable);
    cJSON_Delete(l);
    cJSON_Delete(c);
    char *text = fpm_json_print(j, 1);
    cJSON_Delete(j);
    if (text) {
      puts(text);
      free(text);
    }
    if (!closed.stable) warn_unstable(&closed);
    rc = text ? 0 : 1;
  } else {
    rc = fpm_cli_fail("modes", st, &err);
  }
  fpm_model_free(m);
  fpm_config_free(cfg);
  return rc;
}
