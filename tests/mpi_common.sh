# mpi_common.sh — sourced by the MPI tests: skip (exit 77) unless flexpm was
# built with MPI and mpirun exists; a temporary directory $TMP removed at
# exit; mpi2 CMD... runs CMD on 2 ranks; estimate_bounds checks a parallel
# run's one-rank estimate.  As root Open MPI needs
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

# estimate_bounds PARALLEL.db SERIAL.db: the one-rank estimate of the
# parallel run (rank 0's wall time, less its sleep waiting for the others,
# with every rank's points or evaluations in place of its own) holds every
# point's time and at most rank 0's waking time more; rank 0's wait is in
# [0, wall_s]; serially it is 0 and the estimate is the wall time.
estimate_bounds() {
  python3 - "$1" "$2" <<'PY'
import sqlite3, sys
def get(db):
    c = sqlite3.connect(db)
    m = dict(c.execute("select key, value from meta"))
    return {k: float(m[k]) for k in ("wall_s", "serial_estimate_s", "rank0_wait_s")}, \
        c.execute("select total(wall_s) from cases").fetchone()[0]
(p, work), (s, swork) = get(sys.argv[1]), get(sys.argv[2])
eps = 1e-12 * (p["wall_s"] + work)  # sums taken in another order
# Serially the points' times cancel, to the rounding of their sum.
ok = s["rank0_wait_s"] == 0 and abs(s["serial_estimate_s"] - s["wall_s"]) <= 1e-12 * (s["wall_s"] + swork) and \
    0 <= p["rank0_wait_s"] <= p["wall_s"] and \
    work - eps <= p["serial_estimate_s"] <= p["wall_s"] - p["rank0_wait_s"] + work + eps
if not ok: print("parallel", p, "points", work, "serial", s)
sys.exit(0 if ok else 1)
PY
}
