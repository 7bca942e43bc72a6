/* cmd_optimize.c — `flexpm optimize`: run an optimization study, or resume
 * an interrupted one.  Ctrl-C (SIGINT) or SIGTERM stops cleanly: the
 * evaluation in progress finishes and is recorded, and the best design so
 * far is written. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "flexpm/cpus.h"
#include "flexpm/opt.h"
#include "flexpm/results.h"
#include "flexpm/run.h"

static const char usage[] =
  "flexpm optimize STUDY [--set section.key=value ...] [-o DIR] [--quiet] [--no-report]\n"
  "       flexpm optimize --resume DIR [--quiet] [--no-report]";

static const char help[] =
  "Run the optimization study STUDY (a config with a `study:` section naming the\n"
  "system config and the problem, and an `optimizer:` section; see configs/codesign.yaml)\n"
  "and write into DIR (default results/<study name>/):\n"
  "  study.db      every evaluation (SQLite: tables cases and meta)\n"
  "  design.yaml   the optimum as a complete config: flexpm simulate DIR/design.yaml\n"
  "  optimum.json  variables, objective, constraints with margins, baseline and optimum\n"
  "                metrics, optimizer status and counts\n"
  "  report.html   the report (flexpm report DIR), with report.md and figures/\n"
  "A study that lists scenarios: or a scatter: (configs/codesign_robust.yaml) is\n"
  "robust: every evaluation runs every case, the objective is the worst (or mean)\n"
  "case and every constraint holds in every case; optimum.json adds robust and\n"
  "scenarios, study.db a table scenarios (docs/robust.md).\n"
  "A progress line goes to stderr (--quiet: none).  Ctrl-C stops cleanly and keeps\n"
  "the best design so far; --resume DIR continues the study recorded in DIR, answering\n"
  "the evaluations already made from study.db so that the optimizer takes the same path.\n"
  "\n"
  "  --set section.key=value   study.*, optimizer.*, problem.* keys, or any system\n"
  "                            config key\n"
  "  -o DIR                    output directory (must not hold a study already)\n"
  "  --resume DIR              continue the study in DIR\n"
  "  --quiet                   no progress line\n"
  "  --no-report               do not write the report at the end\n"
  "\n"
  "Under mpirun (flexpm built with MPI) the starts of a multistart study\n"
  "(optimizer.multistart > 1) are shared over the ranks; rank 0 records every\n"
  "evaluation and writes the results, which are the serial run's:\n"
  "  mpirun -n 4 flexpm optimize STUDY --set optimizer.multistart=8\n"
  "A robust study of one start shares the cases of every evaluation instead, with\n"
  "the serial run's results too:\n"
  "  mpirun -n 2 flexpm optimize configs/codesign_robust.yaml\n";

/* This process's place among the MPI ranks (rank 0 of 1 without mpirun). */
typedef fpm_cli_mpi place;

/* Rank 0 claims the results directory for the run (one writer, one kind
 * of results); the other ranks write nothing there. */
static int claim(const char *dir, place w, fpm_claim **c)
{
  *c = NULL;
  return w.rank == 0 ? fpm_cli_claim("optimize", dir, FPM_RESULTS_STUDY, c) : 0;
}

/* A multistart study whose algorithm keeps its starts on one thread, on a
 * process that has more CPUs: say what would share them. */
static void serial_starts_note(const fpm_study *st, int ranks)
{
  const fpm_opt_settings *s = fpm_study_optimizer(st);
  int n = fpm_cpus_threads(s->multistart);
  if (ranks > 1 || n < 2 || fpm_study_ncases(st) > 1 || fpm_opt_reentrant(s->algorithm)) return;
  printf("flexpm optimize %s: the %d starts of %s ran one after the other (its linear solver is "
         "not known to be safe on two threads at once); an NLopt algorithm "
         "(--set optimizer.algorithm=LD_SLSQP) would run them on %d threads\n",
         fpm_study_name(st), s->multistart, s->algorithm, n);
}

static int run(const char *study_path, const char *const *sets, int nsets, const char *outdir,
               int resume, int quiet, int report, place w)
{
  fpm_error err;
  fpm_error_clear(&err);
  fpm_study *st = NULL;
  fpm_status s = fpm_study_load(study_path, sets, nsets, &st, &err);
  if (s != FPM_OK) {
    if (w.rank == 0) fprintf(stderr, "flexpm optimize: error: %s\n", err.msg);
    return fpm_status_exit_code(s == FPM_ERR_IO ? FPM_ERR_CONFIG : s);
  }
  quiet = quiet || w.rank != 0;
  char *dir = fpm_cli_outdir("optimize", outdir, fpm_study_name(st));
  fpm_claim *held = NULL;
  int rc = !dir ? 2 : resume ? 0 : claim(dir, w, &held); /* --resume claimed it already */
  if (!resume) rc = fpm_cli_mpi_agree(&w, rc);
  if (rc) {
    fpm_study_free(st);
    free(dir);
    return rc;
  }
  fpm_study_run_opts o = {.outdir = dir,
                          .resume = resume,
                          .progress = quiet ? NULL : stderr,
                          .progress_tty = isatty(2),
                          .interrupt = fpm_cli_catch_interrupts(),
                          .study_path = study_path,
                          .sets = sets,
                          .nsets = nsets,
                          .ranks = w.ranks,
                          .startup_s = w.startup_s};
  fpm_study_outcome out;
  s = fpm_study_run(st, &o, &out, &err);
  if (s != FPM_OK) {
    rc = w.rank == 0 ? fpm_cli_fail("optimize", s, &err) : fpm_status_exit_code(s);
  } else if (w.rank != 0) {
    rc = 0;
  } else if (out.interrupted) {
    fprintf(stderr,
            "flexpm optimize: interrupted after %d evaluations; the best design so far "
            "is in %s/; continue with: flexpm optimize --resume %s\n",
            out.evaluations, dir, dir);
    rc = 1;
  } else {
    if (!quiet)
      printf("flexpm optimize %s: %s; objective %.6g (baseline %.6g), %s; %d evaluations "
             "(%d computed, %d failed) in %.1f s on %d rank%s%s; results in %s/\n",
             fpm_study_name(st), out.solver_status, out.f_best, out.f_baseline,
             out.feasible ? "feasible" : "NOT feasible", out.evaluations, out.new_evaluations,
             out.failed, out.wall_s, w.ranks, w.ranks > 1 ? "s" : "",
             fpm_cli_ranks_note(w.ranks, out.threads, out.efficiency, w.startup_s), dir);
    if (!quiet) fpm_cli_mpi_cores_note(&w, "optimize", stdout);
    if (!quiet) serial_starts_note(st, w.ranks);
    rc = report ? fpm_cli_write_report("optimize", dir, quiet) : 0;
  }
  fpm_results_release(held, rc == 0);
  fpm_study_free(st);
  free(dir);
  return rc;
}

/* The resume arguments read by rank 0 (the directory is claimed, so the
 * others may not read it) to every rank: study path, cwd ("" for none)
 * and the --set list, each ended by a NUL.  0, or 2 when out of memory. */
static int share_resume_args(place w, fpm_study_resume_args *ra)
{
  char *buf = NULL;
  size_t len = 0;
  if (w.ranks <= 1) return 0;
  if (w.rank == 0) {
    FILE *f = open_memstream(&buf, &len);
    if (!f) return 2;
    fprintf(f, "%s%c%s%c", ra->study_path, 0, ra->cwd ? ra->cwd : "", 0);
    for (int k = 0; k < ra->nsets; k++)
      fprintf(f, "%s%c", ra->sets[k], 0);
    if (fclose(f) != 0) buf = NULL;
  }
  int rc = fpm_cli_mpi_share(&w, &buf, &len) ? 2 : 0;
  if (rc == 0 && w.rank != 0) {
    const char *p = buf, *end = buf + len;
    int n = 0;
    for (const char *q = p; q < end; q += strlen(q) + 1)
      n++;
    ra->nsets = n - 2;
    ra->study_path = strdup(p);
    p += strlen(p) + 1;
    ra->cwd = p[0] ? strdup(p) : NULL;
    p += strlen(p) + 1;
    ra->sets = calloc((size_t)ra->nsets + 1, sizeof *ra->sets);
    for (int k = 0; ra->sets && k < ra->nsets; k++, p += strlen(p) + 1)
      ra->sets[k] = strdup(p);
    if (!ra->study_path || !ra->sets) rc = 2;
  }
  free(buf);
  return rc;
}

/* --resume DIR: claimed first, so that a second --resume (or the run
 * itself, still going) is refused before study.db is read; then the
 * study recorded there is loaded from the directory it was started in,
 * so that a relative study path (and the paths inside it) mean what they
 * meant.  Under mpirun, rank 0 claims and reads, and the others get what
 * it read. */
static int resume(const char *resume_dir, int quiet, int report, place w)
{
  fpm_error err;
  fpm_study_resume_args ra = {0};
  fpm_claim *held = NULL;
  char *dir = realpath(resume_dir, NULL);
  if (!dir) {
    if (w.rank == 0)
      fprintf(stderr, "flexpm optimize: error: --resume %s: %s\n", resume_dir, strerror(errno));
    return 2;
  }
  int rc = claim(dir, w, &held);
  fpm_status s = rc || w.rank != 0 ? FPM_OK : fpm_study_resume_args_read(dir, &ra, &err);
  if (!rc && s != FPM_OK) {
    fprintf(stderr, "flexpm optimize: error: %s\n", err.msg);
    rc = 2;
  }
  rc = fpm_cli_mpi_agree(&w, rc);
  if (!rc) rc = share_resume_args(w, &ra);
  if (!rc && ra.study_path[0] != '/' && ra.cwd && chdir(ra.cwd) != 0) {
    fprintf(stderr,
            "flexpm optimize: error: the study %s was given relative to %s, where it "
            "was started, and that directory cannot be entered: %s\n",
            ra.study_path, ra.cwd, strerror(errno));
    rc = 2;
  }
  rc = fpm_cli_mpi_agree(&w, rc);
  if (!rc)
    rc = run(ra.study_path, (const char *const *)ra.sets, ra.nsets, dir, 1, quiet, report, w);
  fpm_results_release(held, 1);
  fpm_study_resume_args_free(&ra);
  free(dir);
  return rc;
}

static int optimize_main(int argc, char **argv, place w)
{
  const char *resume_dir = NULL;
  int want_resume = fpm_cli_take("optimize", &argc, argv, "--resume", 1, &resume_dir);
  int quiet = fpm_cli_take("optimize", &argc, argv, "--quiet", 0, NULL);
  int no_report = fpm_cli_take("optimize", &argc, argv, "--no-report", 0, NULL);
  if (want_resume < 0 || quiet < 0 || no_report < 0) return 2;
  if (want_resume) {
    if (argc > 1) {
      fprintf(stderr,
              "flexpm optimize: --resume DIR takes no other arguments (the study and "
              "its --set options are those recorded in DIR)\nusage: %s\n",
              usage);
      return 2;
    }
    return resume(resume_dir, quiet, !no_report, w);
  }
  fpm_cli_args a;
  int rc = fpm_cli_parse(argc, argv, "optimize", usage, FPM_OPT_OUTDIR, &a);
  if (rc >= 0) return rc;
  return run(a.config_path, a.sets, a.nsets, a.outdir, 0, quiet, !no_report, w);
}

int fpm_cmd_optimize(int argc, char **argv)
{
  if (fpm_cli_has_help(argc, argv)) {
    printf("usage: %s\n\n%s", usage, help);
    return 0;
  }
  place w;
  fpm_cli_mpi_start(&w);
  return fpm_cli_mpi_stop(optimize_main(argc, argv, w));
}
