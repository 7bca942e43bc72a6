# mpi_common.sh — sourced by the MPI tests: skip (exit 77) unless flexpm was
# built with MPI and mpirun exists; a temporary directory $TMP removed at
# exit; mpi2 CMD... runs CMD on 2 ranks.  As root Open MPI needs
# --allow-run-as-root; --oversubscribe lets 2 ranks run on any machine; one
# BLAS thread per rank (the matrices are tiny).
# Expects HAVE_MPI (true/false) to be set.
if [ "${HAVE_MPI:-false}" != true ]; then echo "flexpm built without MPI: skipped"; exit 77; fi
MPIRUN=$(command -v mpirun) || { echo "no mpirun: skipped"; exit 77; }
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1
mpi2() { "$MPIRUN" --allow-run-as-root --oversubscribe -n 2 "$@"; }
