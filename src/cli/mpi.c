/* mpi.c — MPI for the commands that can share their work over ranks
 * (sweep, optimize): initialized only when mpirun started the process, so
 * that a plain run needs no MPI runtime; with MPI_THREAD_MULTIPLE when the
 * library has it (rank 0's dispatcher thread, flexpm/mpi_work.h); and the
 * start-up measured, for sweep.db and study.db and the progress line.
 *
 * Start-up is what a rank pays before it can work: mpirun's own start and
 * the launch of the ranks (from mpirun's start to this process's, read
 * from /proc at a resolution of 10 ms) and MPI_Init.  Open MPI's MPI_Init
 * probes every transport it was built with (UCX, PSM2, OFI): on a machine
 * without such a fabric that took 0.35 of its 0.45 s here, to end on ob1
 * anyway.  flexpm sends a few kB per point or evaluation, for which the
 * fabric does not matter, so under Open MPI it asks for ob1 (shared memory
 * and TCP) unless OMPI_MCA_pml says otherwise (docs/sweeps.md#mpi).
 *
 * MPI_Finalize took 48 ms of a 2-rank hello here, 41 of them waiting for
 * the PMIx server's answer to its fence: PMIx 4 talks to the local server
 * (mpirun or its daemon) over a loopback TCP socket without TCP_NODELAY,
 * so a small message queued behind an unacknowledged one waits for the
 * server's delayed ACK (40 ms on Linux).  After MPI_Init each rank sets
 * TCP_NODELAY on its loopback TCP sockets (flexpm/sockets.h; flexpm opens
 * no other): MPI_Finalize then takes 6 ms.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "flexpm/clock.h"
#include "flexpm/cpus.h"
#include "fpm_version.h"
#if FPM_HAVE_MPI
#include <mpi.h>

#include "flexpm/sockets.h"
#endif

#if FPM_HAVE_MPI
static int launched_by_mpirun(void)
{
  return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK");
}

/* When process pid started, in seconds since boot (/proc/PID/stat field
 * 22), or NaN. */
static double proc_start_s(long pid)
{
  char path[64], buf[1024];
  snprintf(path, sizeof path, "/proc/%ld/stat", pid);
  FILE *f = fopen(path, "r");
  size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
  if (f) fclose(f);
  buf[n] = 0;
  const char *p = strrchr(buf, ')'); /* the command name may hold spaces */
  unsigned long long ticks;
  long hz = sysconf(_SC_CLK_TCK);
  for (int field = 2; p && field < 22; field++)
    p = strchr(p + 1, ' ');
  if (!p || hz <= 0 || sscanf(p + 1, "%llu", &ticks) != 1) return NAN;
  return (double)ticks / (double)hz;
}

/* Seconds since boot, on the clock of /proc's start times. */
static double boot_now(void)
{
#ifdef CLOCK_BOOTTIME
  struct timespec t;
  if (clock_gettime(CLOCK_BOOTTIME, &t) == 0) return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
#endif
  return NAN;
}

/* From the launcher's start (the parent: mpirun, or its daemon on other
 * nodes) to now; this process's own age alone when the parent is older
 * than a launch takes (a resident daemon) or /proc is not there. */
static double since_launch(void)
{
  double now = boot_now(), self = proc_start_s((long)getpid()),
         parent = proc_start_s((long)getppid());
  if (!isfinite(now) || !isfinite(self)) return NAN;
  if (isfinite(parent) && self - parent >= 0 && self - parent < 5.0) return now - parent;
  return now - self;
}
#endif

void fpm_cli_mpi_start(fpm_cli_mpi *w)
{
  memset(w, 0, sizeof *w);
  w->ranks = 1;
#if FPM_HAVE_MPI
  if (!launched_by_mpirun()) return;
  if (getenv("OMPI_COMM_WORLD_SIZE")) setenv("OMPI_MCA_pml", "ob1", 0);
  int provided;
  double t0 = fpm_clock_monotonic();
  MPI_Init_thread(NULL, NULL, MPI_THREAD_MULTIPLE, &provided);
  w->init_s = fpm_clock_monotonic() - t0;
  fpm_loopback_nodelay();
  MPI_Comm_rank(MPI_COMM_WORLD, &w->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w->ranks);
  MPI_Comm node;
  if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node) ==
      MPI_SUCCESS) {
    MPI_Comm_size(node, &w->node_ranks);
    MPI_Comm_free(&node);
  }
  double s = since_launch();
  w->startup_s = isfinite(s) && s >= w->init_s ? s : w->init_s;
#endif
}

int fpm_cli_mpi_agree(const fpm_cli_mpi *w, int rc)
{
#if FPM_HAVE_MPI
  if (w->ranks > 1) MPI_Allreduce(MPI_IN_PLACE, &rc, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#else
  (void)w;
#endif
  return rc;
}

int fpm_cli_mpi_share(const fpm_cli_mpi *w, char **buf, size_t *len)
{
#if FPM_HAVE_MPI
  if (w->ranks <= 1) return 0;
  unsigned long n = w->rank == 0 ? (unsigned long)*len : 0;
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
  if (w->rank != 0) {
    *len = (size_t)n;
    *buf = malloc(n + 1);
  }
  int ok = *buf != NULL;
  MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (!ok) return -1;
  MPI_Bcast(*buf, (int)n, MPI_BYTE, 0, MPI_COMM_WORLD);
#else
  (void)w;
  (void)buf;
  (void)len;
#endif
  return 0;
}

void fpm_cli_mpi_cores_note(const fpm_cli_mpi *w, const char *command, FILE *out)
{
  const int online = fpm_cpus_online();
  if (w->node_ranks < 1 || fpm_cpus_mask() != 1 || online < 2 * w->node_ranks) return;
  char who[64] = "the rank";
  if (w->node_ranks > 1) snprintf(who, sizeof who, "each of the %d ranks", w->node_ranks);
  fprintf(out,
          "flexpm %s: mpirun bound %s on this machine to one of its %d CPUs; `mpirun -n %d` "
          "would use them all, or `--map-by slot:PE=2` two for each rank (its output samples "
          "on the second)\n",
          command, who, online, online);
}

const char *fpm_cli_ranks_note(int ranks, int threads, double efficiency, double startup_s)
{
  static char buf[128];
  buf[0] = 0;
  if (ranks <= 1 && threads > 1)
    snprintf(buf, sizeof buf, " (%d threads)", threads);
  else if (ranks > 1 && isfinite(efficiency))
    snprintf(buf, sizeof buf, " (parallel efficiency %.2f, MPI start-up %.2f s)", efficiency,
             startup_s);
  else if (ranks > 1)
    snprintf(buf, sizeof buf, " (MPI start-up %.2f s)", startup_s);
  return buf;
}

int fpm_cli_mpi_stop(int rc)
{
#if FPM_HAVE_MPI
  int on = 0;
  MPI_Initialized(&on);
  if (on) MPI_Finalize();
#endif
  return rc;
}
