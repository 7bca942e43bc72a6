# threads_common.sh — sourced by the tests of runs on the threads of one
# process (tests/optimize/test_optimize_threads.sh,
# tests/sweep/test_sweep_threads.sh): skip (exit 77) unless this process
# may use two CPUs or more ($cpus: how many), a temporary directory $TMP
# removed at exit, one BLAS thread, and ok/bad to report a check ($fail).
cpus=$(python3 -c 'import os; print(len(os.sched_getaffinity(0)))')
[ "$cpus" -ge 2 ] || { echo "skipped: this process may use one CPU"; exit 77; }
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1
fail=0
ok() { echo "ok: $1"; }
bad() { echo "not ok: $1"; fail=1; }
