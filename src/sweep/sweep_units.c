/* sweep_units.c — the units of work of a sweep (sweep_point.h): which
 * points are chained by warm starts, how sweep.segments cuts the chains,
 * the default number of segments for R ranks, and the cost model by which
 * a parallel run hands out the largest units first.
 *
 * Chaining.  A re-optimized sweep with warm_start: neighbour warm-starts
 * each point from the previous point's optimum along the last axis, if
 * that axis is numeric (a range, or values that are all numbers): there the
 * neighbour's optimum is close.  A categorical last axis (materials, names)
 * is not chained, nor is a Latin hypercube (consecutive samples are not
 * neighbours), nor the rigid case of a numeric axis: each of those points
 * starts from the study's own start, so its row is what the study alone
 * gives at that point (docs/sweeps.md#warm-starts-and-segments).
 *
 * Segments.  A chain of n points is cut into K contiguous runs (sizes
 * differ by at most one), each evaluated in order by one process and
 * warm-started from its own first point, which starts from the study's
 * start.  The units, hence the numbers, depend on K only, never on the
 * ranks, so a serial run with the same K writes the same bytes.
 */
#include <stdlib.h>
#include <string.h>

#include "sweep_impl.h"
#include "sweep_point.h"

/* ---- chains and segments ------------------------------------------------------ */

int fpm_sweep_chain_length(const fpm_sweep *sw)
{
  const fpm_sweep_axis *ax = &sw->ax[sw->naxes - 1];
  if (!sw->study_path || !sw->warm_start || sw->lhs || !ax->numeric) return 0;
  return ax->ncases - ax->rigid;
}

/* The fewest segments that spread the units evenly over the ranks: at
 * least one unit per rank and at least 90 % of the rounds full (9 chains on
 * 2 ranks stay whole; 1 chain on R ranks is cut into R runs).  One rank:
 * whole chains, the longest warm-started runs. */
int fpm_sweep_default_segments(const fpm_sweep *sw, int ranks)
{
  int n = fpm_sweep_chain_length(sw);
  if (n == 0 || ranks <= 1) return 1;
  long chains = sw->npoints / sw->ax[sw->naxes - 1].ncases;
  for (int k = 1; k < n; k++) {
    long units = chains * k, rounds = (units + ranks - 1) / ranks;
    if (units >= ranks && (double)units >= 0.9 * (double)ranks * (double)rounds) return k;
  }
  return n;
}

static void add_unit(fpm_sweep_plan *p, int first, int count)
{
  fpm_sweep_unit *u = &p->unit[p->nunits];
  u->first = first;
  u->count = count;
  for (int k = first; k < first + count; k++)
    p->unit_of[k] = p->nunits;
  p->nunits++;
}

/* ---- the cost model ---------------------------------------------------------------- */

/* A point's kind: rigid or flexible model, and plain, the first point of a
 * re-optimized unit (a cold start) or a warm-started one. */
static int point_kind(const fpm_sweep *sw, const fpm_sweep_plan *p, int k)
{
  int role = !sw->study_path ? 0 : k == p->unit[p->unit_of[k]].first ? 1 : 2;
  return 3 * sw->pt[k].rigid + role;
}

/* Priors, in seconds, measured on the 2-core machine of docs/performance.md
 * (a plain simulation of the 100 ms move; a re-optimization of the gains
 * study from its start and warm-started; the rigid model about 5 times
 * cheaper).  Only their ratios matter, and only until the run has measured
 * a point of that kind: each counts as one observation. */
static const double prior_s[FPM_SWEEP_KINDS] = {0.05, 1.5, 0.6, 0.01, 0.3, 0.12};

void fpm_sweep_costs_init(fpm_sweep_costs *c)
{
  for (int i = 0; i < FPM_SWEEP_KINDS; i++) {
    c->sum[i] = prior_s[i];
    c->n[i] = 1;
  }
}

void fpm_sweep_costs_add(fpm_sweep_costs *c, const fpm_sweep *sw, const fpm_sweep_plan *p,
                         const fpm_sweep_row *row)
{
  int i = point_kind(sw, p, row->k);
  c->sum[i] += row->wall_s;
  c->n[i]++;
}

double fpm_sweep_unit_cost(const fpm_sweep_plan *p, int u, const fpm_sweep_costs *c)
{
  double s = 0.0;
  for (int i = 0; i < FPM_SWEEP_KINDS; i++)
    s += p->unit[u].kinds[i] * c->sum[i] / c->n[i];
  return s;
}

/* Units with the same number of points of each kind form a class: its
 * units cost the same by the model, so the queue keeps one list per class
 * (in point order) and compares classes, not units. */
static int same_kinds(const fpm_sweep_unit *a, const fpm_sweep_unit *b)
{
  return memcmp(a->kinds, b->kinds, sizeof a->kinds) == 0;
}

static fpm_status make_classes(const fpm_sweep *sw, fpm_sweep_plan *p, fpm_error *err)
{
  p->order = malloc((size_t)p->nunits * sizeof *p->order);
  p->cls = malloc((size_t)p->nunits * sizeof *p->cls);
  if (!p->order || !p->cls) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  for (int u = 0; u < p->nunits; u++) {
    fpm_sweep_unit *un = &p->unit[u];
    for (int k = un->first; k < un->first + un->count; k++)
      un->kinds[point_kind(sw, p, k)]++;
    int c = 0;
    while (c < p->nclasses && !same_kinds(&p->unit[p->cls[c].first_unit], un))
      c++;
    if (c == p->nclasses) p->cls[p->nclasses++] = (fpm_sweep_class){.first_unit = u};
    un->cls = c;
    p->cls[c].count++;
  }
  /* order[]: the units of class 0, then class 1, ..., each in point order. */
  for (int c = 0, at = 0; c < p->nclasses; c++) {
    p->cls[c].start = at;
    at += p->cls[c].count;
    p->cls[c].count = 0;
  }
  for (int u = 0; u < p->nunits; u++) {
    fpm_sweep_class *c = &p->cls[p->unit[u].cls];
    p->order[c->start + c->count++] = u;
  }
  return FPM_OK;
}

/* ---- the plan -------------------------------------------------------------------- */

fpm_status fpm_sweep_plan_make(const fpm_sweep *sw, int ranks, fpm_sweep_plan *p, fpm_error *err)
{
  memset(p, 0, sizeof *p);
  int n = fpm_sweep_chain_length(sw);
  p->chained = n > 0;
  p->segments_given = sw->segments > 0;
  p->segments = !p->chained ? 0
    : sw->segments          ? sw->segments
                            : fpm_sweep_default_segments(sw, ranks);
  p->unit = calloc((size_t)sw->npoints, sizeof *p->unit);
  p->unit_of = malloc((size_t)sw->npoints * sizeof *p->unit_of);
  if (!p->unit || !p->unit_of) return fpm_error_set(err, FPM_ERR_NOMEM, -1, 0, "out of memory");
  if (!p->chained) {
    for (int k = 0; k < sw->npoints; k++)
      add_unit(p, k, 1);
  } else {
    const fpm_sweep_axis *ax = &sw->ax[sw->naxes - 1];
    int K = p->segments;
    for (int c0 = 0; c0 < sw->npoints; c0 += ax->ncases) {
      if (ax->rigid) add_unit(p, c0, 1);
      for (int j = 0, a = c0 + ax->rigid; j < K; j++)
        add_unit(p, a + (int)((long)n * j / K), (int)((long)n * (j + 1) / K - (long)n * j / K));
    }
  }
  return make_classes(sw, p, err);
}

void fpm_sweep_plan_free(fpm_sweep_plan *p)
{
  free(p->unit);
  free(p->unit_of);
  free(p->order);
  free(p->cls);
  memset(p, 0, sizeof *p);
}

/* ---- handing out the largest unit first --------------------------------------------- */

int fpm_sweep_plan_next(fpm_sweep_plan *p, const fpm_sweep_costs *c)
{
  int best = -1;
  double best_cost = 0.0;
  for (int i = 0; i < p->nclasses; i++) {
    fpm_sweep_class *cl = &p->cls[i];
    if (cl->taken == cl->count) continue;
    double cost = fpm_sweep_unit_cost(p, p->order[cl->start + cl->taken], c);
    if (best < 0 || cost > best_cost) {
      best = i;
      best_cost = cost;
    }
  }
  return best < 0 ? -1 : p->order[p->cls[best].start + p->cls[best].taken++];
}
