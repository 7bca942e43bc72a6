/* trace.c — trajectories for the reports (trace.h). */
#include "trace.h"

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

/* Split the header line (modified in place) at commas. */
static int split(char *line, char **field, int max)
{
  int n = 0;
  for (char *p = line; n < max;) {
    field[n++] = p;
    char *c = strchr(p, ',');
    if (!c) break;
    *c = '\0';
    p = c + 1;
  }
  return n;
}

static fpm_status read_rows(FILE *f, const char *path, fpm_trace *t, char *line, size_t size,
                            fpm_error *err)
{
  size_t cap = 0;
  for (int lineno = 2; fgets(line, (int)size, f); lineno++) {
    if ((size_t)(t->nrows + 1) * (size_t)t->ncols > cap) {
      cap = cap ? 2 * cap : (size_t)t->ncols * 1024;
      double *v = realloc(t->v, cap * sizeof *v);
      if (!v) return nomem(err);
      t->v = v;
    }
    char *p = line;
    for (int c = 0; c < t->ncols; c++) {
      char *end;
      errno = 0;
      double x = strtod(p, &end);
      if (end == p || errno == ERANGE || (*end != ',' && *end != '\n' && *end != '\0'))
        return fpm_error_set(err, FPM_ERR_IO, -1, 0, "%s:%d: column %d ('%s'): expected a number",
                             path, lineno, c + 1, t->name[c]);
      t->v[(size_t)t->nrows * t->ncols + c] = x;
      p = *end == ',' ? end + 1 : end;
    }
    t->nrows++;
  }
  return t->nrows > 0 ? FPM_OK
                      : fpm_error_set(err, FPM_ERR_IO, -1, 0, "%s: no rows after the header", path);
}

fpm_status fpm_trace_read_csv(const char *path, fpm_trace *t, fpm_error *err)
{
  static char line[1 << 16];
  char *field[1024];
  memset(t, 0, sizeof *t);
  FILE *f = fopen(path, "r");
  if (!f) return fpm_error_set(err, FPM_ERR_IO, -1, 0, "cannot read '%s': %s", path, strerror(errno));
  fpm_status st = FPM_OK;
  if (!fgets(line, sizeof line, f)) {
    st = fpm_error_set(err, FPM_ERR_IO, -1, 0, "%s: empty file", path);
  } else {
    line[strcspn(line, "\r\n")] = '\0';
    int n = split(line, field, 1024);
    st = set_names(t, n, (const char *const *)field, err);
  }
  if (st == FPM_OK) st = read_rows(f, path, t, line, sizeof line, err);
  fclose(f);
  if (st) fpm_trace_free(t);
  return st;
}

fpm_status fpm_trace_from_sim(const fpm_sim *s, fpm_trace *t, fpm_error *err)
{
  const char *names[1024];
  memset(t, 0, sizeof *t);
  int nc = fpm_sim_ncols(s), nr = fpm_sim_nrows(s);
  if (nc > 1024) nc = 1024;
  for (int c = 0; c < nc; c++) names[c] = fpm_sim_colname(s, c);
  fpm_status st = set_names(t, nc, names, err);
  if (st == FPM_OK && !(t->v = malloc((size_t)nr * (size_t)nc * sizeof *t->v))) st = nomem(err);
  if (st) {
    fpm_trace_free(t);
    return st;
  }
  for (int k = 0; k < nr; k++) memcpy(t->v + (size_t)k * nc, fpm_sim_row(s, k), (size_t)nc * sizeof(double));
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
  if (st == FPM_OK) st = fpm_sim_run(s, err);
  if (st == FPM_OK) st = fpm_trace_from_sim(s, t, err);
  fpm_sim_free(s);
  fpm_model_free(m);
  return st;
}

void fpm_trace_free(fpm_trace *t)
{
  for (int c = 0; t->name && c < t->ncols; c++) free(t->name[c]);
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
  for (int k = 0; k < t->nrows; k++) out[k] = scale * t->v[(size_t)k * t->ncols + c];
}
