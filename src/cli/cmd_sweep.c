/* cmd_sweep.c — `flexpm sweep`: simulate a sweep of config values (and
 * re-optimize a study at each point), recording every point, serially or
 * over MPI ranks.  Ctrl-C stops after the point in progress and writes the
 * points done so far. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "flexpm/cpus.h"
#include "flexpm/sweep.h"

static const char usage[] =
  "flexpm sweep SWEEP [--set section.key=value ...] [-o DIR] [--quiet] [--no-report]";

static const char help[] =
  "Simulate the move at every point of the sweep SWEEP (a file with a `sweep:`\n"
  "section naming the system config and an `axes:` list; see\n"
  "configs/sweep_stiffness.yaml) and write into DIR (default results/<sweep name>/):\n"
  "  sweep.csv   one row per point: the axis values, status, every metric, the\n"
  "              smallest closed-loop damping ratio (and, with sweep.reoptimize,\n"
  "              the re-optimized variables and metrics), the error of a failed point\n"
  "  sweep.db    the same rows in the SQLite format of optimization studies, with\n"
  "              wall times and the run metadata\n"
  "  sweep.json  the sweep, its axes, columns, counts and source text\n"
  "  points/     with sweep.reoptimize: the study results of each point\n"
  "  report.html the report (flexpm report DIR), with report.md and figures/\n"
  "A point that fails (no IK root, integrator failure) is recorded with its error\n"
  "and the sweep goes on.  A progress line goes to stderr (--quiet: none).\n"
  "\n"
  "  --set sweep.key=value     a key of the sweep: section\n"
  "  --set spec.key=value      a key of the spec: section (a Latin hypercube's yield)\n"
  "  --set section.key=value   any system config key, for every point\n"
  "  -o DIR                    output directory (must not hold a sweep already)\n"
  "  --quiet                   no progress line, no summary\n"
  "  --no-report               do not write the report at the end\n"
  "\n"
  "Under mpirun (flexpm built with MPI) the points are shared over the ranks,\n"
  "the largest units of work first, rank 0 writes the outputs, and they are the\n"
  "serial run's, byte for byte:\n"
  "  mpirun -n 4 flexpm sweep SWEEP -o DIR\n"
  "A re-optimized sweep warm-started along a numeric last axis is cut into\n"
  "sweep.segments runs, by default enough to keep every rank busy; the summary\n"
  "line then gives the --set sweep.segments=K with which a serial run writes the\n"
  "same bytes.  Materials and names are not chained: each point starts from the\n"
  "study's own start.\n";

/* The summary's account of the segments: how to reproduce them serially. */
static const char *segments_note(const fpm_sweep_outcome *out, int ranks, char *buf, size_t size)
{
  buf[0] = 0;
  if (ranks > 1 && out->segments > 0 && !out->segments_given)
    snprintf(buf, size,
             "; %d segment%s, the default for this rank count (a serial run gives "
             "the same results with --set sweep.segments=%d)",
             out->segments, out->segments > 1 ? "s" : "", out->segments);
  return buf;
}

/* A serial sweep whose points are one chain of warm starts ran on one
 * thread; where the process has more CPUs, say how to share it. */
static void chain_note(const fpm_sweep *sw, const fpm_sweep_outcome *out, int ranks)
{
  int cpus = fpm_cpus_available(), n = fpm_sweep_npoints(sw), k = fpm_cpus_threads(n);
  if (ranks > 1 || out->units != 1 || out->segments != 1 || k < 2) return;
  printf("flexpm sweep %s: its %d points are one chain of warm starts, run on one thread of the "
         "%d CPUs here; --set sweep.segments=%d shares it over %d threads (each segment then "
         "starts from the study's own start: other rows, within the optimizer's tolerance)\n",
         fpm_sweep_name(sw), n, cpus, k, k);
}

static int run(const fpm_cli_args *a, int report, const fpm_cli_mpi *w)
{
  int rank = w->rank, ranks = w->ranks;
  char seg[200];
  fpm_error err;
  fpm_sweep *sw = NULL;
  int quiet = a->quiet || rank != 0;
  fpm_error_clear(&err);
  fpm_status s = fpm_sweep_load(a->config_path, a->sets, a->nsets, &sw, &err);
  if (s != FPM_OK) {
    if (rank == 0) fprintf(stderr, "flexpm sweep: error: %s\n", err.msg);
    return fpm_status_exit_code(s == FPM_ERR_IO ? FPM_ERR_CONFIG : s);
  }
  char *dir = fpm_cli_outdir("sweep", a->outdir, fpm_sweep_name(sw));
  fpm_claim *held = NULL; /* rank 0 writes the outputs: it holds the directory */
  int rc = !dir ? 2 : rank == 0 ? fpm_cli_claim("sweep", dir, FPM_RESULTS_SWEEP, &held) : 0;
  rc = fpm_cli_mpi_agree(w, rc);
  if (rc) {
    fpm_sweep_free(sw);
    free(dir);
    return rc;
  }
  fpm_sweep_run_opts o = {dir,   quiet ? NULL : stderr, isatty(2), fpm_cli_catch_interrupts(),
                          ranks, w->startup_s};
  fpm_sweep_outcome out;
  s = fpm_sweep_run(sw, &o, &out, &err);
  if (s != FPM_OK) {
    rc = rank == 0 ? fpm_cli_fail("sweep", s, &err) : fpm_status_exit_code(s);
  } else if (rank != 0) {
    rc = 0;
  } else if (out.interrupted) {
    fprintf(stderr, "flexpm sweep: interrupted after %d of %d points; those are in %s/\n",
            out.points, fpm_sweep_npoints(sw), dir);
    rc = 1;
  } else {
    if (!quiet)
      printf("flexpm sweep %s: %d points (%d failed) in %.1f s on %d rank%s%s%s; results in %s/\n",
             fpm_sweep_name(sw), out.points, out.failed, out.wall_s, ranks, ranks > 1 ? "s" : "",
             fpm_cli_ranks_note(ranks, out.threads, out.efficiency, w->startup_s),
             segments_note(&out, ranks, seg, sizeof seg), dir);
    if (!quiet && out.too_small)
      printf("flexpm sweep %s: too small to gain from %d ranks: %.1f s of work against %.2f s "
             "of MPI start-up per rank; run it without mpirun\n",
             fpm_sweep_name(sw), ranks, out.serial_s, w->startup_s);
    if (!quiet) fpm_cli_mpi_cores_note(w, "sweep", stdout);
    if (!quiet) chain_note(sw, &out, ranks);
    rc = report ? fpm_cli_write_report("sweep", dir, quiet) : 0;
  }
  fpm_results_release(held, rc == 0);
  fpm_sweep_free(sw);
  free(dir);
  return rc;
}

int fpm_cmd_sweep(int argc, char **argv)
{
  fpm_cli_args a;
  int no_report =
    fpm_cli_has_help(argc, argv) ? 0 : fpm_cli_take("sweep", &argc, argv, "--no-report", 0, NULL);
  if (no_report < 0) return 2;
  int rc = fpm_cli_parse(argc, argv, "sweep", usage, FPM_OPT_OUTDIR | FPM_OPT_QUIET, &a);
  if (rc >= 0) {
    if (rc == 0) printf("usage: %s\n\n%s", usage, help);
    return rc;
  }
  fpm_cli_mpi w;
  fpm_cli_mpi_start(&w);
  return fpm_cli_mpi_stop(run(&a, !no_report, &w));
}
