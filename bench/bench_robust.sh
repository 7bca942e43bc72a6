#!/usr/bin/env bash
# bench_robust.sh — what a robust study costs: the servo co-design's first
# EVALS evaluations (default 3) from its nominal optimum, nominally
# (codesign_servo.yaml, one case) and over the 24 cases of
# codesign_robust.yaml: on one process bound to one CPU (taskset -c 0:
# the cases one after the other), on one process that may use this
# machine's CPUs (the cases on one thread a CPU, src/study/cases_threads.c),
# and on two ranks (mpirun -n 2, the cases of every evaluation shared over
# the ranks).  Prints the times, the cost of the robust study in nominal
# studies on one CPU (ideal: 24, the number of cases) and what the threads
# and the ranks buy over one CPU (ideal: the CPUs, the ranks).  Times are whole commands,
# best of REPEAT runs (default 1); MPI start-up (about 0.15 s here) is
# inside the ranks' time.
#
#   bash bench/bench_robust.sh [BUILD/flexpm [EVALS [REPEAT]]]
set -u
SRC=$(cd "$(dirname "$0")/.." && pwd)
FLEXPM=${1:-$SRC/build/flexpm}
EVALS=${2:-3}
REPEAT=${3:-1}
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1
SETS=(--set "optimizer.max_evals=$EVALS" --set optimizer.algorithm=LD_SLSQP --quiet --no-report)

# best RANKS STUDY [--set ...]: the best wall time in seconds.
best() {
  local ranks=$1 study=$2 b= t0 t1 dt i
  shift 2
  for i in $(seq "$REPEAT"); do
    rm -rf "$TMP/out"
    t0=$(date +%s.%N)
    if [ "$ranks" = 1 ]; then "$FLEXPM" optimize "$study" -o "$TMP/out" "$@" >/dev/null 2>&1 || return 1
    elif [ "$ranks" = cpu1 ]; then
      taskset -c 0 "$FLEXPM" optimize "$study" -o "$TMP/out" "$@" >/dev/null 2>&1 || return 1
    else mpirun --allow-run-as-root --oversubscribe -n "$ranks" "$FLEXPM" optimize "$study" \
           -o "$TMP/out" "$@" >/dev/null 2>&1 || return 1; fi
    t1=$(date +%s.%N)
    dt=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
    if [ -z "$b" ] || awk -v d="$dt" -v b="$b" 'BEGIN { exit !(d < b) }'; then b=$dt; fi
  done
  echo "$b"
}
tn=$(best cpu1 "$SRC/configs/codesign_servo.yaml" "${SETS[@]}" --set study.start=servo_optimum.yaml) ||
  { echo "bench_robust: the nominal study failed" >&2; exit 1; }
t0=$(best cpu1 "$SRC/configs/codesign_robust.yaml" "${SETS[@]}") ||
  { echo "bench_robust: the robust study on one CPU failed" >&2; exit 1; }
t1=$(best 1 "$SRC/configs/codesign_robust.yaml" "${SETS[@]}") ||
  { echo "bench_robust: the robust study failed" >&2; exit 1; }
printf 'nominal study (1 case), %s evaluations, one CPU: %8.2f s\n' "$EVALS" "$tn"
printf 'robust study (24 cases), one CPU:              %8.2f s  = %.1f nominal studies (ideal 24)\n' \
  "$t0" "$(awk -v a="$t0" -v b="$tn" 'BEGIN { print a / b }')"
printf 'robust study (24 cases), one process, %d CPUs:  %8.2f s  %.2f× one CPU (the cases on one thread a CPU)\n' \
  "$(nproc)" "$t1" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print a / b }')"
if command -v mpirun >/dev/null; then
  t2=$(best 2 "$SRC/configs/codesign_robust.yaml" "${SETS[@]}") ||
    { echo "bench_robust: the robust study under mpirun failed" >&2; exit 1; }
  printf 'robust study (24 cases), 2 ranks:              %8.2f s  %.2f× one CPU\n' \
    "$t2" "$(awk -v a="$t0" -v b="$t2" 'BEGIN { print a / b }')"
fi
