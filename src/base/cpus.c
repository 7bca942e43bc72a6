/* cpus.c — the CPUs this process may use and the machine has (flexpm/cpus.h). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "flexpm/cpus.h"

#include <sched.h>
#include <unistd.h>

int fpm_cpus_available(void)
{
  cpu_set_t set;
  return sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
}

int fpm_cpus_online(void)
{
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n >= 1 ? (int)n : 1;
}
