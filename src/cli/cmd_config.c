/* cmd_config.c — `flexpm config`: print the resolved config (every key,
 * after bases and --set), which flexpm accepts back as a config file. */
#include <stdio.h>

#include "cli.h"

static const char usage[] = "flexpm config CONFIG [--set section.key=value ...]";

static const char help[] =
  "Validate CONFIG (with its base files and --set overrides) and print the\n"
  "complete resolved configuration, every key with its unit, as YAML on\n"
  "stdout.  The output is itself a valid config that reproduces the same\n"
  "parameters bit for bit.\n";

int fpm_cmd_config(int argc, char **argv)
{
  fpm_cli_args a;
  fpm_config *cfg = NULL;
  const fpm_cli_command c = {"config", usage, help, 0};
  int rc = fpm_cli_begin(&c, argc, argv, &a, &cfg);
  if (rc >= 0) return rc;
  rc = fpm_config_write_yaml(fpm_config_params(cfg), stdout) == 0 && fflush(stdout) == 0 ? 0 : 1;
  if (rc) fprintf(stderr, "flexpm config: error: cannot write to stdout\n");
  fpm_config_free(cfg);
  return rc;
}
