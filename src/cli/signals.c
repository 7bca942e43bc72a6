/* signals.c — what SIGINT and SIGTERM do to flexpm (cli.h).
 *
 *   - Hard stop, for every command from the start (fpm_cli_signals_install):
 *     the temporary files being written are removed
 *     (fpm_atomic_unlink_pending), a line says so, and the process exits
 *     with status 1.  No half-written result is left, and results that
 *     were already complete stay as they are.
 *   - Clean stop, for optimize and sweep while they evaluate
 *     (fpm_cli_catch_interrupts): the first signal sets a flag, the run
 *     stops after the current evaluation, keeps what it has and exits 1;
 *     a second signal is a hard stop.
 *
 * The flag, the mode and the message are the static state: a signal
 * handler has nowhere else to write. */
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "flexpm/results.h"

static volatile sig_atomic_t stop_requested, clean_mode;
static char stop_message[512] = "flexpm: interrupted; no result file was left half-written\n";

static void on_signal(int sig)
{
  (void)sig;
  if (clean_mode && !stop_requested) {
    stop_requested = 1;
    return;
  }
  fpm_atomic_unlink_pending();
  ssize_t w = write(STDERR_FILENO, stop_message, strlen(stop_message));
  (void)w;
  _exit(1);
}

void fpm_cli_signals_install(void)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
}

volatile sig_atomic_t *fpm_cli_catch_interrupts(void)
{
  clean_mode = 1;
  return &stop_requested;
}

int fpm_cli_hard_stop(const char *message)
{
  sigset_t hold, was;
  sigemptyset(&hold);
  sigaddset(&hold, SIGINT);
  sigaddset(&hold, SIGTERM);
  sigprocmask(SIG_BLOCK, &hold, &was); /* the message is not read half-copied */
  if (message) snprintf(stop_message, sizeof stop_message, "%s\n", message);
  clean_mode = 0;
  sigprocmask(SIG_SETMASK, &was, NULL);
  return stop_requested;
}
