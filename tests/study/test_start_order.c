/* test_start_order.c — the serial numbering of a run whose starts ran on
 * threads (src/study/starts_threads.c): rows stored in the order they
 * arrived are renumbered start by start, an evaluation answered from
 * study.db (no new row) still takes its number, a row that answered two
 * evaluations keeps the first, and rows of earlier runs that this run did
 * not touch keep theirs. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <sqlite3.h>

#include "flexpm/recorder.h"
#include "starts_threads.h" /* white box */

static char dir[] = "/tmp/fpm_test_start_order.XXXXXX";

static void store(fpm_recorder *r, long iteration, double x)
{
  double c = -1.0;
  fpm_case cs = {.iteration = iteration, .n = 1, .m = 1, .x = &x, .f = x, .c = &c};
  fpm_error e;
  assert_int_equal(fpm_recorder_store(r, &cs, &e), FPM_OK);
}

/* "id:iteration,..." of the cases, by id. */
static void expect_rows(const char *path, const char *want)
{
  sqlite3 *db;
  sqlite3_stmt *st;
  char got[256] = "";
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  assert_int_equal(
    sqlite3_prepare_v2(db, "SELECT id, iteration FROM cases ORDER BY id", -1, &st, NULL),
    SQLITE_OK);
  while (sqlite3_step(st) == SQLITE_ROW) {
    size_t n = strlen(got);
    snprintf(got + n, sizeof got - n, "%s%lld:%lld", n ? "," : "", sqlite3_column_int64(st, 0),
             sqlite3_column_int64(st, 1));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  if (strcmp(got, want) != 0) fail_msg("rows %s, expected %s", got, want);
}

static void test_serial_numbers(void **state)
{
  (void)state;
  char path[128];
  snprintf(path, sizeof path, "%s/study.db", dir);
  fpm_recorder *r;
  fpm_error e;
  assert_int_equal(fpm_recorder_open(path, 0, 1, 1, &r, &e), FPM_OK);
  store(r, 1, 0.5); /* row 1: an earlier run's, not touched below */
  /* This run, first number 2: start 1 and start 0 on two threads. */
  fpm_start_order *o = fpm_start_order_new();
  assert_non_null(o);
  store(r, 2, 1.0); /* row 2: start 1, its first */
  assert_int_equal(fpm_start_order_add(o, 1, 0, fpm_recorder_last_stored(r)), 0);
  store(r, 3, 2.0); /* row 3: start 0, its first */
  assert_int_equal(fpm_start_order_add(o, 0, 0, fpm_recorder_last_stored(r)), 0);
  assert_int_equal(fpm_start_order_add(o, 0, 1, 0), 0); /* answered, no row */
  assert_int_equal(fpm_start_order_add(o, 1, 1, 2), 0); /* start 1 met row 2 again */
  store(r, 4, 3.0);                                     /* row 4: start 0, its third */
  assert_int_equal(fpm_start_order_add(o, 0, 2, fpm_recorder_last_stored(r)), 0);
  /* Serially: start 0 takes 2, 3, 4 (rows 3, -, 4), start 1 takes 5, 6
   * (rows 2, and 2 again: it keeps 5). */
  assert_int_equal(fpm_start_order_apply(o, 2, r, &e), FPM_OK);
  fpm_start_order_free(o);
  fpm_recorder_close(r);
  expect_rows(path, "1:1,2:5,3:2,4:4");
  fpm_recorder_history h;
  assert_int_equal(fpm_recorder_read_history(path, &h, &e), FPM_OK); /* checksums hold */
  assert_int_equal(h.n, 4);
  assert_true(h.f[0] == 0.5 && h.f[1] == 2.0 && h.f[2] == 3.0 && h.f[3] == 1.0);
  fpm_recorder_history_free(&h);
  unlink(path);
}

int main(void)
{
  if (!mkdtemp(dir)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_serial_numbers)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char p[128];
  snprintf(p, sizeof p, "%s/study.db-wal", dir);
  unlink(p);
  snprintf(p, sizeof p, "%s/study.db-shm", dir);
  unlink(p);
  rmdir(dir);
  return rc;
}
