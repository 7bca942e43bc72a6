#!/usr/bin/env bash
# bench_speed.sh — the speed targets of docs/performance.md in one command:
#
#   1. bench_sim: aluminium r = 3, rtol 1e-8, median, and per step
#                                                           (target <= 10 ms)
#   2. the whole process `flexpm simulate configs/aluminium.yaml`, median
#      of RUNS, beside `flexpm --version` (the start-up)    (target <= 20 ms)
#   3. bench_sens: 7-parameter forward sensitivities over a plain run
#                                                           (target <= 3x)
#   4. bench_sim: paper.yaml (the voltage saturates) over aluminium
#                                                           (target <= 5x)
#   5. the co-design study `flexpm optimize configs/codesign.yaml`, median
#      of 3                                                 (target <= 3 s)
#
# Each figure is measured in this run, and 3 and 4 are ratios within one
# benchmark; the ratio of 1 to the rigid model (bench_sim's x_rigid) makes
# it comparable across machines.  Run it on a quiet machine.
#
#   bash bench/bench_speed.sh [BUILD_DIR (build) [RUNS (20)]]
set -eu
SRC=$(cd "$(dirname "$0")/.." && pwd)
B=$(cd "${1:-$SRC/build}" && pwd)
RUNS=${2:-20}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1

# median N CMD...: the median wall time of N runs, in ms: by hyperfine
# without a shell where it is installed (Debian's hyperfine), else timed
# around each run by this shell (which adds its fork and exec, ~5 ms here).
median() {
  local n=$1 i t0 t1
  shift
  if command -v hyperfine >/dev/null; then
    hyperfine -N -w 3 -r "$n" --export-csv "$TMP/h.csv" -- "$(printf '%q ' "$@")" >/dev/null 2>&1 &&
      awk -F, 'NR == 2 { printf "%.1f\n", 1e3 * $4 }' "$TMP/h.csv" && return   # column 4: median [s]
  fi
  for i in $(seq "$n"); do
    t0=$(date +%s%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s%N)
    echo $(((t1 - t0) / 1000))
  done | sort -n | awk '{ v[NR] = $1 } END { printf "%.1f", (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) / 1000 }'
}

"$B/bench/bench_sim" 2 >"$TMP/sim"
"$B/bench/bench_sens" 2 >"$TMP/sens"
cfg=$SRC/configs/aluminium.yaml
sim_ms=$(median "$RUNS" "$B/flexpm" simulate "$cfg" -o "$TMP/a" --quiet)
ver_ms=$(median "$RUNS" "$B/flexpm" --version)
rm -rf "$TMP/c"
opt_ms=$(median 3 sh -c "rm -rf '$TMP/c'; '$B/flexpm' optimize '$SRC/configs/codesign.yaml' -o '$TMP/c' --quiet --no-report")

cat "$TMP/sim"
echo
cat "$TMP/sens"
echo
awk -v sim="$sim_ms" -v ver="$ver_ms" -v opt="$opt_ms" '
  FILENAME ~ /sim$/ && /^aluminium, no PZT/ && /embedded/ { al = $(NF - 5); alx = $(NF - 4); alst = $(NF - 2); alrhs = $(NF - 1) }
  FILENAME ~ /sim$/ && /^paper, PZT on/ && /embedded/ { pa = $(NF - 5) }
  FILENAME ~ /sim$/ && /^  samples on a 2nd thread/ && !th { th = $(NF - 5) }
  FILENAME ~ /sens$/ && /^aluminium, no PZT, r = 3/ { sx = $(NF - 1); si = $(NF - 2) }
  FILENAME ~ /sens$/ && /^paper, PZT on, r = 2/ { px = $(NF - 1); pi = $(NF - 2) }
  END {
    printf "%-58s %12s %10s\n", "target", "measured", "target"
    printf "%-58s %9.2f ms %10s\n", "1. bench_sim aluminium r = 3, rtol 1e-8, median", al, "<= 10 ms"
    printf "%-58s %12s\n", "   the same over the rigid model in this run", sprintf("%.2fx", alx)
    printf "%-58s %9.2f us\n", sprintf("   per step (%d steps, %d RHS)", alst, alrhs), 1e3 * al / alst
    printf "%-58s %9.2f ms\n", "   the same with the samples on a 2nd thread (as simulate)", th
    printf "%-58s %9.1f ms %10s\n", "2. flexpm simulate configs/aluminium.yaml, whole process", sim, "<= 20 ms"
    printf "%-58s %9.1f ms\n", "   flexpm --version (start-up alone)", ver
    printf "%-58s %11.2fx %10s\n", "3. 7-parameter sensitivities / plain run (aluminium r = 3)", sx, "<= 3x"
    printf "%-58s %12s\n", sprintf("   of which CVODES integrates %d (no PZT: 3 stay zero)", si), ""
    printf "%-58s %11.2fx\n", sprintf("   the paper design, PZT on, r = 2 (%d integrated)", pi), px
    printf "%-58s %11.2fx %10s\n", "4. paper.yaml (saturating) / aluminium, bench_sim", pa / al, "<= 5x"
    printf "%-58s %10.2f s %10s\n", "5. flexpm optimize configs/codesign.yaml, median of 3", opt / 1000, "<= 3 s"
  }' "$TMP/sim" "$TMP/sens"
