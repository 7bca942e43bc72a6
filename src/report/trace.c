/* trace.c — trajectories for the reports (trace.h). */
#include "trace.h"

#include "flexpm/csv.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fpm_status nomem(fpm_error *err)
{
  return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "report: out of memory");
}

static fpm_status set_names(fpm_trace *t, int ncols, const char *const *names, fpm_error *err)
{
  t->ncols = ncols;
  t->name = calloc((size_t)ncols, sizeof *t->name);
  if (!t->name) return nomem(err);
  for (int c = 0; c < ncols; c++) {
    size_t n = strlen(names[c]) + 1;
    if (!(t->name[c] = malloc(n))) return nomem(err);
    memcpy(t->name[c], names[c], n);
  }
  return FPM_OK;
}

/* trajectory.csv through the CSV parser: the header names the columns,
 * every later field must be a number. */
typedef struct {
  fpm_trace *t;
  const char *path;
  size_t cap;
} csv_reader;

static fpm_status trace_row(int row, int n, char *const *field, void *ud, fpm_error *err)
{
  csv_reader *R = ud;
  fpm_trace *t = R->t;
  if (row == 1) return set_names(t, n, (const char *const *)field, err);
  if ((size_t)(t->nrows + 1) * (size_t)t->ncols > R->cap) {
    R->cap = R->cap ? 2 * R->cap : (size_t)t->ncols * 1024;
    double *v = realloc(t->v, R->cap * sizeof *v);
    if (!v) return nomem(err);
    t->v = v;
  }
  for (int c = 0; c < n; c++) {
    char *end;
    errno = 0;
    double x = strtod(field[c], &end);
    if (end == field[c] || *end != '\0' || errno == ERANGE)
      return fpm_error_set(err, FPM_ERR_IO, -1, 0,
                           "%s: row %d, column %d ('%s'): expected a number", R->path, row, c + 1,
                           t->name[c]);
    t->v[(size_t)t->nrows * t->ncols + c] = x;
  }
  t->nrows++;
  return FPM_OK;
}

fpm_status fpm_trace_read_csv(const char *path, fpm_trace *t, fpm_error *err)
{
  memset(t, 0, sizeof *t);
  csv_reader R = {t, path, 0};
  fpm_status st = fpm_csv_parse(path, trace_row, &R, err);
  if (st == FPM_OK && t->nrows == 0)
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "%s: no rows after the header", path);
  if (st) fpm_trace_free(t);
  return st;
}

fpm_status fpm_trace_from_sim(const fpm_sim *s, fpm_trace *t, fpm_error *err)
{
  memset(t, 0, sizeof *t);
  int nc = fpm_sim_ncols(s), nr = fpm_sim_nrows(s);
  const char **names = malloc((size_t)nc * sizeof *names);
  fpm_status st = names ? FPM_OK : nomem(err);
  for (int c = 0; names && c < nc; c++)
    names[c] = fpm_sim_colname(s, c);
  if (st == FPM_OK) st = set_names(t, nc, names, err);
  free(names);
  if (st == FPM_OK && !(t->v = malloc((size_t)nr * (size_t)nc * sizeof *t->v))) st = nomem(err);
  if (st) {
    fpm_trace_free(t);
    return st;
  }
  for (int k = 0; k < nr; k++)
    memcpy(t->v + (size_t)k * nc, fpm_sim_row(s, k), (size_t)nc * sizeof(double));
  t->summary = *fpm_sim_get_summary(s);
  t->has_summary = 1;
  t->nrows = nr;
  return FPM_OK;
}

fpm_status fpm_trace_simulate(const fpm_params *p, fpm_trace *t, fpm_error *err)
{
  fpm_model *m = NULL;
  fpm_sim *s = NULL;
  memset(t, 0, sizeof *t);
  fpm_status st = fpm_model_create(p, &m, err);
  if (st == FPM_OK) st = fpm_sim_create(m, &s, err);
  if (st == FPM_OK) fpm_sim_set_sample_thread(s, 1); /* where a second CPU is free */
  if (st == FPM_OK) st = fpm_sim_run(s, err);
  if (st == FPM_OK) st = fpm_trace_from_sim(s, t, err);
  fpm_sim_free(s);
  fpm_model_free(m);
  return st;
}

void fpm_trace_free(fpm_trace *t)
{
  for (int c = 0; t->name && c < t->ncols; c++)
    free(t->name[c]);
  free(t->name);
  free(t->v);
  memset(t, 0, sizeof *t);
}

int fpm_trace_col(const fpm_trace *t, const char *name)
{
  for (int c = 0; c < t->ncols; c++)
    if (strcmp(t->name[c], name) == 0) return c;
  return -1;
}

void fpm_trace_column(const fpm_trace *t, int c, double scale, double *out)
{
  for (int k = 0; k < t->nrows; k++)
    out[k] = scale * t->v[(size_t)k * t->ncols + c];
}
