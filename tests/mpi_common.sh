# mpi_common.sh — sourced by the MPI tests: skip (exit 77) unless flexpm was
# built with MPI and mpirun exists; a temporary directory $TMP removed at
# exit; mpi2 CMD... runs CMD on 2 ranks.  As root Open MPI needs
# --allow-run-as-root; --oversubscribe lets 2 ranks run on any machine; one
# BLAS thread per rank (the matrices are tiny).
# Expects HAVE_MPI (true/false) and SRC (the source root) to be set.
if [ "${HAVE_MPI:-false}" != true ]; then echo "flexpm built without MPI: skipped"; exit 77; fi
MPIRUN=$(command -v mpirun) || { echo "no mpirun: skipped"; exit 77; }
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1
# Under AddressSanitizer (.ci/hardening) Open MPI's own allocations in the
# ranks are reported as leaks.  .ci/lsan.supp suppresses them by library
# (leak detection stays on for flexpm's code), unless the caller gave its
# own suppressions.  Matching a library needs whole allocation stacks: the
# MCA components that allocate are unloaded by MPI_Finalize and the fast
# unwinder stops at them, hence fast_unwind_on_malloc=0 (slower mallocs,
# so only in these tests).  Both variables are inert without ASan.
case ":${LSAN_OPTIONS:-}:" in
  *:suppressions=*) ;;
  *) export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=${SRC:-.}/.ci/lsan.supp" ;;
esac
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0"
mpi2() { "$MPIRUN" --allow-run-as-root --oversubscribe -n 2 "$@"; }
