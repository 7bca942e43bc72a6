/* flexpm/csv.h — the CSV of flexpm's result files (trajectory.csv,
 * sensitivity.csv, sweep.csv): writing a field with RFC 4180 quoting, and
 * reading a file back with a real parser that names the row, the column
 * and the reason of any fault, so that a truncated or hand-edited file is
 * an error, never a crash.
 *
 * Grammar read (RFC 4180): records end at LF or CRLF; a field is either
 * plain (no comma, quote or line break) or quoted, with "" for a quote
 * inside; every record has as many fields as the header; a last record
 * without a line break is accepted.  Rows are numbered from 1 (the
 * header), columns from 1. */
#ifndef FLEXPM_CSV_H
#define FLEXPM_CSV_H

#include <stdio.h>

#include "flexpm/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Write S as one field: quoted (quotes doubled) when it holds a comma, a
 * quote or a line break; line breaks become spaces. */
void fpm_csv_put_field(FILE *f, const char *s);

/* Called for the header (row 1) and then every record: its N fields.
 * Return FPM_OK to go on, or a status (with err set) to stop. */
typedef fpm_status (*fpm_csv_row_fn)(int row, int n, char *const *field, void *ud, fpm_error *err);

/* Parse the file PATH record by record.  Errors (FPM_ERR_IO, with
 * "PATH: row R, column C: reason"): not a regular file, unreadable, empty,
 * an unclosed or stray quote, a record whose field count differs from the
 * header's, a NUL byte, more than FPM_CSV_MAX_FIELDS fields. */
#define FPM_CSV_MAX_FIELDS 4096
fpm_status fpm_csv_parse(const char *path, fpm_csv_row_fn row, void *ud, fpm_error *err);

/* A whole file as strings: cell(0, c) is the header. */
typedef struct {
  int ncols, nrows; /* nrows: records after the header */
  char **cell;      /* (nrows + 1) × ncols */
} fpm_csv;

fpm_status fpm_csv_read(const char *path, fpm_csv *t, fpm_error *err);
void fpm_csv_free(fpm_csv *t);
/* Cell of record ROW (0 = header, 1 … nrows) and column COL (0-based), or
 * "" outside the table. */
const char *fpm_csv_cell(const fpm_csv *t, int row, int col);
/* 0-based column of header NAME, or −1. */
int fpm_csv_col(const fpm_csv *t, const char *name);

#ifdef __cplusplus
}
#endif
#endif
