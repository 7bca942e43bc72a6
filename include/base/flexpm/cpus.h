/* flexpm/cpus.h — the CPUs this process may run on and the machine has:
 * a run makes its output samples on a second CPU only where it may use
 * one (src/sim/samples.c), and a rank of mpirun, bound to one core, may
 * not (docs/sweeps.md#mpi). */
#ifndef FLEXPM_CPUS_H
#define FLEXPM_CPUS_H

#ifdef __cplusplus
extern "C" {
#endif

/* The CPUs of this process's affinity mask (sched_getaffinity); 1 when it
 * cannot be read. */
int fpm_cpus_available(void);

/* The CPUs online on this machine; 1 when the number cannot be read. */
int fpm_cpus_online(void);

#ifdef __cplusplus
}
#endif
#endif
