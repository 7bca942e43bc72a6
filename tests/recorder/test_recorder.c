/* test_recorder.c — the SQLite case recorder (src/io/recorder.c): bit-exact
 * round trip across close/reopen, lookup semantics (exact x, need_grad,
 * latest row), metadata, the schema as seen from SQL, every open error,
 * a busy database, a full disk, and a study killed with SIGKILL mid-run.
 *
 * All files live in a fresh mkdtemp directory under /tmp, removed at the end.
 * The tests run in order and share study.db, written by test_round_trip:
 * each later one states the row count it expects.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <sqlite3.h>

#include "flexpm/recorder.h"

/* Added by recorder.c; to be declared in flexpm/recorder.h. */
fpm_status fpm_recorder_set_busy_timeout(fpm_recorder *r, int ms, fpm_error *err);

/* ---- helpers ----------------------------------------------------------- */

typedef struct {
  char dir[64];
  char path[128];
} fixture;

static const char *path_in(void **state, const char *name)
{
  fixture *fx = *state;
  snprintf(fx->path, sizeof fx->path, "%s/%s", fx->dir, name);
  return fx->path;
}

static int group_setup(void **state)
{
  fixture *fx = calloc(1, sizeof *fx);
  if (!fx) return -1;
  snprintf(fx->dir, sizeof fx->dir, "/tmp/fpm_recorder_XXXXXX");
  if (!mkdtemp(fx->dir)) {
    free(fx);
    return -1;
  }
  *state = fx;
  return 0;
}

/* The directory holds only plain files (databases, WAL, text). */
static int group_teardown(void **state)
{
  fixture *fx = *state;
  DIR *d = opendir(fx->dir);
  struct dirent *e;
  char p[512];
  while (d && (e = readdir(d))) {
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
      snprintf(p, sizeof p, "%s/%s", fx->dir, e->d_name);
      unlink(p);
    }
  }
  if (d) closedir(d);
  rmdir(fx->dir);
  free(fx);
  return 0;
}

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static fpm_recorder *open_ok(const char *path, int resume, int n, int m)
{
  fpm_recorder *r = NULL;
  fpm_error e;
  fpm_error_clear(&e);
  fpm_status s = fpm_recorder_open(path, resume, n, m, &r, &e);
  if (s) fprintf(stderr, "unexpected error: %s\n", e.msg);
  assert_int_equal(s, FPM_OK);
  assert_non_null(r);
  return r;
}

static void store_ok(fpm_recorder *r, const fpm_case *c)
{
  fpm_error e;
  fpm_error_clear(&e);
  fpm_status s = fpm_recorder_store(r, c, &e);
  if (s) fprintf(stderr, "unexpected error: %s\n", e.msg);
  assert_int_equal(s, FPM_OK);
}

/* Open must fail with FPM_ERR_IO and a message naming PATH and saying WHAT. */
static void open_fails(const char *path, int resume, int n, int m, const char *what)
{
  fpm_recorder *r = (fpm_recorder *)&r; /* must be reset to NULL */
  fpm_error e;
  fpm_error_clear(&e);
  assert_int_equal(fpm_recorder_open(path, resume, n, m, &r, &e), FPM_ERR_IO);
  assert_null(r);
  if (!strstr(e.msg, path) || !strstr(e.msg, what))
    fail_msg("message '%s' should name '%s' and say '%s'", e.msg, path, what);
}

static void assert_bits(const double *a, const double *b, size_t count)
{
  if (memcmp(a, b, count * sizeof *a) != 0) fail_msg("values differ bit for bit");
}

static void write_text(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(text, f);
  assert_int_equal(fclose(f), 0);
}

/* One text value of a SQL query on a raw connection (malloc'd). */
static char *sql_text(const char *path, const char *sql)
{
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  char *out = NULL;
  assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
  assert_int_equal(sqlite3_step(st), SQLITE_ROW);
  const char *v = (const char *)sqlite3_column_text(st, 0);
  assert_non_null(v);
  out = malloc(strlen(v) + 1);
  assert_non_null(out);
  strcpy(out, v);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

static void assert_sql(const char *path, const char *sql, const char *want)
{
  char *got = sql_text(path, sql);
  if (strcmp(got, want) != 0) fail_msg("%s: got '%s', want '%s'", sql, got, want);
  free(got);
}

/* ---- round trip -------------------------------------------------------- */

enum { N = 3, M = 2 };

/* Awkward values: signed zeros, denormals, extremes, inexact decimals. */
static const double xa[N] = {1.0, -0.0, 4.9406564584124654e-324};
static const double xb[N] = {1e300, -DBL_MAX, 0.1};
static const double ca[M] = {-0.0, 2.2250738585072009e-308};
static const double cb[M] = {DBL_MAX, -1.0 / 3.0};
static const double ga[N] = {-0.0, DBL_TRUE_MIN, -HUGE_VAL};
static const double ja[M * N] = {1, 2, 3, -4e-310, 5e200, -0.0};
static const double gb[N] = {0.5, 0.25, 0.125};
static const double jb[M * N] = {6, 5, 4, 3, 2, 1};

static fpm_case mk(long it, const double *x, double f, const double *c, const double *g,
                   const double *j, int status, const char *note)
{
  fpm_case k = {it, N, M, x, f, c, g, j, 1.25, 0.01 * (double)it, status, note, NULL};
  return k;
}

/* The rows of the round-trip study, in order. */
static void store_study(fpm_recorder *r)
{
  fpm_case k[] = {
    mk(1, xa, 1.5, ca, ga, ja, 0, "first"),
    mk(2, xb, DBL_MAX, cb, NULL, NULL, 0, NULL),
    mk(3, xa, 2.5, cb, NULL, NULL, 0, "same x, no gradient"),
    mk(4, xb, DBL_TRUE_MIN, ca, gb, jb, 0, NULL),
    mk(5, xb, NAN, cb, NULL, NULL, 1, "failed"),
  };
  for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
    store_ok(r, &k[i]);
}

typedef struct {
  int found, status;
  double f, c[M], g[N], j[M * N];
} hit;

static hit look(fpm_recorder *r, const double *x, int need_grad)
{
  hit h;
  fpm_error e;
  memset(&h, 0, sizeof h);
  assert_int_equal(
    fpm_recorder_lookup(r, x, need_grad, &h.found, &h.f, h.c, h.g, h.j, &h.status, &e), FPM_OK);
  return h;
}

/* Run SQL on a raw connection, as a user with the sqlite3 tool would. */
static void sql_exec(const char *path, const char *sql)
{
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  char *msg = NULL;
  if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) fail_msg("%s: %s", sql, msg);
  sqlite3_close(db);
}

/* A row changed after it was stored is refused, naming the row, whatever
 * was changed: f, a byte of c, the status, the iteration, a gradient
 * taken away.  A row left alone still reads. */
static void test_damaged_rows(void **state)
{
  static const char *const edits[] = {
    "UPDATE cases SET f = NULL WHERE id = 1",
    "UPDATE cases SET f = f * (1 + 1e-15) WHERE id = 1",
    "UPDATE cases SET status = 99 WHERE id = 1",
    "UPDATE cases SET status = 1 WHERE id = 1",
    "UPDATE cases SET iteration = 7 WHERE id = 1",
    "UPDATE cases SET c = zeroblob(16) WHERE id = 1",
    "UPDATE cases SET c = x'00000000000000800000000000000000' WHERE id = 1",
    "UPDATE cases SET grad = zeroblob(24) WHERE id = 1",
    "UPDATE cases SET checksum = NULL WHERE id = 1",
    "UPDATE cases SET c = substr(c, 1, 8) WHERE id = 1",
  };
  char path[sizeof((fixture *)0)->path];
  snprintf(path, sizeof path, "%s", path_in(state, "damaged.db"));
  for (size_t k = 0; k < sizeof edits / sizeof edits[0]; k++) {
    unlink(path);
    fpm_recorder *r = open_ok(path, 0, N, M);
    store_study(r);
    fpm_recorder_close(r);
    sql_exec(path, edits[k]);
    r = open_ok(path, 1, N, M);
    hit h;
    fpm_error e;
    fpm_status s = fpm_recorder_lookup(r, xa, 1, &h.found, &h.f, h.c, h.g, h.j, &h.status, &e);
    if (s != FPM_ERR_CONFIG || h.found != 0 || !strstr(e.msg, "row 1 (evaluation "))
      fail_msg("%s: lookup gave %d (found %d): %s", edits[k], s, h.found, e.msg);
    h = look(r, xb, 0); /* row 5 (the latest at xb) was not touched */
    assert_true(h.found && h.status == 1);
    fpm_recorder_close(r);
    fpm_recorder_history hist;
    assert_int_equal(fpm_recorder_read_history(path, &hist, &e), FPM_ERR_CONFIG);
    assert_non_null(strstr(e.msg, "row 1 "));
  }
}

/* Renumbered rows (a run whose starts ran on threads) read back in their
 * new order with checksums that hold, and answer lookups as before; the
 * last stored row is known. */
static void test_renumber(void **state)
{
  const char *path = path_in(state, "renumber.db");
  unlink(path);
  fpm_recorder *r = open_ok(path, 0, N, M);
  store_study(r);
  assert_int_equal(fpm_recorder_last_stored(r), 5);
  const long ids[] = {1, 2, 4, 5}, its[] = {5, 4, 2, 1}; /* row 3 keeps 3 */
  fpm_error e;
  assert_int_equal(fpm_recorder_renumber(r, ids, its, 4, &e), FPM_OK);
  fpm_recorder_close(r);
  assert_sql(path, "SELECT group_concat(id) FROM (SELECT id FROM cases ORDER BY iteration)",
             "5,4,3,2,1");
  fpm_recorder_history hist;
  assert_int_equal(fpm_recorder_read_history(path, &hist, &e), FPM_OK);
  assert_int_equal(hist.n, 5);
  assert_true(isnan(hist.f[0]) && hist.f[1] == DBL_TRUE_MIN && hist.f[4] == 1.5);
  fpm_recorder_history_free(&hist);
  r = open_ok(path, 1, N, M);
  hit h = look(r, xa, 1);
  assert_true(h.found && h.f == 1.5);
  assert_bits(h.g, ga, N);
  const long missing[] = {99}, any[] = {1};
  assert_int_equal(fpm_recorder_renumber(r, missing, any, 1, &e), FPM_ERR_IO);
  fpm_recorder_close(r);
}

static void test_round_trip(void **state)
{
  const char *path = path_in(state, "study.db");
  fpm_recorder *r = open_ok(path, 0, N, M);
  store_study(r);
  fpm_recorder_close(r);

  r = open_ok(path, 1, N, M);
  assert_int_equal(fpm_recorder_count(r), 5);

  /* Latest row at xa is row 3 (no gradient); with need_grad it is row 1. */
  hit h = look(r, xa, 0);
  assert_true(h.found);
  assert_true(h.f == 2.5);
  assert_bits(h.c, cb, M);
  h = look(r, xa, 1);
  assert_true(h.found);
  assert_true(h.f == 1.5);
  assert_bits(h.c, ca, M);
  assert_bits(h.g, ga, N);
  assert_bits(h.j, ja, M * N);
  assert_int_equal(h.status, 0);

  /* At xb: the failed row 5 (f NaN) is latest; row 4 has the gradient. */
  h = look(r, xb, 0);
  assert_true(h.found);
  assert_true(isnan(h.f));
  assert_int_equal(h.status, 1);
  h = look(r, xb, 1);
  assert_true(h.found);
  assert_true(h.f == DBL_TRUE_MIN);
  assert_bits(h.c, ca, M);
  assert_bits(h.g, gb, N);
  assert_bits(h.j, jb, M * N);
  fpm_recorder_close(r);
}

/* x one ulp away, or +0.0 for -0.0, is a different design. */
static void test_lookup_exact(void **state)
{
  const char *path = path_in(state, "study.db");
  fpm_recorder *r = open_ok(path, 1, N, M);
  double x[N];
  memcpy(x, xa, sizeof x);
  x[0] = nextafter(x[0], 2.0);
  assert_false(look(r, x, 0).found);
  memcpy(x, xa, sizeof x);
  x[1] = 0.0;
  assert_false(look(r, x, 0).found);
  memcpy(x, xa, sizeof x);
  x[2] = 0.0;
  assert_false(look(r, x, 0).found);
  memcpy(x, xb, sizeof x);
  x[2] = nextafter(0.1, 0.0);
  assert_false(look(r, x, 1).found);
  /* NULL output buffers are allowed. */
  int found = 0;
  fpm_error e;
  assert_int_equal(fpm_recorder_lookup(r, xb, 0, &found, NULL, NULL, NULL, NULL, NULL, &e), FPM_OK);
  assert_true(found);
  fpm_recorder_close(r);
}

/* What a person sees with the sqlite3 command line: each number in the
 * fewest digits that read back to the same double (fpm_num_text). */
static void test_schema_sql(void **state)
{
  const char *path = path_in(state, "study.db");
  assert_sql(path, "SELECT x_text FROM cases WHERE id = 1", "[1,-0,4.94065645841247e-324]");
  assert_true(strtod("4.94065645841247e-324", NULL) == xa[2]);
  assert_sql(path, "SELECT c_text FROM cases WHERE id = 2",
             "[1.7976931348623157e+308,-0.3333333333333333]");
  assert_true(strtod("-0.3333333333333333", NULL) == cb[1]);
  /* Little-endian binary64: 1.0 = 0x3FF0000000000000, low byte first. */
  assert_sql(path, "SELECT hex(substr(x, 1, 8)) FROM cases WHERE id = 1", "000000000000F03F");
  assert_sql(path, "SELECT hex(substr(x, 17, 8)) FROM cases WHERE id = 1", "0100000000000000");
  assert_sql(path, "SELECT max_violation FROM cases WHERE id = 2", "1.79769313486232e+308");
  assert_sql(path, "SELECT max_violation FROM cases WHERE id = 1", "2.2250738585072e-308");
  assert_sql(path, "SELECT count(*) FROM cases WHERE grad IS NULL", "3");
  assert_sql(path, "SELECT note FROM cases WHERE id = 5", "failed");
  assert_sql(path, "SELECT group_concat(iteration) FROM cases", "1,2,3,4,5");
  assert_sql(path,
             "SELECT name FROM sqlite_master WHERE type = 'index' AND tbl_name = 'cases'"
             " AND sql LIKE '%(x)%'",
             "cases_x");
  assert_sql(path, "PRAGMA journal_mode", "wal");
  assert_sql(path, "PRAGMA integrity_check", "ok");
}

static void test_meta(void **state)
{
  const char *path = path_in(state, "study.db");
  fpm_recorder *r = open_ok(path, 1, N, M);
  fpm_error e;
  char *v;
  assert_int_equal(fpm_recorder_set_meta(r, "config", "a: 1\nb: 'ü'\n", &e), FPM_OK);
  assert_int_equal(fpm_recorder_set_meta(r, "optimizer", "slsqp", &e), FPM_OK);
  assert_int_equal(fpm_recorder_set_meta(r, "optimizer", "ipopt", &e), FPM_OK);
  fpm_recorder_close(r);

  r = open_ok(path, 1, N, M);
  assert_string_equal(v = fpm_recorder_get_meta(r, "config"), "a: 1\nb: 'ü'\n");
  free(v);
  assert_string_equal(v = fpm_recorder_get_meta(r, "optimizer"), "ipopt");
  free(v);
  assert_string_equal(v = fpm_recorder_get_meta(r, "n"), "3");
  free(v);
  assert_string_equal(v = fpm_recorder_get_meta(r, "m"), "2");
  free(v);
  assert_string_equal(v = fpm_recorder_get_meta(r, "schema_version"), "2");
  free(v);
  assert_null(fpm_recorder_get_meta(r, "no such key"));
  assert_int_equal(fpm_recorder_set_meta(r, NULL, "x", &e), FPM_ERR_ARG);
  fpm_recorder_close(r);
}

/* m = 0: a gradient without a constraint Jacobian counts as a gradient. */
static void test_unconstrained(void **state)
{
  const char *path = path_in(state, "uncon.db");
  const double x[2] = {1, 2}, g[2] = {3, 4};
  fpm_recorder *r = open_ok(path, 0, 2, 0);
  fpm_case k1 = {1, 2, 0, x, 7.0, NULL, g, NULL, 5.0, 0.0, 0, NULL, NULL};
  fpm_case k2 = {2, 2, 0, x, 7.0, NULL, NULL, NULL, 0.0, 0.0, 0, NULL, NULL};
  store_ok(r, &k1);
  store_ok(r, &k2);
  fpm_recorder_close(r);
  r = open_ok(path, 1, 2, 0);
  int found = 0, status = -1;
  double f = 0, gg[2] = {0, 0};
  fpm_error e;
  assert_int_equal(fpm_recorder_lookup(r, x, 1, &found, &f, NULL, gg, NULL, &status, &e), FPM_OK);
  assert_true(found);
  assert_bits(gg, g, 2);
  fpm_recorder_close(r);
  assert_sql(path, "SELECT c_text || max_violation FROM cases WHERE id = 1", "[]0.0");
}

/* A case of the wrong size is refused before anything is written. */
static void test_bad_case(void **state)
{
  const char *path = path_in(state, "study.db");
  fpm_recorder *r = open_ok(path, 1, N, M);
  fpm_case k = mk(9, xa, 0.0, ca, NULL, NULL, 0, NULL);
  fpm_error e;
  k.n = N + 1;
  assert_int_equal(fpm_recorder_store(r, &k, &e), FPM_ERR_ARG);
  k.n = N;
  k.c = NULL;
  assert_int_equal(fpm_recorder_store(r, &k, &e), FPM_ERR_ARG);
  assert_int_equal(fpm_recorder_count(r), 5);
  fpm_recorder_close(r);
}

/* ---- open errors ------------------------------------------------------- */

static void test_open_errors(void **state)
{
  fpm_error e;
  fpm_recorder *r = NULL;
  open_fails(path_in(state, "study.db"), 0, N, M, "exists: use --resume");
  open_fails(path_in(state, "missing.db"), 1, N, M, "does not exist");
  open_fails(path_in(state, "study.db"), 1, N + 1, M, "n = 3 design variables and m = 2");
  open_fails(path_in(state, "study.db"), 1, N, M + 1, "this study has n = 3 and m = 3");

  const char *txt = path_in(state, "x.txt");
  write_text(txt,
             "This is a text file, not a SQLite database; it is long enough to "
             "hold a whole database header and then some more characters.\n");
  open_fails(txt, 1, N, M, "is not a flexpm case database (SQLite: file is not a database)");
  open_fails(txt, 0, N, M, "exists");

  /* Root may write anywhere, but not below a regular file. */
  char sub[160];
  snprintf(sub, sizeof sub, "%s/sub/db", txt);
  open_fails(sub, 0, N, M, "Not a directory");
  open_fails(sub, 1, N, M, "does not exist");

  /* A SQLite database, but not one of ours. */
  sqlite3 *db = NULL;
  const char *foreign = path_in(state, "foreign.db");
  assert_int_equal(sqlite3_open(foreign, &db), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "CREATE TABLE t(a)", NULL, NULL, NULL), SQLITE_OK);
  sqlite3_close(db);
  open_fails(foreign, 1, N, M, "not a flexpm case database (no 'meta' table)");

  assert_int_equal(fpm_recorder_open(path_in(state, "zero.db"), 0, 0, M, &r, &e), FPM_ERR_ARG);
  assert_int_equal(access(path_in(state, "zero.db"), F_OK), -1);

  /* The refused study is untouched. */
  r = open_ok(path_in(state, "study.db"), 1, N, M);
  assert_int_equal(fpm_recorder_count(r), 5);
  fpm_recorder_close(r);
}

/* ---- busy database ----------------------------------------------------- */

/* Hold the write lock of PATH (own connection) until told to let go. */
static sqlite3 *hold_lock(const char *path)
{
  sqlite3 *db = NULL;
  assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
  assert_int_equal(sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL), SQLITE_OK);
  return db;
}

static void test_busy_error(void **state)
{
  const char *path = path_in(state, "study.db");
  fpm_recorder *r = open_ok(path, 1, N, M);
  fpm_case k = mk(6, xb, 1.0, cb, NULL, NULL, 0, NULL);
  fpm_error e;
  assert_int_equal(fpm_recorder_set_busy_timeout(r, 200, &e), FPM_OK);
  sqlite3 *other = hold_lock(path);
  double t0 = now_s();
  assert_int_equal(fpm_recorder_store(r, &k, &e), FPM_ERR_IO);
  assert_true(now_s() - t0 >= 0.15);
  assert_non_null(strstr(e.msg, path));
  assert_non_null(strstr(e.msg, "another process"));
  sqlite3_exec(other, "ROLLBACK", NULL, NULL, NULL);
  sqlite3_close(other);
  store_ok(r, &k); /* the refused store left nothing half done */
  assert_int_equal(fpm_recorder_count(r), 6);
  fpm_recorder_close(r);
}

/* Another process holds the lock for a while: the store waits, then goes
 * through.  The child forks before any connection is open in the parent
 * (SQLite connections must not cross a fork). */
static void test_busy_wait(void **state)
{
  const char *path = path_in(state, "study.db");
  int p[2];
  char byte = 0;
  assert_int_equal(pipe(p), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(p[0]);
    sqlite3 *db = NULL;
    int ok = sqlite3_open(path, &db) == SQLITE_OK &&
      sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL) == SQLITE_OK;
    if (write(p[1], "x", 1) != 1 || !ok) _exit(1);
    struct timespec hold = {0, 300000000};
    nanosleep(&hold, NULL);
    sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
    sqlite3_close(db);
    _exit(0);
  }
  close(p[1]);
  assert_int_equal(read(p[0], &byte, 1), 1);
  close(p[0]);
  fpm_recorder *r = open_ok(path, 1, N, M);
  fpm_case k = mk(7, xb, 2.0, cb, NULL, NULL, 0, NULL);
  double t0 = now_s();
  store_ok(r, &k);
  double waited = now_s() - t0;
  fpm_recorder_close(r);
  int wst = 0;
  assert_int_equal(waitpid(pid, &wst, 0), pid);
  assert_true(WIFEXITED(wst) && WEXITSTATUS(wst) == 0);
  if (waited < 0.05) fail_msg("store did not wait for the lock (%.3f s)", waited);
}

/* ---- crash safety ------------------------------------------------------ */

static fpm_case crash_case(long i, double *x, double *c)
{
  x[0] = (double)i;
  x[1] = 1.0 / (double)i;
  x[2] = -(double)i * 1e-300;
  c[0] = (double)i - 10.0;
  c[1] = sqrt((double)i);
  return mk(i, x, 0.5 * (double)i, c, NULL, NULL, 0, "crash");
}

/* Child: a study storing cases forever, reporting each committed one. */
static void crash_child(const char *path, int fd)
{
  fpm_recorder *r = NULL;
  fpm_error e;
  double x[N], c[M];
  if (fpm_recorder_open(path, 0, N, M, &r, &e) != FPM_OK) _exit(1);
  for (long i = 1;; i++) {
    fpm_case k = crash_case(i, x, c);
    if (fpm_recorder_store(r, &k, &e) != FPM_OK) _exit(2);
    if (write(fd, &i, sizeof i) != (ssize_t)sizeof i) _exit(3);
  }
}

static void test_crash(void **state)
{
  const char *path = path_in(state, "crash.db");
  int p[2];
  long i = 0, last = 0;
  assert_int_equal(pipe(p), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(p[0]);
    crash_child(path, p[1]);
  }
  close(p[1]);
  /* Kill while the child is busy storing: after 40 reports it is, almost
   * surely, inside the next transaction. */
  while (last < 40 && read(p[0], &i, sizeof i) == (ssize_t)sizeof i)
    last = i;
  assert_int_equal(kill(pid, SIGKILL), 0);
  int wst = 0;
  assert_int_equal(waitpid(pid, &wst, 0), pid);
  assert_true(WIFSIGNALED(wst) && WTERMSIG(wst) == SIGKILL);
  while (read(p[0], &i, sizeof i) == (ssize_t)sizeof i)
    last = i; /* reports written before the kill */
  close(p[0]);
  assert_true(last >= 40);

  fpm_recorder *r = open_ok(path, 1, N, M);
  long count = fpm_recorder_count(r);
  print_message("crash: the child reported %ld committed cases, the database has %ld\n", last,
                count);
  if (count < last || count > last + 1)
    fail_msg("child reported %ld committed cases, database has %ld", last, count);
  for (long k = 1; k <= last; k++) {
    double x[N], c[M];
    fpm_case want = crash_case(k, x, c);
    hit h = look(r, x, 0);
    assert_true(h.found);
    assert_true(h.f == want.f);
    assert_bits(h.c, c, M);
  }
  fpm_recorder_close(r);
  assert_sql(path, "PRAGMA integrity_check", "ok");
}

/* ---- disk full --------------------------------------------------------- */

enum { NBIG = 2000 };

/* Child: under a 256 KiB file size limit, store large cases until the
 * recorder fails; report the number stored, then the error message. */
static void full_child(const char *path, int fd)
{
  struct rlimit lim = {256 * 1024, 256 * 1024};
  static double x[NBIG], g[NBIG];
  fpm_recorder *r = NULL;
  fpm_error e;
  long stored = 0;
  memset(&e, 0, sizeof e);  /* all of msg goes down the pipe */
  signal(SIGXFSZ, SIG_IGN); /* get EFBIG instead of dying */
  if (setrlimit(RLIMIT_FSIZE, &lim) != 0 || fpm_recorder_open(path, 0, NBIG, 0, &r, &e)) _exit(1);
  for (fpm_status s = FPM_OK; s == FPM_OK && stored < 1000;) {
    for (int k = 0; k < NBIG; k++)
      x[k] = g[k] = (double)stored + 1.0 / (k + 1.0);
    fpm_case k = {stored + 1, NBIG, 0, x, 1.0, NULL, g, NULL, 0.0, 0.0, 0, NULL, NULL};
    if ((s = fpm_recorder_store(r, &k, &e)) == FPM_OK)
      stored++;
    else if (s != FPM_ERR_IO)
      _exit(2);
  }
  if (write(fd, &stored, sizeof stored) != (ssize_t)sizeof stored ||
      write(fd, e.msg, sizeof e.msg) != (ssize_t)sizeof e.msg)
    _exit(3);
  _exit(0); /* no close: its checkpoint would hit the limit too */
}

static void test_disk_full(void **state)
{
  const char *path = path_in(state, "full.db");
  int p[2];
  long stored = -1;
  char msg[FPM_ERRMSG_LEN];
  assert_int_equal(pipe(p), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    close(p[0]);
    full_child(path, p[1]);
  }
  close(p[1]);
  assert_int_equal(read(p[0], &stored, sizeof stored), (ssize_t)sizeof stored);
  assert_int_equal(read(p[0], msg, sizeof msg), (ssize_t)sizeof msg);
  close(p[0]);
  int wst = 0;
  assert_int_equal(waitpid(pid, &wst, 0), pid);
  assert_true(WIFEXITED(wst) && WEXITSTATUS(wst) == 0);
  assert_true(stored >= 1 && stored < 1000);
  if (!strstr(msg, path) || !strstr(msg, "disk"))
    fail_msg("message '%s' should name '%s'", msg, path);
  /* Every case reported stored is there; the failed one is not. */
  fpm_recorder *r = open_ok(path, 1, NBIG, 0);
  assert_int_equal(fpm_recorder_count(r), stored);
  fpm_recorder_close(r);
  assert_sql(path, "PRAGMA integrity_check", "ok");
}

/* ---- timing ------------------------------------------------------------ */

static void test_store_timing(void **state)
{
  const char *path = path_in(state, "timing.db");
  fpm_recorder *r = open_ok(path, 0, N, M);
  double x[N], c[M];
  enum { K = 50 };
  double t0 = now_s();
  for (long i = 1; i <= K; i++) {
    fpm_case k = crash_case(i, x, c);
    store_ok(r, &k);
  }
  double dt = (now_s() - t0) / K;
  fpm_recorder_close(r);
  print_message("recorder: %.3f ms per store (WAL, synchronous=NORMAL)\n", 1e3 * dt);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_round_trip),    cmocka_unit_test(test_lookup_exact),
    cmocka_unit_test(test_renumber),      cmocka_unit_test(test_damaged_rows),
    cmocka_unit_test(test_schema_sql),    cmocka_unit_test(test_meta),
    cmocka_unit_test(test_unconstrained), cmocka_unit_test(test_bad_case),
    cmocka_unit_test(test_open_errors),   cmocka_unit_test(test_busy_error),
    cmocka_unit_test(test_busy_wait),     cmocka_unit_test(test_crash),
    cmocka_unit_test(test_disk_full),     cmocka_unit_test(test_store_timing),
  };
  return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
