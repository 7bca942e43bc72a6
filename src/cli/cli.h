/* cli.h — the pieces every flexpm command shares: option parsing,
 * config loading and error printing.  The command line holds no physics. */
#ifndef FPM_CLI_H
#define FPM_CLI_H

#include <signal.h>
#include <stdio.h>

#include "flexpm/config.h"
#include "flexpm/results.h"
#include "flexpm/status.h"

#define FPM_CLI_MAX_SETS 256

typedef struct {
  const char *config_path;
  const char *sets[FPM_CLI_MAX_SETS];
  int nsets;
  const char *outdir; /* -o DIR, or NULL */
  int json;           /* --json */
  int quiet;          /* --quiet */
} fpm_cli_args;

/* Options a command accepts, besides --set and --help. */
enum { FPM_OPT_OUTDIR = 1, FPM_OPT_JSON = 2, FPM_OPT_QUIET = 4 };

/* Parse argv[1..] of command CMD.  Returns -1 to go on, or the exit code
 * (0 after --help, 2 after a usage error, with a message on stderr). */
int fpm_cli_parse(int argc, char **argv, const char *cmd, const char *usage, int opts,
                  fpm_cli_args *a);

/* Load the config named in a with its --set overrides; prints the error and
 * returns its exit code (2 for bad input), or 0 with *cfg set. */
int fpm_cli_load_config(const fpm_cli_args *a, fpm_config **cfg);

typedef struct {
  const char *name;  /* command name */
  const char *usage; /* one-line usage */
  const char *help;  /* text after the usage for --help */
  int opts;          /* FPM_OPT_* accepted */
} fpm_cli_command;

/* Parse the options and load the config: returns -1 with *cfg set to go
 * on, or the exit code (0 after --help). */
int fpm_cli_begin(const fpm_cli_command *c, int argc, char **argv, fpm_cli_args *a,
                  fpm_config **cfg);

/* 1 if argv holds --help or -h: help then wins over every other option. */
int fpm_cli_has_help(int argc, char **argv);

/* Remove option NAME (with its value if has_value, as "NAME VALUE" or
 * "NAME=VALUE") from argv; returns 1 if found, 0 if not, −1 (message
 * printed) if its value is missing or it is given twice. */
int fpm_cli_take(const char *cmd, int *argc, char **argv, const char *name, int has_value,
                 const char **value);

/* Parse a comma list of names with find() into out[]; returns the count,
 * or −1 after printing what is wrong. */
int fpm_cli_parse_list(const char *cmd, const char *list, int (*find)(const char *), int *out,
                       int max, const char *what);

/* The output directory: GIVEN (-o) or results/NAME, without trailing
 * slashes, as a new string (caller frees).  NULL after printing why when
 * it is empty, too long or has a too-long component (checked before
 * anything is made; exit 2). */
char *fpm_cli_outdir(const char *cmd, const char *given, const char *name);

/* Claim the results directory DIR for a run of KIND (fpm_results_claim):
 * 0 with *c set, or the exit code after printing why not. */
int fpm_cli_claim(const char *cmd, const char *dir, fpm_results_kind kind, fpm_claim **c);

/* S as an error message echoes it: whole if short, else its first bytes,
 * "..." and its length; control characters as '?'.  Returns buf. */
#define FPM_CLI_CUT 112
const char *fpm_cli_cut(const char *s, char buf[FPM_CLI_CUT]);

/* Print "flexpm CMD: error: MSG" to stderr and return the exit code of st. */
int fpm_cli_fail(const char *cmd, fpm_status st, const fpm_error *err);

/* SIGINT and SIGTERM (signals.c).  From fpm_cli_signals_install on (main,
 * for every command) a signal is a hard stop: the temporaries being
 * written are removed, exit 1.  fpm_cli_catch_interrupts switches to a
 * clean stop: the returned flag is set and the long-running commands stop
 * after the current evaluation; a second signal is a hard stop.
 * fpm_cli_hard_stop goes back to hard stops, printing MESSAGE (if not
 * NULL) when one comes, and returns 1 if a stop was already asked for. */
void fpm_cli_signals_install(void);
volatile sig_atomic_t *fpm_cli_catch_interrupts(void);
int fpm_cli_hard_stop(const char *message);

/* MPI, when mpirun started this process (flexpm built with MPI): this
 * rank, the number of ranks and the start-up they cost (mpi.c); 0, 1 and
 * 0 otherwise.  stop finalizes MPI if it was started and returns rc. */
typedef struct {
  int rank, ranks;
  double startup_s; /* from mpirun's start to the end of MPI_Init here */
  double init_s;    /* of which MPI_Init */
  int node_ranks;   /* the ranks on this machine (0 without MPI) */
} fpm_cli_mpi;
void fpm_cli_mpi_start(fpm_cli_mpi *w);
/* Where mpirun bound each rank to one CPU of a machine that has at least
 * twice as many as it runs ranks: a line to OUT (for rank 0's summary)
 * saying what the idle CPUs would buy.  Nothing otherwise. */
void fpm_cli_mpi_cores_note(const fpm_cli_mpi *w, const char *command, FILE *out);
int fpm_cli_mpi_stop(int rc);
/* Every rank's exit code so far, the largest of them: where only rank 0
 * can fail (claiming the results directory), so that the others do not
 * wait for it in vain.  rc itself on one rank. */
int fpm_cli_mpi_agree(const fpm_cli_mpi *w, int rc);
/* Rank 0's bytes (*buf, *len) to every rank: the others get a copy in
 * *buf (malloc).  0, or −1 when out of memory.  A no-op on one rank. */
int fpm_cli_mpi_share(const fpm_cli_mpi *w, char **buf, size_t *len);
/* " (parallel efficiency 0.93, MPI start-up 0.31 s)" for a summary line
 * of a run on ranks, " (2 threads)" for one on the threads of one
 * process, "" for one thread.  A static buffer. */
const char *fpm_cli_ranks_note(int ranks, int threads, double efficiency, double startup_s);

int fpm_cmd_simulate(int argc, char **argv);
int fpm_cmd_modes(int argc, char **argv);
int fpm_cmd_config(int argc, char **argv);
int fpm_cmd_gradcheck(int argc, char **argv);
int fpm_cmd_optimize(int argc, char **argv);
int fpm_cmd_sweep(int argc, char **argv);
int fpm_cmd_report(int argc, char **argv);
int fpm_cmd_reproduce(int argc, char **argv);

/* Write the report of results directory DIR at the end of command CMD:
 * 0, or the exit code after printing why it failed. */
int fpm_cli_write_report(const char *cmd, const char *dir, int quiet);

#endif
