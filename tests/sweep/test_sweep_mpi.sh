#!/usr/bin/env bash
# test_sweep_mpi.sh — a sweep run serially and with `mpirun -n 2` writes the
# same sweep.csv and sweep.json, byte for byte: the stiffness sweep (one
# point per unit of work), and a re-optimized chain of three points, which
# 2 ranks cut into 2 segments by default: the serial run with --set
# sweep.segments=2 gives the same bytes, and sweep.json, sweep.db and the
# summary line say so.  (How chains and segments make units, for two axes
# too, is checked in test_sweep.c.)  The CPUs of a rank, recorded and, where
# CPUs are idle, the note that says so.  Ranks that may use 2 CPUs each
# (unbound, --threads 2) evaluate their units on 2 threads: the same bytes
# (meta.threads 2 where the machine has 2 CPUs).  Then the material sweep on 2 ranks:
# materials are not chained, and every re-optimized row is feasible.
#
#   bash tests/sweep/test_sweep_mpi.sh BUILD/flexpm SOURCE_ROOT HAVE_MPI
#
# Exit 77 (skipped) when flexpm was built without MPI or mpirun is absent.
set -u
FLEXPM=$1 SRC=$2 HAVE_MPI=${3:-false}
. "$(dirname "$0")/../mpi_common.sh"
fail=0
for sweep in configs/sweep_stiffness.yaml; do
  name=$(basename "$sweep" .yaml)
  "$FLEXPM" sweep "$SRC/$sweep" -o "$TMP/$name.serial" --quiet || { echo "not ok: serial $sweep"; fail=1; continue; }
  mpi2 "$FLEXPM" sweep "$SRC/$sweep" -o "$TMP/$name.mpi" --quiet || { echo "not ok: mpirun $sweep"; fail=1; continue; }
  for f in sweep.csv sweep.json; do
    if cmp -s "$TMP/$name.serial/$f" "$TMP/$name.mpi/$f"; then
      echo "ok: $sweep $f identical ($(wc -l <"$TMP/$name.serial/$f") lines)"
    else
      echo "not ok: $sweep $f differs"; diff "$TMP/$name.serial/$f" "$TMP/$name.mpi/$f" | head -5; fail=1
    fi
  done
  rows=$(wc -l <"$TMP/$name.serial/sweep.csv")
  [ "$rows" -gt 2 ] || { echo "not ok: $sweep has $rows lines"; fail=1; }
done
# One chain: 2 segments by default on 2 ranks, reproduced serially.
chain=$SRC/tests/sweep/reopt_chain.yaml
mpi2 "$FLEXPM" sweep "$chain" -o "$TMP/chain.mpi" --no-report >"$TMP/chain.out" 2>/dev/null ||
  { echo "not ok: mpirun reopt_chain"; fail=1; }
"$FLEXPM" sweep "$chain" --set sweep.segments=2 -o "$TMP/chain.serial" --quiet ||
  { echo "not ok: serial reopt_chain"; fail=1; }
for f in sweep.csv sweep.json; do
  cmp -s "$TMP/chain.serial/$f" "$TMP/chain.mpi/$f" && echo "ok: reopt_chain $f identical with segments 2" ||
    { echo "not ok: reopt_chain $f differs"; diff "$TMP/chain.serial/$f" "$TMP/chain.mpi/$f" | head -5; fail=1; }
done
grep -q '"segments":[[:space:]]*2,' "$TMP/chain.mpi/sweep.json" && grep -q -- '--set sweep.segments=2' "$TMP/chain.out" &&
  echo "ok: the default segments (2) in sweep.json and the summary" ||
  { echo "not ok: segments not recorded: $(cat "$TMP/chain.out")"; fail=1; }
meta() { python3 -c 'import sqlite3,sys; r=sqlite3.connect(sys.argv[1]).execute("select value from meta where key=?", (sys.argv[2],)).fetchone(); print(r[0] if r else "")' "$1/sweep.db" "$2"; }
[ "$(meta "$TMP/chain.mpi" segments)" = 2 ] && [ "$(meta "$TMP/chain.mpi" ranks)" = 2 ] &&
  awk -v e="$(meta "$TMP/chain.mpi" parallel_efficiency)" 'BEGIN { exit !(e > 0 && e <= 1.5) }' &&
  echo "ok: sweep.db meta: segments 2, ranks 2, efficiency $(meta "$TMP/chain.mpi" parallel_efficiency)" ||
  { echo "not ok: sweep.db meta"; fail=1; }
estimate_bounds "$TMP/chain.mpi/sweep.db" "$TMP/chain.serial/sweep.db" &&
  echo "ok: serial_estimate_s within its bounds, rank0_wait_s in [0, wall_s] (0 serially)" ||
  { echo "not ok: serial_estimate_s or rank0_wait_s out of bounds"; fail=1; }
# Threads inside the ranks: 2 unbound ranks, 2 threads each (rank 0's
# helper takes units from the plan, rank 1's threads each ask rank 0).
for case in "sweep_stiffness.mpi:$SRC/configs/sweep_stiffness.yaml" "chain.mpi:$chain"; do
  ref=${case%%:*} cfg=${case#*:}
  mpi2 --bind-to none "$FLEXPM" sweep "$cfg" -o "$TMP/$ref.threads" --quiet --no-report --threads 2 ||
    { echo "not ok: mpirun $cfg, 2 threads a rank"; fail=1; continue; }
  for f in sweep.csv sweep.json; do
    cmp -s "$TMP/$ref/$f" "$TMP/$ref.threads/$f" && echo "ok: $(basename "$cfg") $f identical, 2 threads a rank" ||
      { echo "not ok: $(basename "$cfg") $f differs with 2 threads a rank"; fail=1; }
  done
done
t=$(meta "$TMP/sweep_stiffness.mpi.threads" threads)
if [ "$(nproc)" -ge 2 ] && [ "$t" != 2 ]; then echo "not ok: meta threads $t, 2 expected"; fail=1
else echo "ok: meta threads $t with 2 threads a rank"; fi

# A re-optimized point's study results come from the rank that computed it
# and are there for every point.
n=$(ls "$TMP/chain.mpi/points" | wc -l)
[ "$n" = 3 ] && echo "ok: 3 point studies under points/" || { echo "not ok: $n point studies"; fail=1; }

# The CPUs of a rank: recorded in sweep.db (rank_cpus) and in the report's
# provenance; a rank bound to one CPU of a machine with CPUs to spare is
# told what they would buy, and one that may use them is not.
one="$SRC/configs/sweep_stiffness.yaml"
"$MPIRUN" --allow-run-as-root -n 1 --bind-to core "$FLEXPM" sweep "$one" -o "$TMP/bound" --no-report >"$TMP/bound.out" 2>/dev/null ||
  { echo "not ok: mpirun -n 1 --bind-to core"; fail=1; }
"$MPIRUN" --allow-run-as-root -n 1 --bind-to none "$FLEXPM" sweep "$one" -o "$TMP/free" --no-report >"$TMP/free.out" 2>/dev/null ||
  { echo "not ok: mpirun -n 1 --bind-to none"; fail=1; }
mine=$(python3 -c 'import os; print(len(os.sched_getaffinity(0)))')
online=$(getconf _NPROCESSORS_ONLN)
[ "$(meta "$TMP/bound" rank_cpus)" = 1 ] && [ "$(meta "$TMP/free" rank_cpus)" = "$mine" ] &&
  [ "$(meta "$TMP/sweep_stiffness.serial" rank_cpus)" = "$mine" ] &&
  echo "ok: rank_cpus 1 bound to a core, $mine unbound and serially" ||
  { echo "not ok: rank_cpus $(meta "$TMP/bound" rank_cpus), $(meta "$TMP/free" rank_cpus), $(meta "$TMP/sweep_stiffness.serial" rank_cpus) (expected 1, $mine, $mine)"; fail=1; }
c=$(meta "$TMP/sweep_stiffness.mpi" rank_cpus)
grep -q "MPI start-up [0-9.]* s; $c CPUs\{0,1\} for rank 0" "$TMP/sweep_stiffness.mpi/report.html" &&
  echo "ok: the report's provenance gives rank 0's CPUs ($c)" ||
  { echo "not ok: no CPUs in the report's provenance"; fail=1; }
if [ "$online" -ge 2 ]; then
  grep -q "mpirun bound the rank on this machine to one of its $online CPUs; .mpirun -n $online. would use them all, or .--map-by slot:PE=2. two" "$TMP/bound.out" &&
    echo "ok: a rank bound to 1 of $online CPUs is told what the others buy" ||
    { echo "not ok: no note on the bound rank: $(cat "$TMP/bound.out")"; fail=1; }
fi
quiet_ones=("$TMP/free.out")
if [ "$online" -lt 4 ]; then
  quiet_ones+=("$TMP/chain.out")   # 2 ranks (bound, as mpirun binds 2) on fewer than 4 CPUs
elif grep -q "mpirun bound each of the 2 ranks on this machine" "$TMP/chain.out"; then
  echo "ok: 2 ranks bound to 2 of $online CPUs are told what the others buy"
else
  echo "not ok: no note for 2 ranks on $online CPUs: $(cat "$TMP/chain.out")"; fail=1
fi
if grep -q "mpirun bound" "${quiet_ones[@]}"; then
  echo "not ok: a note where no CPU is idle: $(grep -h "mpirun bound" "${quiet_ones[@]}")"; fail=1
else
  echo "ok: no note for an unbound rank$([ "$online" -lt 4 ] && echo ", nor for 2 ranks on $online CPUs")"
fi

# Materials: categorical, so every point from the study's own start; all
# nine re-optimized rows feasible.
mpi2 "$FLEXPM" sweep "$SRC/configs/sweep_materials.yaml" -o "$TMP/mat" --quiet --no-report ||
  { echo "not ok: mpirun sweep_materials"; fail=1; }
grep -q '"start":.*categorical' "$TMP/mat/sweep.json" && echo "ok: materials not chained (sweep.json)" ||
  { echo "not ok: sweep.json start: $(grep '"start"' "$TMP/mat/sweep.json")"; fail=1; }
python3 - "$TMP/mat/sweep.csv" <<'PY' || fail=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
bad = [r["link.material"] for r in rows if r["status"] != "ok" or r["feasible"] != "1"]
if len(rows) != 9 or bad:
    print("not ok: materials rows %d, not feasible: %s" % (len(rows), bad)); sys.exit(1)
print("ok: all 9 materials re-optimized from the study's start are feasible")
PY
exit $fail
