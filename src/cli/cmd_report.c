/* cmd_report.c — `flexpm report DIR [-o FILE]`: write the report of any
 * results directory (simulate, optimize or sweep), and the report step at
 * the end of `optimize` and `sweep`. */
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "flexpm/report.h"

static const char usage[] = "flexpm report DIR [-o FILE]";

static const char help[] =
  "Write the report of the results in DIR (made by flexpm simulate, optimize or\n"
  "sweep): DIR/report.html, one self-contained page with the figures inlined as\n"
  "SVG (it opens offline), and DIR/report.md with the same tables and its figures\n"
  "in DIR/figures/.  Designs whose trajectories were not kept are simulated again.\n"
  "\n"
  "  -o FILE   write the HTML page to FILE instead of DIR/report.html\n";

int fpm_cli_write_report(const char *cmd, const char *dir, int quiet)
{
  fpm_error err;
  char later[640];
  fpm_error_clear(&err);
  /* A stop asked for now, or while the report is made, ends the command
   * at once (exit 1): the results are complete, the report can wait. */
  snprintf(later, sizeof later,
           "flexpm %s: interrupted: the results in %.200s/ are complete; "
           "the report was not written (make it with: flexpm report %.200s)",
           cmd, dir, dir);
  if (fpm_cli_hard_stop(later)) {
    fprintf(stderr, "%s\n", later);
    return 1;
  }
  /* FLEXPM_FAULT=report:INT (or TERM): the signal as the report starts, for
   * the tests of a stop at that moment. */
  const char *fault = getenv("FLEXPM_FAULT");
  if (fault && !strcmp(fault, "report:INT")) raise(SIGINT);
  if (fault && !strcmp(fault, "report:TERM")) raise(SIGTERM);
  fpm_status s = fpm_report_write(dir, NULL, &err);
  if (s != FPM_OK) {
    fprintf(stderr, "flexpm %s: the results are complete, but the report failed: %s\n", cmd,
            err.msg);
    return fpm_status_exit_code(s);
  }
  if (!quiet) printf("flexpm %s: report in %s/report.html\n", cmd, dir);
  return 0;
}

int fpm_cmd_report(int argc, char **argv)
{
  if (fpm_cli_has_help(argc, argv)) {
    printf("usage: %s\n\n%s", usage, help);
    return 0;
  }
  const char *html = NULL;
  if (fpm_cli_take("report", &argc, argv, "-o", 1, &html) < 0) return 2;
  if (argc != 2 || argv[1][0] == '-') {
    fprintf(stderr, "flexpm report: %s\nusage: %s\n",
            argc < 2     ? "missing the results directory"
              : argc > 2 ? "one results directory only"
                         : "unknown option",
            usage);
    return 2;
  }
  fpm_error err;
  fpm_error_clear(&err);
  struct stat sb;
  if (stat(argv[1], &sb) != 0 || !S_ISDIR(sb.st_mode)) {
    fprintf(stderr, "flexpm report: error: report: '%s' is not a directory\n", argv[1]);
    return 2;
  }
  fpm_claim *held = NULL; /* not while a run still writes there */
  int rc = fpm_cli_claim("report", argv[1], FPM_RESULTS_ANY, &held);
  if (rc) return rc;
  fpm_status s = fpm_report_write(argv[1], html, &err);
  fpm_results_release(held, 1);
  if (s != FPM_OK) {
    /* Missing or damaged results are bad input (2); an output that cannot
     * be written is a failed run (1). */
    fprintf(stderr, "flexpm report: error: %s\n", err.msg);
    return fpm_status_exit_code(s);
  }
  if (html)
    printf("flexpm report: %s\n", html);
  else
    printf("flexpm report: %s/report.html\n", argv[1]);
  return 0;
}
