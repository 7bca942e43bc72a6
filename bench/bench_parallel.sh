#!/usr/bin/env bash
# bench_parallel.sh — what `mpirun -n R` buys (issue 16), as ratios in one
# run: the time of each command on one process over its time on R ranks
# (default 2, this machine's cores), for
#   - the material comparison (configs/sweep_materials.yaml: nine
#     re-optimizations, not chained: nine units of work);
#   - a 40-point re-optimized stiffness front (bench/front_stiffness.yaml:
#     one chain, cut into R segments by default), against one process
#     with the default (one chain) and with the same segments;
#   - the 4-start multistart of the gains study;
#   - the 10-point stiffness sweep, too small to gain (its note);
# and the start-up: mpirun alone, and flexpm's MPI start-up with ob1 (its
# default) and with Open MPI's own choice of PML (OMPI_MCA_pml=^v).
#
# Each time is the whole command (report included, as a user runs it), the
# best of REPEAT runs; beside it the run's own time (the "in X s" of the
# summary: no process start, MPI start-up, loading or report).  Two
# baselines: one process ("1p"), which makes its output samples on a second
# core where one is free (src/sim/samples.c) and runs a multistart study's
# starts and a sweep's units on threads (src/opt/threads.c,
# src/sweep/sweep_threads.c), and one rank ("1r",
# `mpirun -n 1`, which binds the rank to one core, as it binds each of the
# R ranks, so that no rank has a core for its samples): "×1p" is what
# mpirun buys over the plain command on this machine, "×1r" what the
# second rank buys over the first, "1r/1p" what the plain command's
# threads (its samples, a study's starts, a sweep's units) buy over one
# rank.  "eff" is
# the parallel efficiency recorded in sweep.db/study.db (the one-rank time
# estimated from the work measured on the ranks, over R × the run's time).
# On a shared machine other work slows a parallel run most: before each
# run the script waits (at most QUIET s, default 120) for a quiet machine,
# and "other" is the CPU others took during the worst of the runs of that
# row, in cores.
#
#   bash bench/bench_parallel.sh [BUILD/flexpm [RANKS [REPEAT (1)]]]
set -u
SRC=$(cd "$(dirname "$0")/.." && pwd)
FLEXPM=${1:-$SRC/build/flexpm}
R=${2:-2}
REPEAT=${3:-1}
QUIET=${QUIET:-120}
TMP=$(mktemp -d) || exit 1
trap 'rm -rf "$TMP"' EXIT
export OPENBLAS_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
HZ=$(getconf CLK_TCK)
now() { date +%s.%N; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
busy() { awk '/^cpu / { print $2 + $3 + $4 + $7 + $8 }' /proc/stat; }   # jiffies, all CPUs

# Wait until less than 0.15 of a core is busy for 2 s in a row.
quiet() {
  local t=0 calm=0 b0 b1
  while [ "$t" -lt "$QUIET" ] && [ "$calm" -lt 2 ]; do
    b0=$(busy); sleep 1; b1=$(busy); t=$((t + 1))
    if [ $((b1 - b0)) -lt $((HZ * 15 / 100)) ]; then calm=$((calm + 1)); else calm=0; fi
  done
}

echo 0 >"$TMP/other"
# run RANKS CMD...: "COMMAND_S RUN_S" of the best of REPEAT runs, whose
# output directory is $TMP/best and summary $TMP/log; $TMP/other: the
# largest CPU (cores) others used during one of the runs of the row.
run() {
  local ranks=$1 best= bestrun= t0 t1 dt i b0 b1 ours other
  shift
  for i in $(seq "$REPEAT"); do
    rm -rf "$TMP/out"
    quiet
    b0=$(busy); t0=$(now)
    if [ "$ranks" = 1 ]; then
      /usr/bin/time -f "%U %S" -o "$TMP/cpu" "$FLEXPM" "$@" -o "$TMP/out" >"$TMP/log" 2>/dev/null || return 1
    else   # "r1": one rank
      /usr/bin/time -f "%U %S" -o "$TMP/cpu" mpirun --oversubscribe -n "${ranks#r}" "$FLEXPM" "$@" \
        -o "$TMP/out" >"$TMP/log" 2>/dev/null || return 1
    fi
    t1=$(now); b1=$(busy)
    dt=$(sub "$t0" "$t1")
    ours=$(awk '{ print $1 + $2 }' "$TMP/cpu")
    other=$(awk -v b="$((b1 - b0))" -v hz="$HZ" -v o="$ours" -v t="$dt" 'BEGIN { x = (b / hz - o) / t; printf "%.2f", x < 0 ? 0 : x }')
    awk -v a="$(cat "$TMP/other")" -v b="$other" 'BEGIN { print (b > a ? b : a) }' >"$TMP/other.new"
    mv "$TMP/other.new" "$TMP/other"
    if [ -z "$best" ] || awk -v d="$dt" -v b="$best" 'BEGIN { exit !(d < b) }'; then
      best=$dt
      bestrun=$(sed -n 's/.* in \([0-9.]*\) s on .*/\1/p' "$TMP/log" | head -1)
      rm -rf "$TMP/best"; mv "$TMP/out" "$TMP/best"; cp "$TMP/log" "$TMP/best.log"
    fi
  done
  echo "$best ${bestrun:-nan}"
}

meta() {
  python3 -c 'import sqlite3,sys; r=sqlite3.connect(sys.argv[1]).execute("select value from meta where key=?", (sys.argv[2],)).fetchone(); print(r[0] if r else "nan")' "$1" "$2"
}
db() { if [ -f "$TMP/best/sweep.db" ]; then echo "$TMP/best/sweep.db"; else echo "$TMP/best/study.db"; fi; }

row() {   # LABEL "CMD RUN" of one process, of one rank, of R ranks; EFF
  set -- "$1" $2 $3 $4 "$5"
  awk -v l="$1" -v a="$2" -v ar="$3" -v m="$4" -v mr="$5" -v b="$6" -v br="$7" -v e="$8" -v o="$(cat "$TMP/other")" 'BEGIN {
    printf "%-31s %5.2f %5.2f %5.2f %5.2f %5.2f | %5.2f %5.2f %5.2f %5.2f %5.2f | %5.2f | %4.2f %4.2f\n",
      l, a, m, b, a / b, m / b, ar, mr, br, ar / br, mr / br, m / a, e, o }'
  echo 0 >"$TMP/other"
}

echo "== start-up (R = $R ranks)"
t0=$(now); mpirun --oversubscribe -n "$R" /bin/true; t1=$(now)
echo "mpirun -n $R /bin/true: $(sub "$t0" "$t1") s (the launcher alone)"
printf 'sweep:\n  system: %s\naxes:\n  - {key: link.youngs_modulus, values: [73e9]}\n' \
  "$SRC/configs/rigid.yaml" >"$TMP/tiny.yaml"
tiny=(sweep "$TMP/tiny.yaml" --no-report --quiet)
a=$(run 1 "${tiny[@]}") || exit 1
b=$(run "$R" "${tiny[@]}") || exit 1
s1=$(meta "$(db)" mpi_startup_s)
c=$(OMPI_MCA_pml=^v run "$R" "${tiny[@]}") || exit 1
s2=$(meta "$(db)" mpi_startup_s)   # of the best run of each
awk -v a="${a% *}" -v b="${b% *}" -v c="${c% *}" -v s1="$s1" -v s2="$s2" -v r="$R" 'BEGIN {
  printf "a 1-point sweep: %.2f s on one process, %.2f s on %d ranks (ob1, flexpm'"'"'s default): %.2f s more;\n", a, b, r, b - a
  printf "  measured in the ranks, mpirun'"'"'s start to the end of MPI_Init: %.2f s with ob1, %.2f s with Open MPI'"'"'s own choice (%.2f s command)\n", s1, s2, c }'

# What the hardware gives: the 4-start study alone (one process: its
# starts on threads; then on one core), then R copies at once, each bound
# to a core of its own as mpirun binds the ranks.
quiet
t0=$(now); "$FLEXPM" optimize "$SRC/configs/study_gains.yaml" --set optimizer.multistart=4 -o "$TMP/h0" --quiet --no-report; t1=$(now)
quiet
rm -rf "$TMP/h0"
t4=$(now); taskset -c 0 "$FLEXPM" optimize "$SRC/configs/study_gains.yaml" --set optimizer.multistart=4 -o "$TMP/h0" --quiet --no-report; t5=$(now)
quiet
t2=$(now)
for i in $(seq "$R"); do
  taskset -c $(((i - 1) % $(nproc))) "$FLEXPM" optimize "$SRC/configs/study_gains.yaml" \
    --set optimizer.multistart=4 -o "$TMP/h$i" --quiet --no-report &
done
wait
t3=$(now)
awk -v a="$(sub "$t0" "$t1")" -v c="$(sub "$t4" "$t5")" -v b="$(sub "$t2" "$t3")" -v r="$R" 'BEGIN {
  printf "the hardware: one study %.2f s alone (%.2f s on one core), %d at once, a core each, %.2f s:\n", a, c, r, b
  printf "  at most %.2f× from %d ranks over one process, %.2f× over one core\n", r * a / b, r, r * c / b }'

echo
echo "== speed-ups: times [s] of one process (1p), one rank (1r) and $R ranks (R)"
printf "%-31s %5s %5s %5s %5s %5s | %5s %5s %5s %5s %5s | %5s | %4s %4s\n" "command, then its run:" \
  "1p" "1r" "R" "×1p" "×1r" "1p" "1r" "R" "×1p" "×1r" "1r/1p" "eff" "oth."
mat=(sweep "$SRC/configs/sweep_materials.yaml")
a=$(run 1 "${mat[@]}") || exit 1
m=$(run r1 "${mat[@]}") || exit 1
cp "$(db)" "$TMP/materials1.db"
b=$(run "$R" "${mat[@]}") || exit 1
row "materials (9 re-optimized)" "$a" "$m" "$b" "$(meta "$(db)" parallel_efficiency)"

front=(sweep "$SRC/bench/front_stiffness.yaml")
b=$(run "$R" "${front[@]}") || exit 1
e=$(meta "$(db)" parallel_efficiency)
k=$(meta "$(db)" segments)
a=$(run 1 "${front[@]}") || exit 1
m=$(run r1 "${front[@]}") || exit 1
row "front, 40 re-opt.: vs 1 chain" "$a" "$m" "$b" "$e"
a=$(run 1 "${front[@]}" --set sweep.segments="$k") || exit 1
m=$(run r1 "${front[@]}" --set sweep.segments="$k") || exit 1
row "front: vs the same $k segments" "$a" "$m" "$b" "$e"

ms=(optimize "$SRC/configs/study_gains.yaml" --set optimizer.multistart=4)
a=$(run 1 "${ms[@]}") || exit 1
m=$(run r1 "${ms[@]}") || exit 1
b=$(run "$R" "${ms[@]}") || exit 1
row "multistart, 4 starts (gains)" "$a" "$m" "$b" "$(meta "$(db)" parallel_efficiency)"

st=(sweep "$SRC/configs/sweep_stiffness.yaml")
a=$(run 1 "${st[@]}") || exit 1
m=$(run r1 "${st[@]}") || exit 1
b=$(run "$R" "${st[@]}") || exit 1
row "stiffness, 10 plain points" "$a" "$m" "$b" "$(meta "$(db)" parallel_efficiency)"
grep -h "too small" "$TMP/best.log" || true

# What each rank count buys the material sweep: its nine units as measured
# on one rank, handed out as rank 0 does (equal estimates: in order, to
# the first rank free), without start-up or the sharing of a machine.
echo
python3 - "$TMP/materials1.db" <<'PY'
import heapq, sqlite3, sys
t = [r[0] for r in sqlite3.connect(sys.argv[1]).execute("select wall_s from cases order by iteration")]
cells = []
for r in range(1, 10):
    h = [0.0] * r
    for x in t:
        heapq.heappush(h, heapq.heappop(h) + x)
    cells.append("%d: %.1f×" % (r, sum(t) / max(h)))
print("materials, the most each rank count can buy (largest unit %.1f of %.1f s): %s"
      % (max(t), sum(t), ", ".join(cells)))
PY
