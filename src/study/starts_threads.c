/* starts_threads.c — the starts of a multistart study on the threads of one
 * process (starts_threads.h).
 *
 * The optimizer layer runs the starts (fpm_optimize_threads, src/opt/
 * threads.c), each thread with its own evaluator (run.c makes them); the
 * result files are the one-thread run's.  study.db records every
 * evaluation as it arrives, so that an interrupted study resumes from all
 * of them; its iterations are then renumbered in the order a serial run
 * makes them (start by start), so that the history a report draws, and
 * study.db itself but for its row ids and times, do not depend on which
 * thread was faster.  The optimizations then make their output samples on
 * their own thread unless the process has a CPU for each of those too.
 */
#include "starts_threads.h"

#include <stdlib.h>
#include <string.h>

#include "flexpm/cpus.h"
#include "flexpm/opt.h"

int fpm_starts_threads_wanted(const fpm_study *st, int ranks)
{
  const fpm_opt_settings *s = fpm_study_optimizer(st);
  if (ranks > 1 || s->multistart < 2 || fpm_study_ncases(st) > 1 ||
      !fpm_opt_reentrant(s->algorithm))
    return 1;
  return fpm_cpus_threads(s->multistart);
}

typedef struct {
  int k;
  long seq, row;
  long it; /* (apply) its serial number */
} entry;

struct fpm_start_order {
  entry *e;
  long n, cap;
};

fpm_start_order *fpm_start_order_new(void)
{
  return calloc(1, sizeof(fpm_start_order));
}

void fpm_start_order_free(fpm_start_order *o)
{
  if (!o) return;
  free(o->e);
  free(o);
}

int fpm_start_order_add(fpm_start_order *o, int k, long seq, long row)
{
  if (o->n == o->cap) {
    long cap = o->cap ? 2 * o->cap : 256;
    entry *e = realloc(o->e, (size_t)cap * sizeof *e);
    if (!e) return -1;
    o->e = e;
    o->cap = cap;
  }
  o->e[o->n++] = (entry){k, seq, row, 0};
  return 0;
}

static int by_start(const void *a, const void *b)
{
  const entry *x = a, *y = b;
  if (x->k != y->k) return x->k < y->k ? -1 : 1;
  return (x->seq > y->seq) - (x->seq < y->seq);
}

static int by_row(const void *a, const void *b)
{
  const entry *x = a, *y = b;
  if (x->row != y->row) return x->row < y->row ? -1 : 1;
  return (x->it > y->it) - (x->it < y->it);
}

fpm_status fpm_start_order_apply(const fpm_start_order *o, long first, fpm_recorder *rec,
                                 fpm_error *err)
{
  size_t cap = (size_t)(o->n ? o->n : 1);
  entry *e = malloc(cap * sizeof *e);
  long *ids = malloc(cap * sizeof *ids), *its = malloc(cap * sizeof *its), n = 0;
  fpm_status s = FPM_OK;
  if (!e || !ids || !its) {
    s = fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  } else {
    memcpy(e, o->e, (size_t)o->n * sizeof *e);
    qsort(e, (size_t)o->n, sizeof *e, by_start);
    for (long i = 0; i < o->n; i++)
      e[i].it = first + i;
    qsort(e, (size_t)o->n, sizeof *e, by_row); /* each row's first number first */
    for (long i = 0; i < o->n; i++)
      if (e[i].row > 0 && (i == 0 || e[i].row != e[i - 1].row)) {
        ids[n] = e[i].row;
        its[n++] = e[i].it;
      }
    s = fpm_recorder_renumber(rec, ids, its, n, err);
  }
  free(e);
  free(ids);
  free(its);
  return s;
}
