/* test_atomic.c — result files that appear whole or not at all
 * (src/io/atomic.c): the stream goes to a temporary file beside the
 * target, and only the commit renames it into place.
 *  - a group of two files, one of them over 1 MB (many buffers), is
 *    committed with the right bytes, mode 0644, and nothing else left;
 *  - while being written the target is untouched and only TARGET.tmp.*
 *    is new; an abort removes it and leaves the old target;
 *  - a file-size limit (EFBIG, as a full disk's ENOSPC) fails the commit
 *    with its own reason, and the group is left wholly old;
 *  - a target that is a directory fails at the open, naming it. */
#include <dirent.h>
#include <errno.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "flexpm/results.h"

static char dir[64];

static int setup(void **state)
{
  (void)state;
  strcpy(dir, "/tmp/fpm_test_atomic.XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  return system(cmd);
}

static char *path_of(const char *name)
{
  static char p[2][128];
  static int k;
  k ^= 1;
  snprintf(p[k], sizeof p[k], "%s/%s", dir, name);
  return p[k];
}

static void put(const char *name, const char *text)
{
  FILE *f = fopen(path_of(name), "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

/* The whole of file NAME (malloc'd), its length in *n. */
static char *slurp(const char *name, size_t *n)
{
  FILE *f = fopen(path_of(name), "rb");
  assert_non_null(f);
  char *b = malloc(4 << 20);
  *n = fread(b, 1, 4 << 20, f);
  fclose(f);
  b[*n] = '\0';
  return b;
}

/* The entries of dir, sorted by name, joined with spaces. */
static void listing(char *out, size_t size)
{
  struct dirent **e;
  int n = scandir(dir, &e, NULL, alphasort);
  assert_true(n >= 0);
  out[0] = '\0';
  for (int k = 0; k < n; k++) {
    if (e[k]->d_name[0] != '.') {
      strncat(out, e[k]->d_name, size - strlen(out) - 2);
      strcat(out, " ");
    }
    free(e[k]);
  }
  free(e);
}

static void test_group_commit(void **state)
{
  (void)state;
  put("a.csv", "old a\n");
  fpm_atomic_file *af[2];
  FILE *fa, *fb;
  fpm_error err;
  assert_int_equal(fpm_atomic_open_in(dir, "a.csv", &af[0], &fa, &err), FPM_OK);
  assert_int_equal(fpm_atomic_open_in(dir, "b.json", &af[1], &fb, &err), FPM_OK);
  for (int k = 0; k < 100000; k++)
    fprintf(fa, "%d,%d\n", k, 3 * k); /* 1.3 MB */
  fputs("{}\n", fb);
  size_t n;
  char *a = slurp("a.csv", &n), names[512];
  assert_string_equal(a, "old a\n"); /* untouched while written */
  free(a);
  listing(names, sizeof names);
  assert_non_null(strstr(names, "a.csv.tmp."));
  assert_non_null(strstr(names, "b.json.tmp."));
  assert_int_equal(fpm_atomic_commit_all(af, 2, &err), FPM_OK);
  listing(names, sizeof names);
  assert_string_equal(names, "a.csv b.json ");
  a = slurp("a.csv", &n);
  assert_true(n > 1000000);
  char *line = a;
  for (int k = 0; k < 100000; k++) {
    char want[32];
    int len = snprintf(want, sizeof want, "%d,%d\n", k, 3 * k);
    assert_memory_equal(line, want, (size_t)len);
    line += len;
  }
  assert_ptr_equal(line, a + n);
  free(a);
  struct stat sb;
  assert_int_equal(stat(path_of("b.json"), &sb), 0);
  assert_int_equal(sb.st_mode & 0777, 0644);
}

static void test_abort(void **state)
{
  (void)state;
  put("c.txt", "old c\n");
  fpm_atomic_file *af;
  FILE *f;
  fpm_error err;
  assert_int_equal(fpm_atomic_open_in(dir, "c.txt", &af, &f, &err), FPM_OK);
  for (int k = 0; k < 20000; k++)
    fputs("new text that must not appear\n", f);
  fpm_atomic_abort(af);
  char names[512];
  listing(names, sizeof names);
  assert_null(strstr(names, ".tmp."));
  size_t n;
  char *c = slurp("c.txt", &n);
  assert_string_equal(c, "old c\n");
  free(c);
}

/* In a child under a 64 kB file-size limit: a group of a small file and a
 * 1 MB one; the commit must fail with EFBIG's text and leave both old. */
static void test_file_size_limit(void **state)
{
  (void)state;
  put("d.txt", "old d\n");
  put("e.txt", "old e\n");
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    struct rlimit lim = {65536, 65536};
    signal(SIGXFSZ, SIG_IGN);
    if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(10);
    fpm_atomic_file *af[2];
    FILE *fd, *fe;
    fpm_error err;
    if (fpm_atomic_open_in(dir, "d.txt", &af[0], &fd, &err) ||
        fpm_atomic_open_in(dir, "e.txt", &af[1], &fe, &err))
      _exit(11);
    fputs("new d\n", fd);
    for (int k = 0; k < 40000; k++)
      fputs("0123456789abcdefghijklmn\n", fe);
    if (fpm_atomic_commit_all(af, 2, &err) != FPM_ERR_IO) _exit(12);
    _exit(strstr(err.msg, "e.txt") && strstr(err.msg, strerror(EFBIG)) ? 0 : 13);
  }
  int st;
  assert_int_equal(waitpid(pid, &st, 0), pid);
  assert_true(WIFEXITED(st));
  assert_int_equal(WEXITSTATUS(st), 0);
  size_t n;
  char *d = slurp("d.txt", &n), *e = slurp("e.txt", &n), names[512];
  assert_string_equal(d, "old d\n");
  assert_string_equal(e, "old e\n");
  free(d);
  free(e);
  listing(names, sizeof names);
  assert_null(strstr(names, ".tmp."));
  assert_null(strstr(names, ".old."));
}

static void test_directory_target(void **state)
{
  (void)state;
  assert_int_equal(mkdir(path_of("sub"), 0755), 0);
  fpm_atomic_file *af = NULL;
  FILE *f = NULL;
  fpm_error err;
  assert_int_equal(fpm_atomic_open_in(dir, "sub", &af, &f, &err), FPM_ERR_IO);
  assert_null(af);
  assert_null(f);
  assert_non_null(strstr(err.msg, "sub"));
  assert_non_null(strstr(err.msg, strerror(EISDIR)));
  char names[512];
  listing(names, sizeof names);
  assert_null(strstr(names, ".tmp."));
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_group_commit),
    cmocka_unit_test(test_abort),
    cmocka_unit_test(test_file_size_limit),
    cmocka_unit_test(test_directory_target),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
