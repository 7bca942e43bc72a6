/* cpus.c — the CPUs this process may use and the machine has, and the
 * threads a run starts on them (flexpm/cpus.h). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "flexpm/cpus.h"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

static _Thread_local int share; /* the calling thread's share, 0: all */

int fpm_cpus_mask(void)
{
  cpu_set_t set;
  return sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
}

int fpm_cpus_available(void)
{
  int n = fpm_cpus_mask();
  return share > 0 && share < n ? share : n;
}

int fpm_cpus_share(int n)
{
  int was = share;
  share = n > 0 ? n : 0;
  return was;
}

int fpm_cpus_threads(int units)
{
  int n = fpm_cpus_available();
  if (n > units) n = units;
  if (n > FPM_MAX_THREADS) n = FPM_MAX_THREADS;
  return n > 1 ? n : 1;
}

int fpm_thread_start(pthread_t *t, void *(*fn)(void *), void *arg)
{
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  int rc = pthread_create(t, NULL, fn, arg);
  pthread_sigmask(SIG_SETMASK, &old, NULL);
  return rc;
}

int fpm_cpus_online(void)
{
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n >= 1 ? (int)n : 1;
}
