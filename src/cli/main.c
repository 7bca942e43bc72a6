/* main.c — the flexpm command: a table of subcommands, each one file
 * (cmd_*.c) and one row below; the top-level help is made from the rows.
 *
 * It is built twice (docs/performance.md §start-up).  `flexpm` is the lean
 * build (FPM_CLI_LEAN): the commands of one run (simulate, modes, config,
 * gradcheck), linked without MPI, NLopt, Ipopt and PLplot, whose loading
 * was most of the start-up; its rows of the other commands have no
 * function, and it hands them to `flexpm-full` beside it (execv: the same
 * process, arguments and environment, so mpirun sees no difference).
 * `flexpm-full` has every command. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "flexpm/cpus.h"
#include "fpm_version.h"

#if FPM_CLI_LEAN
#define FULL(fn) NULL
#else
#define FULL(fn) fn
#endif

static const struct {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *help; /* its lines of the top-level help */
} commands[] = {
  {"simulate", fpm_cmd_simulate,
   "  simulate CONFIG [--set k=v ...] [-o DIR]   simulate the move; write\n"
   "                                              DIR/trajectory.csv, DIR/summary.json\n"},
  {"modes", fpm_cmd_modes,
   "  modes CONFIG [--set k=v ...]               natural frequencies and damping at\n"
   "                                              the home pose, as JSON\n"},
  {"config", fpm_cmd_config,
   "  config CONFIG [--set k=v ...]              print the resolved config (every key)\n"},
  {"gradcheck", fpm_cmd_gradcheck,
   "  gradcheck CONFIG --params p1,...           metric gradients (forward sensitivities)\n"
   "                                              against central finite differences\n"},
  {"optimize", FULL(fpm_cmd_optimize),
   "  optimize STUDY [--set k=v ...] [-o DIR]    run an optimization study (NLopt, Ipopt);\n"
   "  optimize --resume DIR                      continue an interrupted one\n"},
  {"sweep", FULL(fpm_cmd_sweep),
   "  sweep SWEEP [--set k=v ...] [-o DIR]       simulate (and re-optimize) over a sweep\n"
   "                                              of config values or materials\n"},
  {"report", FULL(fpm_cmd_report),
   "  report DIR [-o FILE]                       the HTML/Markdown report of a results\n"
   "                                              directory (simulate, optimize, sweep)\n"},
  {"reproduce", FULL(fpm_cmd_reproduce),
   "  reproduce [CONFIG_DIR] [-o DIR]            the paper's simulations and a report\n"
   "                                              comparing them with the paper\n"},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void print_help(FILE *f)
{
  fputs("flexpm " FPM_VERSION " — dynamics and design of a structurally-flexible 3-PRR\n"
        "planar parallel manipulator (Kang & Mills, Robotica 2002).\n"
        "\n"
        "usage: flexpm COMMAND [options]\n"
        "\n"
        "commands:\n",
        f);
  for (size_t k = 0; k < NCOMMANDS; k++)
    fputs(commands[k].help, f);
  fputs("\n"
        "  flexpm COMMAND --help    help on one command\n"
        "  flexpm --version         print the version\n"
        "  --threads N              (any command) use N of the CPUs the process may use at\n"
        "                           most, for a sweep's points, a study's starts or cases and\n"
        "                           a run's output samples; 1: one thread.  The results are\n"
        "                           the same bytes whatever N\n"
        "\n"
        "exit status: 0 ok, 1 run failed, 2 bad input\n",
        f);
}

/* The full build, beside this one: execv it with the same arguments.
 * Returns only on failure, with the message. */
static int run_full(char **argv)
{
  char self[PATH_MAX], path[PATH_MAX + 16];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    fprintf(stderr, "flexpm: cannot find its own path (/proc/self/exe): %s\n", strerror(errno));
    return 1;
  }
  self[n] = '\0';
  char *slash = strrchr(self, '/');
  if (slash) *slash = '\0';
  snprintf(path, sizeof path, "%s/flexpm-full", slash ? self : ".");
  execv(path, argv);
  fprintf(stderr,
          "flexpm %s: needs %s (the full build, installed beside flexpm), which did not start: "
          "%s\n",
          argv[1], path, strerror(errno));
  return 1;
}

/* --threads N, given to any command run here: the process (its main
 * thread, which decides how many threads each run starts) counts N CPUs
 * at most.  0 to go on, or the exit code after the message. */
static int take_threads(const char *cmd, int *argc, char **argv)
{
  const char *v = NULL;
  int r = fpm_cli_take(cmd, argc, argv, "--threads", 1, &v);
  if (r <= 0) return r < 0 ? 2 : 0;
  char *end, cut[FPM_CLI_CUT];
  errno = 0;
  long n = strtol(v, &end, 10);
  if (errno || end == v || *end || n < 1 || n > 1024) {
    fprintf(stderr,
            "flexpm %s: --threads '%s': expected a whole number from 1 to 1024 (the threads, "
            "and so the CPUs, that this run may use)\n",
            cmd, fpm_cli_cut(v, cut));
    return 2;
  }
  fpm_cpus_share((int)n);
  return 0;
}

int main(int argc, char **argv)
{
  fpm_cli_signals_install();
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
      !strcmp(argv[1], "help")) {
    print_help(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("flexpm %s\n", FPM_VERSION);
    return 0;
  }
  for (size_t k = 0; k < NCOMMANDS; k++) {
    if (strcmp(argv[1], commands[k].name) != 0) continue;
    if (!commands[k].run) return run_full(argv); /* which takes --threads itself */
    int sub_argc = argc - 1, rc = take_threads(argv[1], &sub_argc, argv + 1);
    return rc ? rc : commands[k].run(sub_argc, argv + 1);
  }
  char cut[FPM_CLI_CUT];
  fprintf(stderr, "flexpm: unknown command '%s' (try flexpm --help)\n", fpm_cli_cut(argv[1], cut));
  return 2;
}
