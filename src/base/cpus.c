/* cpus.c — the CPUs this process may use and the machine has (flexpm/cpus.h). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "flexpm/cpus.h"

#include <sched.h>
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

int fpm_cpus_online(void)
{
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n >= 1 ? (int)n : 1;
}
