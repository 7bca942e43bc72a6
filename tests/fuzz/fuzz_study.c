/* fuzz_study.c — libFuzzer target for the study and problem loaders
 * (fpm_study_load, flexpm/study.h), which read files only.
 *
 * The input is the study file's text, optionally followed by a NUL byte and
 * a problem file's text, optionally followed by another NUL and `--set`
 * overrides, one a line (routed by the loader to the study, the optimizer
 * or the system config).  The study text is written to fuzz_study.yaml and
 * the problem text (when present) to fuzz_problem.yaml in the work
 * directory W of fuzz_common.h (by absolute path), next to links to every shipped config and
 * below a link to problems/; so a seed may name `system: tip_patch.yaml`,
 * `problem: ../problems/gains.yaml` or `problem: fuzz_problem.yaml`.
 * A study that loads is checked (its accessors, its system config's round
 * trip); one that does not must give a bad-input status with a message.
 *
 * Sweep files (fpm_sweep_load) are not fuzzed here: loading one validates
 * the config of every point, up to 100000 of them, so a legitimate input
 * costs seconds and would read as a timeout.
 */
#include "fuzz_common.h"

#include "flexpm/study.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fpm_fuzz_setup();
  return 0;
}

/* W/NAME as an absolute path (valid until the next call): the process
 * stays in libFuzzer's directory. */
static const char *in_work(const char *name)
{
  static char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/%s", fpm_fuzz_work, name);
  return path;
}

static void write_file(const char *name, const uint8_t *data, size_t size)
{
  FILE *f = fopen(in_work(name), "wb");
  FPM_FUZZ_CHECK(f != NULL, "cannot write %s in %s", name, fpm_fuzz_work);
  FPM_FUZZ_CHECK(fwrite(data, 1, size, f) == size && fclose(f) == 0, "cannot write %s", name);
}

#define FPM_FUZZ_MAX_SETS 16

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const uint8_t *nul, *prob = NULL, *end = data + size;
  char *sets_text = NULL, *sets[FPM_FUZZ_MAX_SETS], *p;
  int nsets = 0;
  fpm_study *s = NULL;
  fpm_error err;
  fpm_status st;
  if (size > FPM_FUZZ_MAX_INPUT) return 0;
  nul = memchr(data, '\0', size);
  write_file("fuzz_study.yaml", data, nul ? (size_t)(nul - data) : size);
  if (nul) {
    prob = nul + 1;
    nul = memchr(prob, '\0', (size_t)(end - prob));
    write_file("fuzz_problem.yaml", prob, (size_t)((nul ? nul : end) - prob));
  } else {
    unlink(in_work("fuzz_problem.yaml")); /* a study naming it then finds no file */
  }
  if (prob && nul) {
    /* The rest, cut at newlines (a further NUL ends the text). */
    size_t n = (size_t)(end - nul - 1);
    if (!(sets_text = malloc(n + 1))) return 0;
    memcpy(sets_text, nul + 1, n);
    sets_text[n] = '\0';
    if (n && sets_text[n - 1] == '\n') sets_text[n - 1] = '\0'; /* a last line's newline */
    for (p = sets_text; nsets < FPM_FUZZ_MAX_SETS;) {
      char *nl = strchr(p, '\n');
      sets[nsets++] = p;
      if (!nl) break;
      *nl = '\0';
      p = nl + 1;
    }
  }
  memset(&err, 0x5a, sizeof err);
  st = fpm_study_load(in_work("fuzz_study.yaml"), (const char *const *)sets, nsets, &s, &err);
  if (st == FPM_OK) {
    const fpm_problem_def *p;
    FPM_FUZZ_CHECK(s != NULL, "FPM_OK without a study");
    p = fpm_study_problem(s);
    FPM_FUZZ_CHECK(fpm_study_name(s) && fpm_study_source_text(s) && fpm_study_system(s),
                   "a loaded study lacks its name, source or system");
    FPM_FUZZ_CHECK(p->nvars >= 1 && p->nvars <= FPM_OPT_MAX_VARS && p->nterms >= 1 &&
                     p->nterms <= FPM_MAX_TERMS,
                   "problem sizes out of range: %d vars, %d terms", p->nvars, p->nterms);
    fpm_fuzz_check_config(fpm_study_system(s));
    fpm_study_free(s);
  } else {
    fpm_fuzz_check_error(st, s, &err, (const char *)data, size);
  }
  free(sets_text);
  return 0;
}
