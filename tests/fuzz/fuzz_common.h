/* fuzz_common.h — shared set-up and checks of the libFuzzer targets in
 * tests/fuzz/ (fuzz_config.c, fuzz_set.c, fuzz_study.c).
 *
 * The loaders resolve `base:`, `system:` and `problem:` paths relative to
 * the including file, or to the current directory for a config given as a
 * string.  So that the fuzzer can reach those code paths with the seeds as
 * they are (`base: paper.yaml`, `base: ../../configs/paper.yaml`,
 * `problem: ../problems/gains.yaml`) without ever writing into the source
 * tree, each target works in a private scratch tree made at start-up:
 *
 *     T/configs  -> SRC/configs           (for ../../configs/X of bad_inputs)
 *     T/w/problems -> SRC/problems        (for ../problems/X of the studies)
 *     T/w/x/NAME.yaml -> SRC/configs/NAME.yaml, one link per shipped config
 *     T/w/x = the work directory W         (fuzz_study writes its files here)
 *
 * A config string's bases are found from the current directory, so the
 * config and --set targets enter W just for the loader call
 * (fpm_fuzz_enter/fpm_fuzz_leave) and libFuzzer keeps the caller's: its
 * relative corpus, input and artifact paths stay valid.  fuzz_study names
 * its files by absolute path and never changes directory.
 *
 * SRC is the source root: $FPM_FUZZ_SRC, or FPM_FUZZ_SRC_DEFAULT baked in by
 * run.sh.  T is removed at exit.
 *
 * Everything here only ever aborts on a broken invariant of the library
 * (a status without a message, a config that does not reload), never on a
 * rejected input: rejecting bad input is the loaders' job.
 */
#ifndef FPM_FUZZ_COMMON_H
#define FPM_FUZZ_COMMON_H

/* mkdtemp, symlink, realpath, PATH_MAX: POSIX and XSI,
 * beyond what -std=c11 declares.  First in every target, before any
 * system header. */
#define _XOPEN_SOURCE 700

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "flexpm/config.h"
#include "flexpm/status.h"

#ifndef FPM_FUZZ_SRC_DEFAULT
#define FPM_FUZZ_SRC_DEFAULT "."
#endif

/* Far above any real config (a page), but small enough that one execution
 * stays in the millisecond range; libFuzzer's -max_len is set to this in
 * run.sh as well. */
#define FPM_FUZZ_MAX_INPUT 16384

static char fpm_fuzz_tree[PATH_MAX]; /* T */
static char fpm_fuzz_work[PATH_MAX]; /* W = T/w/x */
static char fpm_fuzz_src[PATH_MAX];  /* SRC, absolute */
static int fpm_fuzz_home = -1;       /* the directory libFuzzer was started in */
/* FPM_FUZZ_VERBOSE=1: print each input's outcome (to see what a replayed
 * input does, or that the seeds reach the success paths). */
static int fpm_fuzz_verbose;

/* A crash with a message is what libFuzzer reports; abort() keeps the
 * input as a crash-* artifact. */
#define FPM_FUZZ_CHECK(cond, ...)                                                                  \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      fprintf(stderr, "fuzz invariant broken (%s:%d): %s\n", __FILE__, __LINE__, #cond);           \
      fprintf(stderr, __VA_ARGS__);                                                                \
      fputc('\n', stderr);                                                                         \
      abort();                                                                                     \
    }                                                                                              \
  } while (0)

static inline void fpm_fuzz_rm_tree(void)
{
  /* Only our own scratch tree: symlinks and the files fuzz_study wrote;
   * rm -r does not follow the symlinks into the source tree. */
  char cmd[PATH_MAX + 32];
  if (!fpm_fuzz_tree[0]) return;
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", fpm_fuzz_tree);
  if (system(cmd) != 0) fprintf(stderr, "fuzz: could not remove %s\n", fpm_fuzz_tree);
}

static inline void fpm_fuzz_link(const char *target, const char *fmt, const char *arg)
{
  char path[PATH_MAX];
  snprintf(path, sizeof path, fmt, fpm_fuzz_tree, arg);
  if (symlink(target, path) != 0) {
    perror(path);
    exit(1);
  }
}

/* Make the scratch tree (see the header comment). */
static inline void fpm_fuzz_setup(void)
{
  const char *src = getenv("FPM_FUZZ_SRC");
  const char *tmp = getenv("TMPDIR");
  char path[PATH_MAX], target[PATH_MAX];
  DIR *d;
  struct dirent *e;
  fpm_fuzz_verbose = getenv("FPM_FUZZ_VERBOSE") && *getenv("FPM_FUZZ_VERBOSE") == '1';
  if (!src || !*src) src = FPM_FUZZ_SRC_DEFAULT;
  if (!realpath(src, fpm_fuzz_src)) {
    perror(src);
    exit(1);
  }
  snprintf(fpm_fuzz_tree, sizeof fpm_fuzz_tree, "%s/flexpm-fuzz.XXXXXX",
           tmp && *tmp ? tmp : "/tmp");
  if (!mkdtemp(fpm_fuzz_tree)) {
    perror("mkdtemp");
    exit(1);
  }
  atexit(fpm_fuzz_rm_tree);
  snprintf(target, sizeof target, "%s/configs", fpm_fuzz_src);
  fpm_fuzz_link(target, "%s/configs%s", "");
  snprintf(path, sizeof path, "%s/w", fpm_fuzz_tree);
  if (mkdir(path, 0700) != 0) {
    perror(path);
    exit(1);
  }
  snprintf(target, sizeof target, "%s/problems", fpm_fuzz_src);
  fpm_fuzz_link(target, "%s/w/problems%s", "");
  snprintf(path, sizeof path, "%s/w/x", fpm_fuzz_tree);
  if (mkdir(path, 0700) != 0) {
    perror(path);
    exit(1);
  }
  snprintf(target, sizeof target, "%s/configs", fpm_fuzz_src);
  if (!(d = opendir(target))) {
    perror(target);
    exit(1);
  }
  while ((e = readdir(d))) {
    size_t n = strlen(e->d_name);
    char one[PATH_MAX];
    if (n < 6 || strcmp(e->d_name + n - 5, ".yaml") != 0) continue;
    snprintf(one, sizeof one, "%s/configs/%s", fpm_fuzz_src, e->d_name);
    fpm_fuzz_link(one, "%s/w/x/%s", e->d_name);
  }
  closedir(d);
  snprintf(fpm_fuzz_work, sizeof fpm_fuzz_work, "%s", path);
  if ((fpm_fuzz_home = open(".", O_RDONLY | O_DIRECTORY)) < 0) {
    perror(".");
    exit(1);
  }
}

/* Around a loader call that resolves paths from the current directory. */
static inline void fpm_fuzz_enter(void)
{
  FPM_FUZZ_CHECK(chdir(fpm_fuzz_work) == 0, "cannot enter %s", fpm_fuzz_work);
}

static inline void fpm_fuzz_leave(void)
{
  FPM_FUZZ_CHECK(fchdir(fpm_fuzz_home) == 0, "cannot return to the start directory");
}

/* Read SRC/REL whole (for the fixed texts a target starts from). */
static inline char *fpm_fuzz_slurp(const char *rel)
{
  char path[PATH_MAX];
  FILE *f;
  char *buf;
  long n;
  snprintf(path, sizeof path, "%s/%s", fpm_fuzz_src, rel);
  if (!(f = fopen(path, "rb")) || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 ||
      fseek(f, 0, SEEK_SET) != 0 || !(buf = malloc((size_t)n + 1)) ||
      fread(buf, 1, (size_t)n, f) != (size_t)n) {
    perror(path);
    exit(1);
  }
  fclose(f);
  buf[n] = '\0';
  return buf;
}

/* Length of the valid UTF-8 sequence at S (N bytes left), 0 if invalid:
 * shortest forms only, no surrogates, at most U+10FFFF. */
static inline size_t fpm_fuzz_utf8_char(const unsigned char *s, size_t n)
{
  size_t len, i;
  unsigned long cp;
  if (s[0] < 0x80) return 1;
  if (s[0] >= 0xC2 && s[0] <= 0xDF)
    len = 2, cp = s[0] & 0x1F;
  else if (s[0] >= 0xE0 && s[0] <= 0xEF)
    len = 3, cp = s[0] & 0x0F;
  else if (s[0] >= 0xF0 && s[0] <= 0xF4)
    len = 4, cp = s[0] & 0x07;
  else
    return 0;
  if (n < len) return 0;
  for (i = 1; i < len; i++) {
    if ((s[i] & 0xC0) != 0x80) return 0;
    cp = cp << 6 | (s[i] & 0x3F);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
      (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return len;
}

static inline int fpm_fuzz_utf8_valid(const char *s, size_t n)
{
  size_t i = 0, k;
  while (i < n) {
    if (!(k = fpm_fuzz_utf8_char((const unsigned char *)s + i, n - i))) return 0;
    i += k;
  }
  return 1;
}

/* The contract of status.h and config.h for a failed load: *out is NULL,
 * the record holds the status and a non-empty, terminated message, and a
 * bad input is FPM_ERR_CONFIG (or NOMEM, which ASan's allocator does not
 * produce under -rss_limit_mb but is legal).  The message is one line
 * without control characters: the loaders escape every piece of input
 * they quote (fpm_yescape), so that a value cannot break the line or the
 * terminal.  And if the input was valid UTF-8 the message is too, since
 * the escaping shortens a long value only between characters.  INPUT is
 * the text (N bytes) the loader saw. */
static inline void fpm_fuzz_check_error(fpm_status st, const void *out, const fpm_error *err,
                                        const char *input, size_t n)
{
  size_t i, len;
  if (fpm_fuzz_verbose)
    fprintf(stderr, "fuzz: status %d: %.*s\n", (int)st, (int)sizeof err->msg, err->msg);
  FPM_FUZZ_CHECK(out == NULL, "status %d but a result was returned", (int)st);
  FPM_FUZZ_CHECK(err->status == st, "err.status %d, returned %d", (int)err->status, (int)st);
  FPM_FUZZ_CHECK(memchr(err->msg, '\0', sizeof err->msg) != NULL, "message not terminated");
  FPM_FUZZ_CHECK(err->msg[0] != '\0', "status %d without a message", (int)st);
  FPM_FUZZ_CHECK(st == FPM_ERR_CONFIG || st == FPM_ERR_NOMEM, "bad input gave status %d (%s): %s",
                 (int)st, fpm_strerror(st), err->msg);
  len = strlen(err->msg);
  for (i = 0; i < len; i++) {
    unsigned char c = (unsigned char)err->msg[i];
    FPM_FUZZ_CHECK(c >= 0x20 && c != 0x7f, "control character 0x%02X at %zu of the message: %s", c,
                   i, err->msg);
  }
  FPM_FUZZ_CHECK(!fpm_fuzz_utf8_valid(input, n) || fpm_fuzz_utf8_valid(err->msg, len),
                 "valid UTF-8 input, invalid UTF-8 message: %s", err->msg);
}

/* The resolved config, printed by fpm_config_yaml_text (that is,
 * fpm_config_write_yaml, what `flexpm config`, summary.json and the
 * reports show), reloads to the same parameters bit for bit (config.h;
 * docs/commands.md, "config").  The loader zeroes fpm_params before storing
 * into it, so memcmp also sees the padding and the tail of the material
 * label as zeros on both sides. */
static inline void fpm_fuzz_check_round_trip(const fpm_config *c)
{
  char *text = fpm_config_yaml_text(fpm_config_params(c));
  fpm_config *back = NULL;
  fpm_error err;
  fpm_status st;
  FPM_FUZZ_CHECK(text != NULL, "fpm_config_yaml_text failed on a loaded config");
  st = fpm_config_load_string(text, "roundtrip.yaml", NULL, 0, &back, &err);
  FPM_FUZZ_CHECK(st == FPM_OK, "the written config does not reload: %s\n%s", err.msg, text);
  FPM_FUZZ_CHECK(memcmp(fpm_config_params(c), fpm_config_params(back), sizeof(fpm_params)) == 0,
                 "the written config reloads to different parameters:\n%s", text);
  fpm_config_free(back);
  free(text);
}

/* The accessors of a loaded config answer. */
static inline void fpm_fuzz_check_config(const fpm_config *c)
{
  if (fpm_fuzz_verbose) fprintf(stderr, "fuzz: loaded config '%s'\n", fpm_config_name(c));
  FPM_FUZZ_CHECK(fpm_config_name(c) != NULL, "no name");
  FPM_FUZZ_CHECK(fpm_config_source_text(c) != NULL, "no source text");
  fpm_fuzz_check_round_trip(c);
}

#endif
