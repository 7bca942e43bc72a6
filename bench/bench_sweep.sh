#!/usr/bin/env bash
# bench_sweep.sh — points per second of `flexpm sweep` on one rank and on
# two (mpirun -n 2), and the parallel efficiency, for the 24-point
# stiffness sweep of bench/sweep_bench.yaml; then the same for the
# re-optimized material comparison (configs/sweep_materials.yaml, nine
# materials, one optimization each from the study's own start: nine units
# of work).  bench/bench_parallel.sh gives the speed-ups of whole commands.
# Two times, best of REPEAT runs: the sweep's own wall time (the "in X s"
# of its summary line: loading, MPI_Init and process start excluded) gives
# the points per second; the whole command's wall time is shown beside it,
# since MPI_Init alone takes about half a second on this machine.
#
#   bash bench/bench_sweep.sh [BUILD/flexpm [REPEAT (default 3)]]
set -u
SRC=$(cd "$(dirname "$0")/.." && pwd)
FLEXPM=${1:-$SRC/build/flexpm}
REPEAT=${2:-3}
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1
mpi() { mpirun --allow-run-as-root --oversubscribe -n "$@"; }

# best_time RANKS SWEEP [--set ...]: "SWEEP_S COMMAND_S", the best run.
best_time() {
  local ranks=$1 sweep=$2 best= cmd= t0 t1 dt i
  shift 2
  for i in $(seq "$REPEAT"); do
    rm -rf "$TMP/out"
    t0=$(date +%s.%N)
    if [ "$ranks" = 1 ]; then
      "$FLEXPM" sweep "$sweep" -o "$TMP/out" "$@" >"$TMP/log" 2>/dev/null || return 1
    else
      mpi "$ranks" "$FLEXPM" sweep "$sweep" -o "$TMP/out" "$@" >"$TMP/log" 2>/dev/null || return 1
    fi
    t1=$(date +%s.%N)
    dt=$(sed -n 's/.* in \([0-9.]*\) s on .*/\1/p' "$TMP/log")
    if [ -z "$best" ] || awk -v d="$dt" -v b="$best" 'BEGIN { exit !(d < b) }'; then
      best=$dt
      cmd=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
    fi
  done
  echo "$best $cmd"
}

report() {
  local label=$1 points=$2
  set -- $3 $4
  awk -v l="$label" -v n="$points" -v a="$1" -v ca="$2" -v b="$3" -v cb="$4" 'BEGIN {
    printf "%-30s %6d %7.1f %7.2f %7.1f %7.1f %7.2f %7.1f %7.2f\n", l, n, a, n / a, ca, b, n / b, cb,
           (a / b) / 2 }'
}


printf "%-30s %6s %7s %7s %7s %7s %7s %7s %7s\n" sweep points 1r_s pts/s 1r_cmd 2r_s pts/s 2r_cmd effic.
t1=$(best_time 1 "$SRC/bench/sweep_bench.yaml") && t2=$(best_time 2 "$SRC/bench/sweep_bench.yaml") &&
  report "stiffness (24 points)" 24 "$t1" "$t2"
REPEAT=1
t1=$(best_time 1 "$SRC/configs/sweep_materials.yaml") &&
  t2=$(best_time 2 "$SRC/configs/sweep_materials.yaml") &&
  report "materials, re-optimized (9)" 9 "$t1" "$t2"
