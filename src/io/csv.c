/* csv.c — writing and reading the CSV of flexpm's result files
 * (flexpm/csv.h): a byte-at-a-time RFC 4180 state machine, so that a
 * field or a line has no length limit and every fault has a row, a column
 * and a reason. */
#include "flexpm/csv.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "flexpm/files.h"

void fpm_csv_put_field(FILE *f, const char *s)
{
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
  }
  fputc('"', f);
}

/* ---- the parser ------------------------------------------------------------ */

typedef struct {
  const char *path;
  fpm_error *err;
  char *buf; /* the record's fields, NUL-separated */
  size_t len, cap;
  size_t start[FPM_CSV_MAX_FIELDS];
  int nfield, ncols, row;
  char *field[FPM_CSV_MAX_FIELDS];
} parser;

static fpm_status fault(parser *P, const char *why)
{
  return fpm_error_set(P->err, FPM_ERR_IO, -1, 0, "%s: row %d, column %d: %s", P->path, P->row,
                       P->nfield + 1, why);
}

static fpm_status put(parser *P, char c)
{
  if (P->len == P->cap) {
    size_t cap = P->cap ? 2 * P->cap : 4096;
    char *b = realloc(P->buf, cap);
    if (!b) return fpm_error_set(P->err, FPM_ERR_NOMEM, -1, 0, "out of memory reading %s", P->path);
    P->buf = b;
    P->cap = cap;
  }
  P->buf[P->len++] = c;
  return FPM_OK;
}

static fpm_status end_field(parser *P)
{
  if (P->nfield == FPM_CSV_MAX_FIELDS) return fault(P, "more fields than flexpm writes");
  fpm_status st = put(P, '\0');
  if (st == FPM_OK) P->nfield++;
  if (st == FPM_OK && P->nfield < FPM_CSV_MAX_FIELDS) P->start[P->nfield] = P->len;
  return st;
}

static fpm_status end_record(parser *P, fpm_csv_row_fn fn, void *ud)
{
  fpm_status st = end_field(P);
  if (st) return st;
  if (P->row == 1) P->ncols = P->nfield;
  if (P->nfield != P->ncols) {
    char why[96];
    snprintf(why, sizeof why, "%d fields, the header has %d", P->nfield, P->ncols);
    P->nfield--; /* name the last column of the record */
    return fault(P, why);
  }
  for (int k = 0; k < P->nfield; k++)
    P->field[k] = P->buf + P->start[k];
  st = fn(P->row, P->nfield, P->field, ud, P->err);
  P->row++;
  P->len = 0;
  P->nfield = 0;
  P->start[0] = 0;
  return st;
}

enum { FIELD_START, PLAIN, QUOTED, QUOTE_IN_QUOTED, AFTER_CR };

/* One byte C (EOF at the end) in state *S. */
static fpm_status step(parser *P, int *s, int c, fpm_csv_row_fn fn, void *ud)
{
  if (c == '\0') return fault(P, "a NUL byte (not a text file)");
  switch (*s) {
  case AFTER_CR:
    if (c != '\n') return fault(P, "a carriage return not followed by a line feed");
    *s = FIELD_START;
    return end_record(P, fn, ud);
  case QUOTED:
    if (c == EOF) return fault(P, "the file ends inside a quoted field (unclosed quote)");
    if (c == '"')
      *s = QUOTE_IN_QUOTED;
    else
      return put(P, (char)c);
    return FPM_OK;
  case QUOTE_IN_QUOTED:
    if (c == '"') {
      *s = QUOTED;
      return put(P, '"');
    }
    if (c != ',' && c != '\n' && c != '\r' && c != EOF)
      return fault(P, "a character after the closing quote of a field");
    break; /* the field ended: handle C as after a plain field */
  case FIELD_START:
    if (c == '"') {
      *s = QUOTED;
      return FPM_OK;
    }
    break;
  default:
    if (c == '"') return fault(P, "a quote inside an unquoted field");
    break;
  }
  if (c == ',') {
    *s = FIELD_START;
    return end_field(P);
  }
  if (c == '\n' || c == EOF) {
    *s = FIELD_START;
    return end_record(P, fn, ud);
  }
  if (c == '\r') {
    *s = AFTER_CR;
    return FPM_OK;
  }
  *s = PLAIN;
  return put(P, (char)c);
}

fpm_status fpm_csv_parse(const char *path, fpm_csv_row_fn fn, void *ud, fpm_error *err)
{
  FILE *f = NULL;
  int e = fpm_file_open_read(path, &f);
  if (e)
    return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot read '%s': %s", path,
                         fpm_file_strerror(e));
  parser P = {.path = path, .err = err, .row = 1};
  fpm_status st = FPM_OK;
  int s = FIELD_START, c = 0, any = 0;
  while (st == FPM_OK && (c = getc(f)) != EOF) {
    any = 1;
    st = step(&P, &s, c, fn, ud);
  }
  if (st == FPM_OK && ferror(f))
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot read '%s': %s", path, strerror(errno));
  else if (st == FPM_OK && !any)
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "%s: empty file", path);
  else if (st == FPM_OK && (s != FIELD_START || P.len > 0 || P.nfield > 0))
    st = step(&P, &s, EOF, fn, ud); /* a last record without a line break */
  fclose(f);
  free(P.buf);
  return st;
}

/* ---- the whole table --------------------------------------------------------- */

static fpm_status keep_row(int row, int n, char *const *field, void *ud, fpm_error *err)
{
  fpm_csv *t = ud;
  size_t at = (size_t)(row - 1) * (size_t)n;
  char **cell = realloc(t->cell, (at + (size_t)n) * sizeof *cell);
  if (!cell) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory reading a CSV file");
  t->cell = cell;
  t->ncols = n;
  for (int k = 0; k < n; k++) {
    size_t len = strlen(field[k]) + 1;
    if (!(cell[at + (size_t)k] = malloc(len))) {
      t->nrows = row - 2; /* free what is complete */
      for (int j = 0; j < k; j++)
        free(cell[at + (size_t)j]);
      return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory reading a CSV file");
    }
    memcpy(cell[at + (size_t)k], field[k], len);
  }
  t->nrows = row - 1;
  return FPM_OK;
}

fpm_status fpm_csv_read(const char *path, fpm_csv *t, fpm_error *err)
{
  memset(t, 0, sizeof *t);
  t->nrows = -1;
  fpm_status st = fpm_csv_parse(path, keep_row, t, err);
  if (st) fpm_csv_free(t);
  return st;
}

void fpm_csv_free(fpm_csv *t)
{
  for (long i = 0; t->cell && i < (long)(t->nrows + 1) * t->ncols; i++)
    free(t->cell[i]);
  free(t->cell);
  memset(t, 0, sizeof *t);
}

const char *fpm_csv_cell(const fpm_csv *t, int row, int col)
{
  if (row < 0 || row > t->nrows || col < 0 || col >= t->ncols) return "";
  return t->cell[(long)row * t->ncols + col];
}

int fpm_csv_col(const fpm_csv *t, const char *name)
{
  for (int c = 0; t->nrows >= 0 && c < t->ncols; c++)
    if (strcmp(t->cell[c], name) == 0) return c;
  return -1;
}
