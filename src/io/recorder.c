/* recorder.c — the SQLite case recorder (flexpm/recorder.h): every
 * evaluation of an optimization study, kept so that it can be inspected
 * with the sqlite3 command line and resumed without repeating work.
 *
 * Schema, schema_version 1.  Keep it stable: studies written by one flexpm
 * version are resumed by the next, and users query the file directly.
 *
 *   meta(key TEXT PRIMARY KEY, value TEXT)
 *     written at creation: "schema_version" = "1", "n", "m" (decimal) and
 *     "blob_format" = "float64-le"; the caller adds its own keys.
 *   cases(id INTEGER PRIMARY KEY,  -- insertion order; "latest" = largest
 *         iteration INTEGER,       -- fpm_case.iteration
 *         x BLOB,                  -- n doubles
 *         x_text TEXT,             -- the same as a JSON array (exact numbers)
 *         f REAL,
 *         c BLOB,                  -- m doubles (zero-length if m = 0)
 *         c_text TEXT,             -- JSON array
 *         grad BLOB,               -- n doubles, NULL if not evaluated
 *         cjac BLOB,               -- m × n doubles row-major, or NULL
 *         grad_norm REAL,
 *         max_violation REAL,      -- max_j max(c_j, 0); 0 if m = 0
 *         wall_s REAL,
 *         status INTEGER,          -- FPM_EVAL_OK / FPM_EVAL_FAILED
 *         note TEXT)
 *   INDEX cases_x ON cases(x)      -- fpm_recorder_lookup
 *   scenarios(case_id INTEGER PRIMARY KEY,  -- cases.id
 *             cases TEXT)          -- a robust study's evaluation case by case:
 *                                  -- JSON [{name, objective, status, metrics}]
 *     (added in flexpm 0.9 without a new schema version: an older database
 *     gets the table when it is resumed)
 *
 * The BLOBs are IEEE-754 binary64 in little-endian byte order, assembled
 * byte by byte from the bit pattern, so a file is the same on every host;
 * open checks that the host's double really is binary64 with the byte
 * order of its uint64_t (true of every platform flexpm targets) instead of
 * assuming it silently.  The BLOBs are the authoritative values: lookup
 * compares and returns them bit for bit.  The *_text columns are for
 * people; JSON has no NaN or infinity, so those print as null there.
 * SQLite stores NaN in a REAL column as NULL (read back as NaN here) and an
 * integral REAL as an integer, so f = -0.0 reads back as +0.0: the sign of
 * a zero objective is the one value not kept bit for bit.
 *
 * Durability: WAL journal, synchronous=NORMAL and one BEGIN IMMEDIATE …
 * COMMIT per stored case, so a study killed at any moment loses no case
 * whose store returned FPM_OK.  NORMAL, not FULL: in WAL mode a commit is
 * then safe against the process dying (what a kill or a crash does) and
 * only a power loss may undo the last commits, which a resume recomputes;
 * FULL's fsync per case cost ~50 ms here, as much as a simulation.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"
#include "flexpm/numbers.h"
#include <sys/stat.h>
#include <unistd.h>

#include <sqlite3.h>

#include "flexpm/recorder.h"

_Static_assert(sizeof(double) == sizeof(uint64_t), "double must be 64-bit IEEE-754");

/* 2: every row carries a checksum of what it records. */
#define FPM_REC_SCHEMA_VERSION 2
/* How long a store waits for another process holding the database. */
#define FPM_REC_BUSY_MS 5000
/* Largest BLOB we write: below SQLite's default SQLITE_MAX_LENGTH (1e9). */
#define FPM_REC_MAX_BYTES 500000000u
/* Room for one number and a comma (fpm_num_text: at most 24 characters). */
#define FPM_REC_JSON_ELEM 32

struct fpm_recorder {
  sqlite3 *db;
  char *path;
  int n, m;
  int busy_ms;
  /* Prepared once, reset after every use. */
  sqlite3_stmt *begin, *commit, *rollback;
  sqlite3_stmt *insert, *lookup, *count, *set_meta, *get_meta, *insert_sc;
  /* Encoding buffers of the current store / lookup (SQLITE_STATIC binds):
   * x (n), c (m), grad (n), cjac (m n) doubles, and JSON text. */
  unsigned char *xb, *cb, *gb, *jb;
  char *json;
  size_t json_len;
  long last_id;     /* row of the last case found */
  long last_stored; /* row of the last case stored */
};

static const char *schema_sql =
  "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
  "CREATE TABLE cases(id INTEGER PRIMARY KEY, iteration INTEGER, x BLOB, x_text TEXT,"
  " f REAL, c BLOB, c_text TEXT, grad BLOB, cjac BLOB, grad_norm REAL,"
  " max_violation REAL, wall_s REAL, status INTEGER, note TEXT, checksum INTEGER);"
  "CREATE INDEX cases_x ON cases(x);"
  "CREATE TABLE scenarios(case_id INTEGER PRIMARY KEY, cases TEXT);";

/* ---- errors ------------------------------------------------------------ */

/* A hint for the result codes a user can act on. */
static const char *db_hint(int rc)
{
  switch (rc & 0xff) {
  case SQLITE_BUSY:
  case SQLITE_LOCKED: return " (another process holds the database: is a second study using it?)";
  case SQLITE_FULL: return " (disk full?)";
  case SQLITE_IOERR: return " (disk full, quota or file size limit?)";
  case SQLITE_NOTADB: return " (not a SQLite database)";
  case SQLITE_CORRUPT: return " (the database is damaged)";
  case SQLITE_READONLY: return " (no write permission?)";
  case SQLITE_CANTOPEN: return " (missing or unwritable directory?)";
  default: return "";
  }
}

/* FPM_ERR_IO naming the file, what we were doing and SQLite's message;
 * for an I/O failure also the system's reason when SQLite kept it, since
 * its own text ("disk I/O error") does not say which. */
static fpm_status db_fail(sqlite3 *db, const char *path, int rc, const char *what, fpm_error *err)
{
  const char *msg = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  int os = db ? sqlite3_system_errno(db) : 0;
  int io =
    (rc & 0xff) == SQLITE_IOERR || (rc & 0xff) == SQLITE_FULL || (rc & 0xff) == SQLITE_CANTOPEN;
  if (io && os != 0)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "case database '%s': cannot %s: %s (%s)%s", path,
                         what, msg, strerror(os), db_hint(rc));
  return fpm_error_set(err, FPM_ERR_IO, -1, 0, "case database '%s': cannot %s: %s%s", path, what,
                       msg, db_hint(rc));
}

static fpm_status rec_fail(const fpm_recorder *r, int rc, const char *what, fpm_error *err)
{
  if ((rc & 0xff) == SQLITE_BUSY)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s': cannot %s: %s after waiting %.1f s (another "
                         "process holds the database: is a second study using it?)",
                         r->path, what, sqlite3_errmsg(r->db), 1e-3 * r->busy_ms);
  return db_fail(r->db, r->path, rc, what, err);
}

/* ---- portable double encoding ----------------------------------------- */

static void put_f64(unsigned char *p, double v)
{
  uint64_t u;
  memcpy(&u, &v, sizeof u);
  for (int k = 0; k < 8; k++)
    p[k] = (unsigned char)(u >> (8 * k));
}

static double get_f64(const unsigned char *p)
{
  uint64_t u = 0;
  double v;
  for (int k = 0; k < 8; k++)
    u |= (uint64_t)p[k] << (8 * k);
  memcpy(&v, &u, sizeof v);
  return v;
}

static void encode(unsigned char *out, const double *v, size_t count)
{
  for (size_t k = 0; k < count; k++)
    put_f64(out + 8 * k, v[k]);
}

/* ---- the row checksum -------------------------------------------------- *
 * FNV-1a (64 bit) over what a row records and a resume replays: the
 * iteration, the bytes of x, f, c, grad and cjac (each preceded by its
 * length, so that a missing gradient differs from an empty one) and the
 * status.  SQLite's own checks do not see a changed value in a page, or a
 * row edited by hand; this does. */
typedef struct {
  uint64_t h;
} fnv;

static void fnv_bytes(fnv *s, const void *p, size_t n)
{
  const unsigned char *b = p;
  for (size_t k = 0; k < n; k++) {
    s->h ^= b[k];
    s->h *= 1099511628211ULL;
  }
}

static void fnv_u64(fnv *s, uint64_t v)
{
  unsigned char b[8];
  for (int k = 0; k < 8; k++)
    b[k] = (unsigned char)(v >> (8 * k));
  fnv_bytes(s, b, 8);
}

static void fnv_blob(fnv *s, const unsigned char *p, size_t bytes, int present)
{
  fnv_u64(s, present ? (uint64_t)bytes : UINT64_MAX);
  if (present) fnv_bytes(s, p, bytes);
}

/* The checksum of a row from its encoded parts (blobs little-endian). */
static int64_t row_checksum(int64_t iteration, const unsigned char *x, size_t xn, double f,
                            const unsigned char *c, size_t cn, const unsigned char *g, size_t gn,
                            const unsigned char *j, size_t jn, int64_t status)
{
  fnv s = {14695981039346656037ULL};
  unsigned char fb[8];
  put_f64(fb, isnan(f) ? NAN : f); /* SQLite keeps any NaN as NULL */
  fnv_u64(&s, (uint64_t)iteration);
  fnv_blob(&s, x, xn, 1);
  fnv_bytes(&s, fb, 8);
  fnv_blob(&s, c, cn, 1);
  fnv_blob(&s, g, gn, g != NULL);
  fnv_blob(&s, j, jn, j != NULL);
  fnv_u64(&s, (uint64_t)status);
  return (int64_t)(s.h >> 1); /* SQLite INTEGER: keep it non-negative */
}

/* 1.0 must be the binary64 pattern 0x3FF0000000000000: otherwise the
 * bit-pattern encoding above would write a file other hosts misread. */
static int host_double_ok(void)
{
  static const unsigned char one[8] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
  unsigned char b[8];
  put_f64(b, 1.0);
  return memcmp(b, one, 8) == 0 && get_f64(one) == 1.0;
}

/* JSON array of v (shortest round-trip text); non-finite → null. */
static const char *to_json(fpm_recorder *r, const double *v, size_t count)
{
  size_t pos = 0;
  r->json[pos++] = '[';
  for (size_t k = 0; k < count; k++) {
    const char *sep = k ? "," : "";
    char num[FPM_NUM_LEN];
    int w = snprintf(r->json + pos, r->json_len - pos, "%s%s", sep,
                     isfinite(v[k]) ? fpm_num_text(v[k], num, sizeof num) : "null");
    if (w > 0) pos += (size_t)w;
  }
  r->json[pos++] = ']';
  r->json[pos] = '\0';
  return r->json;
}

/* ---- statements -------------------------------------------------------- */

static fpm_status prepare(fpm_recorder *r, const char *sql, sqlite3_stmt **st, fpm_error *err)
{
  int rc = sqlite3_prepare_v3(r->db, sql, -1, SQLITE_PREPARE_PERSISTENT, st, NULL);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "prepare a statement", err);
  return FPM_OK;
}

static fpm_status prepare_all(fpm_recorder *r, fpm_error *err)
{
  fpm_status s;
  if ((s = prepare(r, "BEGIN IMMEDIATE", &r->begin, err)) ||
      (s = prepare(r, "COMMIT", &r->commit, err)) ||
      (s = prepare(r, "ROLLBACK", &r->rollback, err)) ||
      (s = prepare(r,
                   "INSERT INTO cases(iteration, x, x_text, f, c, c_text, grad, cjac,"
                   " grad_norm, max_violation, wall_s, status, note, checksum)"
                   " VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)",
                   &r->insert, err)) ||
      (s = prepare(r,
                   "SELECT f, c, grad, cjac, status, id, iteration, checksum FROM cases"
                   " WHERE x = ?1"
                   " AND (?2 = 0 OR (grad IS NOT NULL AND (?3 = 0 OR cjac IS NOT NULL)))"
                   " ORDER BY id DESC LIMIT 1",
                   &r->lookup, err)) ||
      (s = prepare(r, "SELECT count(*) FROM cases", &r->count, err)) ||
      (s =
         prepare(r, "INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)", &r->set_meta, err)) ||
      (s = prepare(r, "SELECT value FROM meta WHERE key = ?1", &r->get_meta, err)) ||
      (s = prepare(r, "INSERT INTO scenarios(case_id, cases) VALUES(last_insert_rowid(), ?1)",
                   &r->insert_sc, err)))
    return s;
  return FPM_OK;
}

/* Run a one-row statement to completion (and reset it). */
static int step_done(sqlite3_stmt *st)
{
  int rc = sqlite3_step(st);
  sqlite3_reset(st);
  return rc == SQLITE_DONE || rc == SQLITE_ROW ? SQLITE_OK : rc;
}

/* ---- allocation -------------------------------------------------------- */

static fpm_status alloc_buffers(fpm_recorder *r, fpm_error *err)
{
  size_t n = (size_t)r->n, m = (size_t)r->m;
  if (m != 0 && n > FPM_REC_MAX_BYTES / 8 / m)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "case database '%s': %d variables × %d constraints is too large "
                         "to record",
                         r->path, r->n, r->m);
  r->xb = malloc(8 * n);
  r->cb = malloc(8 * m + 1); /* +1: a valid pointer binds a zero-length BLOB */
  r->gb = malloc(8 * n);
  r->jb = malloc(8 * m * n + 1);
  r->json_len = FPM_REC_JSON_ELEM * (n > m ? n : m) + 3;
  r->json = malloc(r->json_len);
  if (!r->xb || !r->cb || !r->gb || !r->jb || !r->json)
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "case database '%s': out of memory", r->path);
  return FPM_OK;
}

static fpm_status rec_new(const char *path, int n, int m, fpm_recorder **out, fpm_error *err)
{
  fpm_recorder *r = calloc(1, sizeof *r);
  size_t len = strlen(path);
  if (!r || !(r->path = malloc(len + 1))) {
    free(r);
    return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "case database '%s': out of memory", path);
  }
  memcpy(r->path, path, len + 1);
  r->n = n;
  r->m = m;
  r->busy_ms = FPM_REC_BUSY_MS;
  *out = r;
  return alloc_buffers(r, err);
}

void fpm_recorder_close(fpm_recorder *r)
{
  if (!r) return;
  sqlite3_stmt *st[] = {r->begin, r->commit,   r->rollback, r->insert,   r->lookup,
                        r->count, r->set_meta, r->get_meta, r->insert_sc};
  for (size_t k = 0; k < sizeof st / sizeof st[0]; k++)
    sqlite3_finalize(st[k]);
  /* All statements are finalized, so close cannot be refused as busy; it
   * checkpoints the WAL into the database file. */
  sqlite3_close(r->db);
  free(r->xb);
  free(r->cb);
  free(r->gb);
  free(r->jb);
  free(r->json);
  free(r->path);
  free(r);
}

/* ---- open -------------------------------------------------------------- */

/* Reserve PATH atomically (O_EXCL), so two studies started at once into
 * the same directory cannot both believe they created it. */
static fpm_status create_file(const char *path, fpm_error *err)
{
  /* An empty file is a reservation whose run stopped before it could write
   * the tables (a kill between the two): nothing is recorded in it, so it
   * is taken over rather than left as a dead end.  (The caller holds the
   * directory: no other run is about to fill it.) */
  struct stat sb;
  if (lstat(path, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size == 0) unlink(path);
  int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd >= 0) {
    close(fd);
    return FPM_OK;
  }
  if (errno == EEXIST)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s' exists: use --resume to continue that study, "
                         "or another output directory",
                         path);
  return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot create case database '%s': %s", path,
                       strerror(errno));
}

/* Connection settings: wait for other processes, WAL, fsync every commit. */
static fpm_status configure(fpm_recorder *r, fpm_error *err)
{
  sqlite3_stmt *st = NULL;
  int rc = sqlite3_busy_timeout(r->db, r->busy_ms);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "set the busy timeout", err);
  rc = sqlite3_prepare_v2(r->db, "PRAGMA journal_mode=WAL", -1, &st, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  if (rc != SQLITE_ROW) {
    /* The first read of the file: where a non-database shows itself. */
    fpm_status s = (rc & 0xff) == SQLITE_NOTADB
      ? fpm_error_set(err, FPM_ERR_IO, -1, 0, "'%s' is not a flexpm case database (SQLite: %s)",
                      r->path, sqlite3_errmsg(r->db))
      : rec_fail(r, rc, "read it", err);
    sqlite3_finalize(st);
    return s;
  }
  /* The pragma answers with the mode in force; a file system without
   * shared memory keeps the old one, and we promised WAL. */
  const unsigned char *mode = sqlite3_column_text(st, 0);
  int wal = mode && strcmp((const char *)mode, "wal") == 0;
  sqlite3_finalize(st);
  if (!wal)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s': cannot switch to WAL journal mode "
                         "(network file system?)",
                         r->path);
  rc = sqlite3_exec(r->db, "PRAGMA synchronous=NORMAL", NULL, NULL, NULL);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "set synchronous=NORMAL", err);
  return FPM_OK;
}

static fpm_status meta_put(fpm_recorder *r, const char *key, long value, fpm_error *err)
{
  char buf[32];
  snprintf(buf, sizeof buf, "%ld", value);
  return fpm_recorder_set_meta(r, key, buf, err);
}

/* Tables and the creation metadata, all in one transaction so that a
 * database is either a complete empty study or nothing. */
static fpm_status create_schema(fpm_recorder *r, fpm_error *err)
{
  int rc = sqlite3_exec(r->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "begin creating the tables", err);
  fpm_status s = FPM_OK;
  rc = sqlite3_exec(r->db, schema_sql, NULL, NULL, NULL);
  if (rc != SQLITE_OK) s = rec_fail(r, rc, "create the tables", err);
  if (!s) s = prepare_all(r, err);
  if (!s && !(s = meta_put(r, "schema_version", FPM_REC_SCHEMA_VERSION, err)) &&
      !(s = meta_put(r, "n", r->n, err)) && !(s = meta_put(r, "m", r->m, err)))
    s = fpm_recorder_set_meta(r, "blob_format", "float64-le", err);
  if (!s && (rc = sqlite3_exec(r->db, "COMMIT", NULL, NULL, NULL)) != SQLITE_OK)
    s = rec_fail(r, rc, "commit the new tables", err);
  if (s) sqlite3_exec(r->db, "ROLLBACK", NULL, NULL, NULL);
  return s;
}

/* Integer value of a meta key written at creation, or -1 if absent/bad. */
static long meta_long(fpm_recorder *r, const char *key)
{
  char *v = fpm_recorder_get_meta(r, key), *end = NULL;
  long out = -1;
  if (v) {
    errno = 0;
    long x = strtol(v, &end, 10);
    if (errno == 0 && end != v && *end == '\0' && x >= 0) out = x;
  }
  free(v);
  return out;
}

/* Whether table NAME exists; -1 on a SQLite error (left in r->db). */
static int table_exists(fpm_recorder *r, const char *name, int *rc_out)
{
  sqlite3_stmt *st = NULL;
  int rc = sqlite3_prepare_v2(
    r->db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1", -1, &st, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  *rc_out = rc;
  sqlite3_finalize(st);
  return rc == SQLITE_ROW ? 1 : rc == SQLITE_DONE ? 0 : -1;
}

/* The existing file must be a flexpm study of the same size. */
static fpm_status check_study(fpm_recorder *r, fpm_error *err)
{
  int rc = SQLITE_OK, has_meta = table_exists(r, "meta", &rc);
  int has_cases = has_meta == 1 ? table_exists(r, "cases", &rc) : 0;
  if (has_meta < 0 || has_cases < 0) return rec_fail(r, rc, "read it", err);
  if (!has_meta || !has_cases)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "'%s' is not a flexpm case database (no '%s' table)", r->path,
                         has_meta ? "cases" : "meta");
  /* The scenarios table came later (see the header). */
  rc = sqlite3_exec(r->db,
                    "CREATE TABLE IF NOT EXISTS scenarios(case_id INTEGER PRIMARY KEY,"
                    " cases TEXT)",
                    NULL, NULL, NULL);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "add the scenarios table", err);
  fpm_status s = prepare_all(r, err);
  if (s) return s;
  long ver = meta_long(r, "schema_version"), n = meta_long(r, "n"), m = meta_long(r, "m");
  if (ver != FPM_REC_SCHEMA_VERSION)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s' has schema version %ld, this flexpm reads "
                         "version %d",
                         r->path, ver, FPM_REC_SCHEMA_VERSION);
  if (n != r->n || m != r->m)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s' holds a study with n = %ld design variables and "
                         "m = %ld constraints, but this study has n = %d and m = %d: resume "
                         "needs the same design variables and constraints",
                         r->path, n, m, r->n, r->m);
  return FPM_OK;
}

/* Open the SQLite connection to an existing (possibly just reserved) file. */
static fpm_status db_connect(fpm_recorder *r, fpm_error *err)
{
  int rc = sqlite3_open_v2(r->path, &r->db, SQLITE_OPEN_READWRITE, NULL);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "open it", err);
  sqlite3_extended_result_codes(r->db, 1);
  /* READWRITE silently falls back to read-only on a write-protected file;
   * better to say so now than at the first store. */
  if (sqlite3_db_readonly(r->db, "main") == 1)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s' is read-only: cannot record into it", r->path);
  return configure(r, err);
}

static fpm_status check_args(const char *path, int n, int m, fpm_recorder **out, fpm_error *err)
{
  if (!out || !path || !*path || n < 1 || m < 0)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "fpm_recorder_open: need a path, n >= 1 and m >= 0 (got n = %d, "
                         "m = %d)",
                         n, m);
  if (!host_double_ok())
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "case database '%s': this host's double is not IEEE-754 binary64 "
                         "in the byte order of uint64_t; the recorder cannot write portable "
                         "files",
                         path);
  return FPM_OK;
}

/* Remove a database we created ourselves but could not initialise, so the
 * next attempt is not refused as "exists". */
static void remove_created(const char *path)
{
  unlink(path);
  for (int k = 0; k < 2; k++) {
    char *p = fpm_path_printf("%s-%s", path, k ? "shm" : "wal");
    if (p) unlink(p);
    free(p);
  }
}

/* SQLite would open a FIFO or device and block on it: only a regular
 * file (or none yet) is a database. */
static fpm_status check_regular(const char *path, fpm_error *err)
{
  int e = fpm_file_check_regular(path);
  if (e)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "case database '%s': %s", path,
                         fpm_file_strerror(e));
  return FPM_OK;
}

fpm_status fpm_recorder_open(const char *path, int resume, int n, int m, fpm_recorder **out,
                             fpm_error *err)
{
  fpm_recorder *r = NULL;
  struct stat sb;
  fpm_status s = check_args(path, n, m, out, err);
  if (s) return s;
  *out = NULL;
  if ((s = check_regular(path, err))) return s;
  if (resume && stat(path, &sb) != 0)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot resume: case database '%s' %s (%s)", path,
                         errno == ENOENT || errno == ENOTDIR ? "does not exist" : "is unreadable",
                         strerror(errno));
  if (resume && sb.st_size == 0)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "cannot resume: case database '%s' is empty (the run stopped before "
                         "its first record): start the study again into that directory",
                         path);
  if (!resume && (s = create_file(path, err))) return s;
  if (!(s = rec_new(path, n, m, &r, err)) && !(s = db_connect(r, err)))
    s = resume ? check_study(r, err) : create_schema(r, err);
  if (s) {
    fpm_recorder_close(r);
    if (!resume) remove_created(path);
    return s;
  }
  *out = r;
  return FPM_OK;
}

/* Wait at most MS milliseconds for a busy database (default 5000). */
fpm_status fpm_recorder_set_busy_timeout(fpm_recorder *r, int ms, fpm_error *err)
{
  if (!r || ms < 0)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_recorder_set_busy_timeout: bad argument");
  int rc = sqlite3_busy_timeout(r->db, ms);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "set the busy timeout", err);
  r->busy_ms = ms;
  return FPM_OK;
}

/* ---- meta -------------------------------------------------------------- */

fpm_status fpm_recorder_set_meta(fpm_recorder *r, const char *key, const char *value,
                                 fpm_error *err)
{
  if (!r || !key) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_recorder_set_meta: no key");
  int rc = sqlite3_bind_text(r->set_meta, 1, key, -1, SQLITE_STATIC);
  if (rc == SQLITE_OK)
    rc = value ? sqlite3_bind_text(r->set_meta, 2, value, -1, SQLITE_STATIC)
               : sqlite3_bind_null(r->set_meta, 2);
  if (rc == SQLITE_OK) rc = step_done(r->set_meta);
  sqlite3_clear_bindings(r->set_meta);
  if (rc != SQLITE_OK)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s': cannot write meta key '%s': %s%s", r->path, key,
                         sqlite3_errmsg(r->db), db_hint(rc));
  return FPM_OK;
}

char *fpm_recorder_get_meta(fpm_recorder *r, const char *key)
{
  char *out = NULL;
  if (!r || !key || sqlite3_bind_text(r->get_meta, 1, key, -1, SQLITE_STATIC) != SQLITE_OK)
    return NULL;
  if (sqlite3_step(r->get_meta) == SQLITE_ROW) {
    const unsigned char *v = sqlite3_column_text(r->get_meta, 0);
    size_t len = (size_t)sqlite3_column_bytes(r->get_meta, 0);
    if (v && (out = malloc(len + 1))) memcpy(out, v, len + 1);
  }
  sqlite3_reset(r->get_meta);
  sqlite3_clear_bindings(r->get_meta);
  return out;
}

/* ---- store ------------------------------------------------------------- */

/* max_j max(c_j, 0); NaN if any c_j is NaN (the violation is unknown). */
static double max_violation(const double *c, int m)
{
  double v = 0.0;
  for (int j = 0; j < m; j++) {
    if (isnan(c[j])) return NAN;
    if (c[j] > v) v = c[j];
  }
  return v;
}

static int bind_vec(sqlite3_stmt *st, int col, unsigned char *buf, const double *v, size_t count)
{
  if (!v) return sqlite3_bind_null(st, col);
  encode(buf, v, count);
  return sqlite3_bind_blob(st, col, buf, (int)(8 * count), SQLITE_STATIC);
}

/* Bind all columns of the insert; stops at the first failing bind. */
static int bind_case(fpm_recorder *r, const fpm_case *c)
{
  sqlite3_stmt *st = r->insert;
  size_t n = (size_t)r->n, m = (size_t)r->m;
  static const double none = 0.0; /* m = 0: a zero-length, non-NULL c */
  const double *cv = c->c ? c->c : &none;
  int rc = sqlite3_bind_int64(st, 1, c->iteration);
  if (!rc) rc = bind_vec(st, 2, r->xb, c->x, n);
  if (!rc) rc = sqlite3_bind_text(st, 3, to_json(r, c->x, n), -1, SQLITE_TRANSIENT);
  if (!rc) rc = sqlite3_bind_double(st, 4, c->f);
  if (!rc) rc = bind_vec(st, 5, r->cb, cv, m);
  if (!rc) rc = sqlite3_bind_text(st, 6, to_json(r, cv, m), -1, SQLITE_TRANSIENT);
  if (!rc) rc = bind_vec(st, 7, r->gb, c->grad, n);
  if (!rc) rc = bind_vec(st, 8, r->jb, c->cjac, m * n);
  if (!rc) rc = sqlite3_bind_double(st, 9, c->grad_norm);
  if (!rc) rc = sqlite3_bind_double(st, 10, max_violation(cv, r->m));
  if (!rc) rc = sqlite3_bind_double(st, 11, c->wall_s);
  if (!rc) rc = sqlite3_bind_int(st, 12, c->status);
  if (!rc)
    rc =
      c->note ? sqlite3_bind_text(st, 13, c->note, -1, SQLITE_STATIC) : sqlite3_bind_null(st, 13);
  if (!rc)
    rc = sqlite3_bind_int64(st, 14,
                            row_checksum(c->iteration, r->xb, 8 * n, c->f, r->cb, 8 * m,
                                         c->grad ? r->gb : NULL, 8 * n, c->cjac ? r->jb : NULL,
                                         8 * m * n, c->status));
  return rc;
}

static fpm_status check_case(const fpm_recorder *r, const fpm_case *c, fpm_error *err)
{
  if (!c || !c->x || c->n != r->n || c->m != r->m || (r->m > 0 && !c->c))
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0,
                         "case database '%s': case with n = %d, m = %d (or without x / c) "
                         "in a study of n = %d, m = %d",
                         r->path, c ? c->n : -1, c ? c->m : -1, r->n, r->m);
  return FPM_OK;
}

fpm_status fpm_recorder_store(fpm_recorder *r, const fpm_case *c, fpm_error *err)
{
  if (!r) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_recorder_store: no recorder");
  fpm_status s = check_case(r, c, err);
  if (s) return s;
  int rc = step_done(r->begin);
  if (rc != SQLITE_OK) return rec_fail(r, rc, "begin storing a case", err);
  rc = bind_case(r, c);
  if (rc == SQLITE_OK) rc = step_done(r->insert);
  if (rc == SQLITE_OK && c->scenarios &&
      (rc = sqlite3_bind_text(r->insert_sc, 1, c->scenarios, -1, SQLITE_STATIC)) == SQLITE_OK)
    rc = step_done(r->insert_sc);
  if (rc == SQLITE_OK) r->last_stored = (long)sqlite3_last_insert_rowid(r->db);
  if (rc != SQLITE_OK)
    s = rec_fail(r, rc, "store a case", err);
  else if ((rc = step_done(r->commit)) != SQLITE_OK)
    s = rec_fail(r, rc, "commit a case", err);
  sqlite3_clear_bindings(r->insert);
  sqlite3_clear_bindings(r->insert_sc);
  /* The message is formatted before the rollback overwrites errmsg. */
  if (s && sqlite3_get_autocommit(r->db) == 0) step_done(r->rollback);
  return s;
}

/* ---- lookup ------------------------------------------------------------ */

/* Copy a BLOB column of COUNT doubles into out (if non-NULL), checking its
 * size: a wrong size means a damaged or foreign file, not a miss. */
static fpm_status read_vec(fpm_recorder *r, int col, double *out, size_t count, const char *name,
                           fpm_error *err)
{
  sqlite3_stmt *st = r->lookup;
  const unsigned char *p = sqlite3_column_blob(st, col);
  size_t bytes = (size_t)sqlite3_column_bytes(st, col);
  if (bytes != 8 * count || (count > 0 && !p))
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "case database '%s': case %lld has a '%s' of %zu bytes, expected %zu",
                         r->path, (long long)sqlite3_column_int64(st, 5), name, bytes, 8 * count);
  for (size_t k = 0; out && k < count; k++)
    out[k] = get_f64(p + 8 * k);
  return FPM_OK;
}

/* "row N (evaluation K)" of the found row, for messages. */
static fpm_status damaged(fpm_recorder *r, const char *why, fpm_error *err)
{
  sqlite3_stmt *st = r->lookup;
  return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                       "case database '%s': row %lld (evaluation %lld) %s: the database is "
                       "damaged or was edited; it cannot be replayed (start the study afresh "
                       "in another directory)",
                       r->path, (long long)sqlite3_column_int64(st, 5),
                       (long long)sqlite3_column_int64(st, 6), why);
}

/* The found row is what was stored: its status is one the recorder
 * writes, and its checksum matches its values (the x of the lookup
 * included, still encoded in r->xb). */
static fpm_status check_row(fpm_recorder *r, fpm_error *err)
{
  sqlite3_stmt *st = r->lookup;
  size_t n = (size_t)r->n, m = (size_t)r->m;
  int status = sqlite3_column_int(st, 4);
  if (sqlite3_column_type(st, 4) != SQLITE_INTEGER ||
      (status != FPM_CASE_OK && status != FPM_CASE_FAILED))
    return damaged(r, "has an unknown status", err);
  if (sqlite3_column_type(st, 7) != SQLITE_INTEGER) return damaged(r, "has no checksum", err);
  const unsigned char *g = sqlite3_column_blob(st, 2), *j = sqlite3_column_blob(st, 3);
  size_t gb = (size_t)sqlite3_column_bytes(st, 2), jb = (size_t)sqlite3_column_bytes(st, 3);
  if ((g && gb != 8 * n) || (j && jb != 8 * m * n) || (size_t)sqlite3_column_bytes(st, 1) != 8 * m)
    return damaged(r, "has vectors of the wrong size", err);
  if (!g && sqlite3_column_type(st, 2) != SQLITE_NULL) g = (const unsigned char *)"";
  if (!j && sqlite3_column_type(st, 3) != SQLITE_NULL) j = (const unsigned char *)"";
  double f = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
  int64_t sum = row_checksum(sqlite3_column_int64(st, 6), r->xb, 8 * n, f,
                             sqlite3_column_blob(st, 1), 8 * m, g, gb, j, jb, status);
  if (sum != sqlite3_column_int64(st, 7)) return damaged(r, "does not match its checksum", err);
  return FPM_OK;
}

static fpm_status read_row(fpm_recorder *r, int need_grad, double *f, double *c, double *grad,
                           double *cjac, int *status, fpm_error *err)
{
  sqlite3_stmt *st = r->lookup;
  size_t n = (size_t)r->n, m = (size_t)r->m;
  fpm_status s = check_row(r, err);
  if (!s) s = read_vec(r, 1, c, m, "c", err);
  if (!s && need_grad) s = read_vec(r, 2, grad, n, "grad", err);
  if (!s && need_grad && m > 0) s = read_vec(r, 3, cjac, m * n, "cjac", err);
  if (s) return s;
  /* SQLite keeps a NaN objective as NULL. */
  if (f) *f = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
  if (status) *status = sqlite3_column_int(st, 4);
  return FPM_OK;
}

fpm_status fpm_recorder_lookup(fpm_recorder *r, const double *x, int need_grad, int *found,
                               double *f, double *c, double *grad, double *cjac, int *status,
                               fpm_error *err)
{
  if (!r || !x || !found)
    return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_recorder_lookup: bad argument");
  sqlite3_stmt *st = r->lookup;
  fpm_status s = FPM_OK;
  *found = 0;
  int rc = bind_vec(st, 1, r->xb, x, (size_t)r->n);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int(st, 2, need_grad != 0);
  if (rc == SQLITE_OK) rc = sqlite3_bind_int(st, 3, r->m);
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  if (rc == SQLITE_ROW) {
    s = read_row(r, need_grad, f, c, grad, cjac, status, err);
    *found = s == FPM_OK;
    r->last_id = *found ? (long)sqlite3_column_int64(st, 5) : 0;
  } else if (rc != SQLITE_DONE) {
    s = rec_fail(r, rc, "look up a case", err);
  }
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  return s;
}

long fpm_recorder_count(fpm_recorder *r)
{
  long out = -1;
  if (r && sqlite3_step(r->count) == SQLITE_ROW) out = (long)sqlite3_column_int64(r->count, 0);
  if (r) sqlite3_reset(r->count);
  return out;
}

/* ---- reading a recorded study without opening it for recording --------- */

/* Open PATH to read it.  Read-write when allowed although nothing is
 * written: the last connection to a WAL database removes its -wal and -shm
 * files on close, and a read-only one cannot, leaving them behind. */
static int open_reader(const char *path, sqlite3 **db)
{
  int rc = sqlite3_open_v2(path, db, SQLITE_OPEN_READWRITE, NULL);
  if (rc != SQLITE_OK) {
    sqlite3_close(*db);
    *db = NULL;
    rc = sqlite3_open_v2(path, db, SQLITE_OPEN_READONLY, NULL);
  }
  return rc;
}

fpm_status fpm_recorder_read_meta(const char *path, const char *key, char **value, fpm_error *err)
{
  sqlite3 *db = NULL;
  sqlite3_stmt *st = NULL;
  struct stat sb;
  *value = NULL;
  if (stat(path, &sb) != 0)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot resume: '%s' %s (%s)", path,
                         errno == ENOENT || errno == ENOTDIR ? "does not exist" : "is unreadable",
                         strerror(errno));
  if (check_regular(path, err) != FPM_OK) return FPM_ERR_IO;
  if (sb.st_size == 0)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                         "cannot resume: '%s' is empty (the run stopped before its first "
                         "record): start the study again into that directory",
                         path);
  int rc = open_reader(path, &db);
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = ?1", -1, &st, NULL);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(st, 1, key, -1, SQLITE_STATIC);
  if (rc == SQLITE_OK && (rc = sqlite3_step(st)) == SQLITE_ROW) {
    const unsigned char *v = sqlite3_column_text(st, 0);
    *value = v ? strdup((const char *)v) : NULL;
    rc = SQLITE_OK;
  } else if (rc == SQLITE_DONE) {
    rc = SQLITE_OK;
  }
  fpm_status s = FPM_OK;
  if (rc != SQLITE_OK)
    s = fpm_error_set(err, FPM_ERR_IO, -1, 0, "'%s' is not a flexpm case database (SQLite: %s)",
                      path, db ? sqlite3_errmsg(db) : "out of memory");
  sqlite3_finalize(st);
  sqlite3_close(db);
  return s;
}

/* ---- history ------------------------------------------------------------- */

/* A row of the history query (f, c, status, _, x, grad, cjac, iteration,
 * checksum) is what was stored. */
static int history_row_ok(sqlite3_stmt *st)
{
  int status = sqlite3_column_int(st, 2);
  if (sqlite3_column_type(st, 2) != SQLITE_INTEGER ||
      (status != FPM_CASE_OK && status != FPM_CASE_FAILED) ||
      sqlite3_column_type(st, 8) != SQLITE_INTEGER)
    return 0;
  const unsigned char *g = sqlite3_column_blob(st, 5), *j = sqlite3_column_blob(st, 6);
  if (!g && sqlite3_column_type(st, 5) != SQLITE_NULL) g = (const unsigned char *)"";
  if (!j && sqlite3_column_type(st, 6) != SQLITE_NULL) j = (const unsigned char *)"";
  double f = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
  int64_t sum = row_checksum(
    sqlite3_column_int64(st, 7), sqlite3_column_blob(st, 4), (size_t)sqlite3_column_bytes(st, 4), f,
    sqlite3_column_blob(st, 1), (size_t)sqlite3_column_bytes(st, 1), g,
    (size_t)sqlite3_column_bytes(st, 5), j, (size_t)sqlite3_column_bytes(st, 6), status);
  return sum == sqlite3_column_int64(st, 8);
}

static fpm_status history_rows(sqlite3 *db, const char *path, fpm_recorder_history *h,
                               fpm_error *err)
{
  sqlite3_stmt *st = NULL;
  long cap = 0;
  int rc = sqlite3_prepare_v2(db,
                              "SELECT f, c, status, max_violation, x, grad, cjac, iteration,"
                              " checksum, id FROM cases ORDER BY iteration, id",
                              -1, &st, NULL);
  while (rc == SQLITE_OK || rc == SQLITE_ROW) {
    if ((rc = sqlite3_step(st)) != SQLITE_ROW) break;
    const unsigned char *p = sqlite3_column_blob(st, 1);
    int bytes = sqlite3_column_bytes(st, 1);
    if (h->n == 0) h->m = bytes / 8;
    if (bytes != 8 * h->m || (h->m > 0 && !p)) {
      sqlite3_finalize(st);
      return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                           "case database '%s': case %ld has %d bytes of "
                           "constraints, expected %d",
                           path, h->n + 1, bytes, 8 * h->m);
    }
    if (!history_row_ok(st)) {
      long long id = sqlite3_column_int64(st, 9);
      sqlite3_finalize(st);
      return fpm_error_set(err, FPM_ERR_CONFIG, -1, 0,
                           "case database '%s': row %lld does not match its checksum or has an "
                           "unknown status: the database is damaged or was edited",
                           path, id);
    }
    if (h->n == cap) {
      cap = cap ? 2 * cap : 256;
      double *f = realloc(h->f, (size_t)cap * sizeof *f);
      if (f) h->f = f;
      double *c = f ? realloc(h->c, (size_t)cap * (size_t)(h->m + 1) * sizeof *c) : NULL;
      if (c) h->c = c;
      double *v = c ? realloc(h->viol, (size_t)cap * sizeof *v) : NULL;
      if (v) h->viol = v;
      int *s = v ? realloc(h->status, (size_t)cap * sizeof *s) : NULL;
      if (s) h->status = s;
      if (!s) {
        sqlite3_finalize(st);
        return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
      }
    }
    /* A NULL f (a failed point) reads back as NaN. */
    h->f[h->n] = sqlite3_column_type(st, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 0);
    for (int j = 0; j < h->m; j++)
      h->c[(size_t)h->n * h->m + j] = get_f64(p + 8 * j);
    h->status[h->n] = sqlite3_column_int(st, 2);
    h->viol[h->n] = sqlite3_column_type(st, 3) == SQLITE_NULL ? NAN : sqlite3_column_double(st, 3);
    h->n++;
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "'%s' is not a flexpm case database (SQLite: %s)",
                         path, sqlite3_errmsg(db));
  return FPM_OK;
}

fpm_status fpm_recorder_read_history(const char *path, fpm_recorder_history *h, fpm_error *err)
{
  sqlite3 *db = NULL;
  memset(h, 0, sizeof *h);
  if (check_regular(path, err) != FPM_OK) return FPM_ERR_IO;
  int rc = open_reader(path, &db);
  fpm_status s = rc == SQLITE_OK ? history_rows(db, path, h, err)
                                 : fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot open '%s': %s",
                                                 path, db ? sqlite3_errmsg(db) : "out of memory");
  sqlite3_close(db);
  if (s) fpm_recorder_history_free(h);
  return s;
}

void fpm_recorder_history_free(fpm_recorder_history *h)
{
  free(h->f);
  free(h->c);
  free(h->viol);
  free(h->status);
  memset(h, 0, sizeof *h);
}

long fpm_recorder_last_row(const fpm_recorder *r)
{
  return r ? r->last_id : 0;
}

long fpm_recorder_last_stored(const fpm_recorder *r)
{
  return r ? r->last_stored : 0;
}

/* ---- renumbering ----------------------------------------------------------- */

/* Row id's new iteration and checksum; SQLITE_OK or an SQLite code. */
static int renumber_row(sqlite3_stmt *get, sqlite3_stmt *set, long id, long iteration)
{
  int rc = sqlite3_bind_int64(get, 1, id);
  if (rc == SQLITE_OK && (rc = sqlite3_step(get)) == SQLITE_ROW &&
      sqlite3_column_int64(get, 6) == iteration) {
    rc = SQLITE_OK; /* numbered so already */
  } else if (rc == SQLITE_ROW) {
    const unsigned char *g = sqlite3_column_blob(get, 3), *j = sqlite3_column_blob(get, 4);
    if (!g && sqlite3_column_type(get, 3) != SQLITE_NULL) g = (const unsigned char *)"";
    if (!j && sqlite3_column_type(get, 4) != SQLITE_NULL) j = (const unsigned char *)"";
    double f = sqlite3_column_type(get, 1) == SQLITE_NULL ? NAN : sqlite3_column_double(get, 1);
    int64_t sum =
      row_checksum(iteration, sqlite3_column_blob(get, 0), (size_t)sqlite3_column_bytes(get, 0), f,
                   sqlite3_column_blob(get, 2), (size_t)sqlite3_column_bytes(get, 2), g,
                   (size_t)sqlite3_column_bytes(get, 3), j, (size_t)sqlite3_column_bytes(get, 4),
                   sqlite3_column_int64(get, 5));
    rc = sqlite3_bind_int64(set, 1, iteration);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(set, 2, sum);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(set, 3, id);
    if (rc == SQLITE_OK) rc = step_done(set);
  } else if (rc == SQLITE_DONE) {
    rc = SQLITE_NOTFOUND;
  }
  sqlite3_reset(get);
  return rc;
}

fpm_status fpm_recorder_renumber(fpm_recorder *r, const long *ids, const long *iterations, long n,
                                 fpm_error *err)
{
  sqlite3_stmt *get = NULL, *set = NULL;
  if (!r) return fpm_error_set(err, FPM_ERR_ARG, -1, 0, "fpm_recorder_renumber: no recorder");
  int rc = sqlite3_prepare_v2(
    r->db, "SELECT x, f, c, grad, cjac, status, iteration FROM cases WHERE id = ?1", -1, &get,
    NULL);
  if (rc == SQLITE_OK)
    rc = sqlite3_prepare_v2(r->db, "UPDATE cases SET iteration = ?1, checksum = ?2 WHERE id = ?3",
                            -1, &set, NULL);
  if (rc == SQLITE_OK) rc = step_done(r->begin);
  for (long k = 0; rc == SQLITE_OK && k < n; k++)
    rc = renumber_row(get, set, ids[k], iterations[k]);
  fpm_status s = FPM_OK;
  if (rc != SQLITE_OK)
    s = rec_fail(r, rc, "renumber the cases", err);
  else if ((rc = step_done(r->commit)) != SQLITE_OK)
    s = rec_fail(r, rc, "commit the renumbered cases", err);
  if (s && sqlite3_get_autocommit(r->db) == 0) step_done(r->rollback);
  sqlite3_finalize(get);
  sqlite3_finalize(set);
  return s;
}
