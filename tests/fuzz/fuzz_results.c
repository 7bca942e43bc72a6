/* fuzz_results.c — libFuzzer target for the readers of results
 * directories, which `flexpm report` and `optimize --resume` use on files
 * a user may have edited.  The input is up to three parts separated by NUL
 * bytes:
 *
 *   1. a CSV text: read by fpm_csv_read (the parser of sweep.csv and
 *      trajectory.csv), whose table must keep its invariants;
 *   2. a summary.json: with part 1 as trajectory.csv it makes a simulation
 *      directory, whose report (fpm_report_write) must either be written
 *      or fail with a status and a message: never a crash;
 *   3. byte patches for a study.db made at start-up by the recorder (two
 *      bytes each: an offset into the file, in units of 4 bytes, and the
 *      byte to put there): the recorder's history reader and a --resume
 *      lookup must refuse a damaged row, never replay it.
 *
 * Built and run by tests/fuzz/run.sh; shared set-up in fuzz_common.h.
 */
#include "fuzz_common.h"

#include <math.h>

#include "flexpm/csv.h"
#include "flexpm/recorder.h"
#include "flexpm/report.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

enum { NVAR = 3, NCON = 2, NCASE = 4 };
static const double xs[NCASE][NVAR] = {{1, 2, 3}, {4, 5, 6}, {0.1, -0.2, 1e-300}, {7, 8, 9}};
static unsigned char *db_template;
static size_t db_size;
static char dir_sim[PATH_MAX], path_db[PATH_MAX];

/* The template study.db: four recorded evaluations, one failed. */
static void make_template(void)
{
  char path[PATH_MAX];
  fpm_recorder *r = NULL;
  fpm_error e;
  snprintf(path, sizeof path, "%s/template.db", fpm_fuzz_work);
  FPM_FUZZ_CHECK(fpm_recorder_open(path, 0, NVAR, NCON, &r, &e) == FPM_OK, "%s", e.msg);
  for (int k = 0; k < NCASE; k++) {
    double c[NCON] = {k - 1.5, 0.25 * k}, g[NVAR] = {1, 2, 3}, j[NCON * NVAR] = {1, 2, 3, 4, 5, 6};
    fpm_case cs = {k + 1,
                   NVAR,
                   NCON,
                   xs[k],
                   k == 2 ? NAN : 10.0 - k,
                   c,
                   k & 1 ? g : NULL,
                   k & 1 ? j : NULL,
                   0.0,
                   0.0,
                   k == 2 ? FPM_CASE_FAILED : FPM_CASE_OK,
                   k == 2 ? "failed" : NULL,
                   NULL};
    FPM_FUZZ_CHECK(fpm_recorder_store(r, &cs, &e) == FPM_OK, "%s", e.msg);
  }
  fpm_recorder_close(r); /* checkpoints the WAL into the file */
  FILE *f = fopen(path, "rb");
  FPM_FUZZ_CHECK(f != NULL, "template.db");
  fseek(f, 0, SEEK_END);
  db_size = (size_t)ftell(f);
  rewind(f);
  db_template = malloc(db_size);
  FPM_FUZZ_CHECK(db_template && fread(db_template, 1, db_size, f) == db_size, "template.db");
  fclose(f);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  fpm_fuzz_setup();
  snprintf(dir_sim, sizeof dir_sim, "%s/sim", fpm_fuzz_work);
  snprintf(path_db, sizeof path_db, "%s/study.db", fpm_fuzz_work);
  if (mkdir(dir_sim, 0700) != 0) {
    perror(dir_sim);
    exit(1);
  }
  setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
  make_template();
  return 0;
}

static void put_file(const char *dir, const char *name, const uint8_t *p, size_t n)
{
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "wb");
  FPM_FUZZ_CHECK(f && fwrite(p, 1, n, f) == n && fclose(f) == 0, "%s", path);
}

/* A status, its record and a one-line message: the library's contract. */
static void check_failure(fpm_status st, const fpm_error *e)
{
  FPM_FUZZ_CHECK(st != FPM_OK && e->status == st, "status %d, record %d", st, e->status);
  FPM_FUZZ_CHECK(memchr(e->msg, '\0', sizeof e->msg) && e->msg[0], "no message for %d", st);
}

static void fuzz_csv(const uint8_t *p, size_t n)
{
  fpm_csv t;
  fpm_error e;
  put_file(fpm_fuzz_work, "t.csv", p, n);
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/t.csv", fpm_fuzz_work);
  fpm_status st = fpm_csv_read(path, &t, &e);
  if (st != FPM_OK) {
    check_failure(st, &e);
    FPM_FUZZ_CHECK(strstr(e.msg, "t.csv"), "the message does not name the file: %s", e.msg);
    return;
  }
  FPM_FUZZ_CHECK(t.ncols >= 1 && t.nrows >= 0, "table %d x %d", t.ncols, t.nrows);
  for (int r = 0; r <= t.nrows; r++)
    for (int c = 0; c < t.ncols; c++)
      FPM_FUZZ_CHECK(fpm_csv_cell(&t, r, c) != NULL, "cell");
  FPM_FUZZ_CHECK(*fpm_csv_cell(&t, t.nrows + 1, 0) == '\0' && *fpm_csv_cell(&t, 0, t.ncols) == '\0',
                 "a cell outside the table");
  fpm_csv_free(&t);
}

static void fuzz_report(const uint8_t *csv, size_t ncsv, const uint8_t *json, size_t njson)
{
  fpm_error e;
  put_file(dir_sim, "trajectory.csv", csv, ncsv);
  put_file(dir_sim, "summary.json", json, njson);
  fpm_status st = fpm_report_write(dir_sim, NULL, &e);
  if (st != FPM_OK) check_failure(st, &e);
}

static void fuzz_db(const uint8_t *p, size_t n)
{
  unsigned char *db = malloc(db_size);
  FPM_FUZZ_CHECK(db != NULL, "memory");
  memcpy(db, db_template, db_size);
  for (size_t k = 0; k + 1 < n; k += 2)
    db[((size_t)p[k] * 4 + 100) % db_size] = p[k + 1];
  char wal[PATH_MAX + 8];
  snprintf(wal, sizeof wal, "%s-wal", path_db);
  unlink(wal);
  put_file(fpm_fuzz_work, "study.db", db, db_size);
  free(db);
  fpm_recorder_history h;
  fpm_error e;
  fpm_status st = fpm_recorder_read_history(path_db, &h, &e);
  if (st == FPM_OK) {
    FPM_FUZZ_CHECK(h.n <= NCASE, "%ld rows from %d", h.n, NCASE);
    fpm_recorder_history_free(&h);
  } else {
    check_failure(st, &e);
  }
  fpm_recorder *r = NULL;
  if (fpm_recorder_open(path_db, 1, NVAR, NCON, &r, &e) != FPM_OK) return;
  for (int k = 0; k < NCASE; k++) {
    int found = 0, status = -1;
    double f, c[NCON], g[NVAR], j[NCON * NVAR];
    st = fpm_recorder_lookup(r, xs[k], 0, &found, &f, c, g, j, &status, &e);
    if (st != FPM_OK) {
      check_failure(st, &e);
      continue;
    }
    /* What is replayed is what was stored (the checksum's promise). */
    if (found && status == FPM_CASE_OK)
      FPM_FUZZ_CHECK(f == 10.0 - k && c[0] == k - 1.5 && c[1] == 0.25 * k,
                     "case %d replayed as f = %g, c = (%g, %g)", k, f, c[0], c[1]);
  }
  fpm_recorder_close(r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  if (size > FPM_FUZZ_MAX_INPUT) return 0;
  const uint8_t *part[3] = {data, NULL, NULL};
  size_t len[3] = {size, 0, 0};
  for (int i = 0; i < 2 && part[i]; i++) {
    const uint8_t *z = memchr(part[i], '\0', len[i]);
    if (!z) break;
    part[i + 1] = z + 1;
    len[i + 1] = len[i] - (size_t)(z + 1 - part[i]);
    len[i] = (size_t)(z - part[i]);
  }
  fuzz_csv(part[0], len[0]);
  if (part[1]) fuzz_report(part[0], len[0], part[1], len[1]);
  if (part[2]) fuzz_db(part[2], len[2]);
  return 0;
}
