/* mpi.c — MPI for the commands that can share their work over ranks
 * (sweep, optimize): initialized only when mpirun started the process, so
 * that a plain run needs no MPI runtime. */
#include <stdlib.h>

#include "cli.h"
#include "fpm_version.h"
#if FPM_HAVE_MPI
#include <mpi.h>
#endif

static int launched_by_mpirun(void)
{
  return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK");
}

void fpm_cli_mpi_start(int *rank, int *ranks)
{
  *rank = 0;
  *ranks = 1;
#if FPM_HAVE_MPI
  if (launched_by_mpirun()) {
    MPI_Init(NULL, NULL);
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, ranks);
  }
#endif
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
