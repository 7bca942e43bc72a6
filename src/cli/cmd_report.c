/* cmd_report.c — `flexpm report DIR [-o FILE]`: write the report of any
 * results directory (simulate, optimize or sweep), and the report step at
 * the end of `optimize` and `sweep`. */
#include <stdio.h>
#include <string.h>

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
  fpm_error_clear(&err);
  fpm_status s = fpm_report_write(dir, NULL, &err);
  if (s != FPM_OK) {
    fprintf(stderr, "flexpm %s: the results are complete, but the report failed: %s\n", cmd, err.msg);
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
            argc < 2 ? "missing the results directory" : argc > 2 ? "one results directory only"
                                                               : "unknown option",
            usage);
    return 2;
  }
  fpm_error err;
  fpm_error_clear(&err);
  fpm_status s = fpm_report_write(argv[1], html, &err);
  if (s != FPM_OK) {
    fprintf(stderr, "flexpm report: error: %s\n", err.msg);
    /* A directory without results is bad input, not a failed run. */
    return fpm_status_exit_code(s == FPM_ERR_IO ? FPM_ERR_CONFIG : s);
  }
  if (html) printf("flexpm report: %s\n", html);
  else printf("flexpm report: %s/report.html\n", argv[1]);
  return 0;
}
