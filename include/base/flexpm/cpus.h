/* flexpm/cpus.h — the CPUs this process may run on and the machine has:
 * a run makes its output samples on a second CPU only where it may use
 * one (src/sim/samples.c), and a rank of mpirun, bound to one core, may
 * not (docs/sweeps.md#mpi); a thread that shares the process's CPUs with
 * others (a sweep's points on threads) counts its share only. */
#ifndef FLEXPM_CPUS_H
#define FLEXPM_CPUS_H

#include <pthread.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The CPUs of this process's affinity mask (sched_getaffinity), at most
 * the calling thread's share (fpm_cpus_share); 1 when it cannot be read. */
int fpm_cpus_available(void);

/* The CPUs of this process's affinity mask, whatever the thread's share
 * (what mpirun or taskset gave it); 1 when it cannot be read. */
int fpm_cpus_mask(void);

/* From now on the calling thread counts n CPUs at most (its share of the
 * process's; 0: no limit); returns the share it had.  Per thread: the
 * threads it starts do not inherit it. */
int fpm_cpus_share(int n);

/* The CPUs online on this machine; 1 when the number cannot be read. */
int fpm_cpus_online(void);

/* ---- the threads of a run ------------------------------------------------ */

#define FPM_MAX_THREADS 8

/* The threads a run shares UNITS independent units of work over (a
 * sweep's units, a study's starts or cases): one a CPU the calling thread
 * may use, at most one a unit and FPM_MAX_THREADS; at least 1. */
int fpm_cpus_threads(int units);

/* pthread_create with every signal blocked in the new thread, so that
 * signals reach the threads that handle them; 0 or pthread_create's code. */
int fpm_thread_start(pthread_t *t, void *(*fn)(void *), void *arg);

#ifdef __cplusplus
}
#endif
#endif
