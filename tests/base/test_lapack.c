/* test_lapack.c — LAPACK loaded on first use (src/base/lapack.c):
 *  - before the first fpm_lapack() liblapacke is not in the process (this
 *    test links base alone), after it it is, and a solve through the table
 *    gives the known answer;
 *  - the commands users run do not load it at start-up (`flexpm`, traced
 *    by the dynamic linker: LD_TRACE_LOADED_OBJECTS);
 *  - where the library cannot be loaded, the process stops with exit status
 *    127 and names the library (a copy of lapack.c built to look for one
 *    that does not exist).
 *
 *   test_lapack FLEXPM LAPACK_MISSING */
#include <dlfcn.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <cmocka.h>

#include "flexpm/lapack.h"

static const char *flexpm_exe, *missing_exe;

/* The output (stdout and stderr) of CMD into buf; the exit status. */
static int run(const char *cmd, char *buf, size_t size)
{
  FILE *p = popen(cmd, "r");
  assert_non_null(p);
  size_t n = fread(buf, 1, size - 1, p);
  buf[n] = '\0';
  int st = pclose(p);
  assert_true(WIFEXITED(st));
  return WEXITSTATUS(st);
}

static void test_loaded_on_first_use(void **state)
{
  (void)state;
  assert_null(dlopen(fpm_lapack_library(), RTLD_NOW | RTLD_NOLOAD));
  const fpm_lapack_api *L = fpm_lapack();
  assert_ptr_equal(L, fpm_lapack());
  void *h = dlopen(fpm_lapack_library(), RTLD_NOW | RTLD_NOLOAD);
  assert_non_null(h);
  dlclose(h); /* the reference NOLOAD took */
  assert_true(L->dgesv && L->zgesv && L->dgeev && L->dgesvd && L->dsygv && L->dgelsd);
  /* [2 1; 1 3] x = [3; 5]: x = [4/5, 7/5] */
  double A[4] = {2, 1, 1, 3}, b[2] = {3, 5};
  lapack_int ipiv[2];
  assert_int_equal(L->dgesv(LAPACK_ROW_MAJOR, 2, 1, A, 2, ipiv, b, 1), 0);
  assert_true(fabs(b[0] - 0.8) < 1e-15);
  assert_true(fabs(b[1] - 1.4) < 1e-15);
}

static void test_not_loaded_at_startup(void **state)
{
  (void)state;
  char cmd[4096], out[65536];
  snprintf(cmd, sizeof cmd, "LD_TRACE_LOADED_OBJECTS=1 '%s' 2>&1", flexpm_exe);
  assert_int_equal(run(cmd, out, sizeof out), 0);
  assert_non_null(strstr(out, "libsundials_cvodes")); /* the trace is there */
  assert_null(strstr(out, "liblapack"));
  assert_null(strstr(out, "libgfortran"));
}

static void test_missing_library(void **state)
{
  (void)state;
  char cmd[4096], out[4096];
  snprintf(cmd, sizeof cmd, "'%s' 2>&1", missing_exe);
  assert_int_equal(run(cmd, out, sizeof out), 127);
  assert_non_null(strstr(out, "flexpm: cannot load LAPACK"));
  assert_non_null(strstr(out, "libfpm-no-such-lapacke.so.0"));
  assert_null(strstr(out, "solved")); /* it stopped at the first call */
}

int main(int argc, char **argv)
{
  if (argc != 3) {
    fprintf(stderr, "usage: test_lapack FLEXPM LAPACK_MISSING\n");
    return 2;
  }
  flexpm_exe = argv[1];
  missing_exe = argv[2];
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_loaded_on_first_use),
    cmocka_unit_test(test_not_loaded_at_startup),
    cmocka_unit_test(test_missing_library),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
