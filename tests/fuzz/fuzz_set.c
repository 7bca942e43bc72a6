/* fuzz_set.c — libFuzzer target for `--set section.key=value` overrides:
 * the input is split at newlines into up to FPM_FUZZ_MAX_SETS override
 * strings, applied in order on top of the text of configs/paper.yaml via
 * the sets argument of fpm_config_load_string (what `flexpm simulate
 * configs/paper.yaml --set ... --set ...` does).  The result is a validated
 * config, checked like in fuzz_config.c (it reloads from its printed form
 * to the same parameters), or an error with a message.
 *
 * Newline separates the overrides because a shell argument rarely holds
 * one, and it keeps the corpus files readable (one override a line); a
 * value can still be any one-line YAML, flow collections included.
 */
#include "fuzz_common.h"

#define FPM_FUZZ_MAX_SETS 16

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char *paper; /* configs/paper.yaml, read once */

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fpm_fuzz_setup();
  paper = fpm_fuzz_slurp("configs/paper.yaml");
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *buf, *sets[FPM_FUZZ_MAX_SETS];
  int n = 0;
  size_t i, start = 0;
  fpm_config *c = NULL;
  fpm_error err;
  fpm_status st;
  if (size > FPM_FUZZ_MAX_INPUT) return 0;
  if (!(buf = malloc(size + 1))) return 0;
  memcpy(buf, data, size);
  buf[size] = '\0';
  /* Cut at each newline; a final newline does not start an empty
   * override, but an empty line in the middle is one (`--set ''`). */
  for (i = 0; i <= size && n < FPM_FUZZ_MAX_SETS; i++) {
    if (i == size && start == size && n > 0) break;
    if (i == size || buf[i] == '\n') {
      buf[i] = '\0';
      sets[n++] = buf + start;
      start = i + 1;
    }
  }
  memset(&err, 0x5a, sizeof err);
  fpm_fuzz_enter();
  st = fpm_config_load_string(paper, "paper.yaml", (const char *const *)sets, n, &c, &err);
  fpm_fuzz_leave();
  if (st == FPM_OK) {
    FPM_FUZZ_CHECK(c != NULL, "FPM_OK without a config");
    fpm_fuzz_check_config(c);
    fpm_config_free(c);
  } else {
    fpm_fuzz_check_error(st, c, &err, (const char *)data, size);
  }
  free(buf);
  return 0;
}
