/* main.c — the flexpm command: dispatch to the subcommands. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "fpm_version.h"

static const char help_text[] =
  "flexpm " FPM_VERSION " — dynamics and design of a structurally-flexible 3-PRR\n"
  "planar parallel manipulator (Kang & Mills, Robotica 2002).\n"
  "\n"
  "usage: flexpm COMMAND [options]\n"
  "\n"
  "commands:\n"
  "  simulate CONFIG [--set k=v ...] [-o DIR]   simulate the move; write\n"
  "                                              DIR/trajectory.csv, DIR/summary.json\n"
  "  modes CONFIG [--set k=v ...]               natural frequencies and damping at\n"
  "                                              the home pose, as JSON\n"
  "  config CONFIG [--set k=v ...]              print the resolved config (every key)\n"
  "  gradcheck CONFIG --params p1,...           metric gradients (forward sensitivities)\n"
  "                                              against central finite differences\n"
  "  optimize STUDY [--set k=v ...] [-o DIR]    run an optimization study (NLopt, Ipopt);\n"
  "  optimize --resume DIR                      continue an interrupted one\n"
  "  sweep SWEEP [--set k=v ...] [-o DIR]       simulate (and re-optimize) over a sweep\n"
  "                                              of config values or materials\n"
  "  report DIR [-o FILE]                       the HTML/Markdown report of a results\n"
  "                                              directory (simulate, optimize, sweep)\n"
  "  reproduce [CONFIG_DIR] [-o DIR]            the paper's simulations and a report\n"
  "                                              comparing them with the paper\n"
  "\n"
  "  flexpm COMMAND --help    help on one command\n"
  "  flexpm --version         print the version\n"
  "\n"
  "exit status: 0 ok, 1 run failed, 2 bad input\n";

int main(int argc, char **argv)
{
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
      !strcmp(argv[1], "help")) {
    fputs(help_text, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("flexpm %s\n", FPM_VERSION);
    return 0;
  }
  if (!strcmp(argv[1], "simulate"))
    return fpm_cmd_simulate(argc - 1, argv + 1);
  if (!strcmp(argv[1], "modes"))
    return fpm_cmd_modes(argc - 1, argv + 1);
  if (!strcmp(argv[1], "config"))
    return fpm_cmd_config(argc - 1, argv + 1);
  if (!strcmp(argv[1], "gradcheck"))
    return fpm_cmd_gradcheck(argc - 1, argv + 1);
  if (!strcmp(argv[1], "optimize"))
    return fpm_cmd_optimize(argc - 1, argv + 1);
  if (!strcmp(argv[1], "sweep"))
    return fpm_cmd_sweep(argc - 1, argv + 1);
  if (!strcmp(argv[1], "report"))
    return fpm_cmd_report(argc - 1, argv + 1);
  if (!strcmp(argv[1], "reproduce"))
    return fpm_cmd_reproduce(argc - 1, argv + 1);
  fprintf(stderr, "flexpm: unknown command '%s' (try flexpm --help)\n", argv[1]);
  return 2;
}
