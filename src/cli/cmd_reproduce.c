/* cmd_reproduce.c — `flexpm reproduce`: run the paper's simulations from
 * the shipped configs and write the report comparing them with the paper. */
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "flexpm/report.h"

static const char usage[] = "flexpm reproduce [CONFIG_DIR] [-o DIR] [--quiet]";

static const char help[] =
  "Simulate the cases of the paper's Section 5 from CONFIG_DIR (default configs/):\n"
  "rigid.yaml, aluminium.yaml, stiff730.yaml (Fig. 4), paper.yaml (PZT at the paper's\n"
  "patch, Figs. 5-10) and tip_patch.yaml (the patch near the tip), and write into DIR\n"
  "(default results/reproduction/) each case's trajectory.csv and summary.json in a\n"
  "folder of its name, and report.html / report.md: our figures beside what the paper\n"
  "states, with the differences explained.\n"
  "\n"
  "  -o DIR    output directory\n"
  "  --quiet   no progress lines\n";

int fpm_cmd_reproduce(int argc, char **argv)
{
  if (fpm_cli_has_help(argc, argv)) {
    printf("usage: %s\n\n%s", usage, help);
    return 0;
  }
  const char *outdir = "results/reproduction";
  int o = fpm_cli_take("reproduce", &argc, argv, "-o", 1, &outdir);
  int quiet = fpm_cli_take("reproduce", &argc, argv, "--quiet", 0, NULL);
  if (o < 0 || quiet < 0) return 2;
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    char cut[FPM_CLI_CUT];
    fprintf(stderr, "flexpm reproduce: %s '%s'\nusage: %s\n",
            argv[argc - 1][0] == '-' ? "unknown option" : "one config directory only, not",
            fpm_cli_cut(argv[argc - 1], cut), usage);
    return 2;
  }
  const char *cfgdir = argc == 2 ? argv[1] : "configs";
  fpm_error err;
  fpm_error_clear(&err);
  char *dir = fpm_cli_outdir("reproduce", outdir, NULL);
  fpm_claim *held = NULL;
  int rc = dir ? fpm_cli_claim("reproduce", dir, FPM_RESULTS_REPRODUCTION, &held) : 2;
  fpm_status s = rc ? FPM_OK : fpm_report_reproduce_paper(cfgdir, dir, quiet ? NULL : stderr, &err);
  if (!rc && s != FPM_OK) rc = fpm_cli_fail("reproduce", s, &err);
  if (!rc && !quiet) printf("flexpm reproduce: report in %s/report.html\n", dir);
  fpm_results_release(held, rc == 0);
  free(dir);
  return rc;
}
