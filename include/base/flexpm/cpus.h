/* flexpm/cpus.h — the CPUs this process may run on and the machine has:
 * a run makes its output samples on a second CPU only where it may use
 * one (src/sim/samples.c), and a rank of mpirun, bound to one core, may
 * not (docs/sweeps.md#mpi); a thread that shares the process's CPUs with
 * others (a sweep's points on threads) counts its share only. */
#ifndef FLEXPM_CPUS_H
#define FLEXPM_CPUS_H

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

#ifdef __cplusplus
}
#endif
#endif
