/* fuzz_config.c — libFuzzer target for the config loader: arbitrary bytes
 * as a config file's text → fpm_config_load_string → either a validated
 * config (whose fpm_config_yaml_text output must reload to the same
 * parameters) or an error status with a message.  Built and run by
 * tests/fuzz/run.sh; shared checks in fuzz_common.h.
 */
#include "fuzz_common.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fpm_fuzz_setup();
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *text;
  fpm_config *c = NULL;
  fpm_error err;
  fpm_status st;
  if (size > FPM_FUZZ_MAX_INPUT) return 0;
  /* The API takes a C string: an inner NUL ends the text, as it would for
   * a caller that read a file with one. */
  if (!(text = malloc(size + 1))) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  memset(&err, 0x5a, sizeof err); /* the loader must fill it, not rely on it */
  fpm_fuzz_enter();
  st = fpm_config_load_string(text, "fuzz.yaml", NULL, 0, &c, &err);
  fpm_fuzz_leave();
  if (st == FPM_OK) {
    FPM_FUZZ_CHECK(c != NULL, "FPM_OK without a config");
    fpm_fuzz_check_config(c);
    fpm_config_free(c);
  } else {
    fpm_fuzz_check_error(st, c, &err, text, strlen(text));
  }
  free(text);
  return 0;
}
