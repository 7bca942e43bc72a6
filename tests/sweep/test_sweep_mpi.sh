#!/usr/bin/env bash
# test_sweep_mpi.sh — a sweep run serially and with `mpirun -n 2` writes the
# same sweep.csv and sweep.json, byte for byte: the stiffness sweep (one
# point per unit of work), and a re-optimized chain of three points, which
# 2 ranks cut into 2 segments by default: the serial run with --set
# sweep.segments=2 gives the same bytes, and sweep.json, sweep.db and the
# summary line say so.  (How chains and segments make units, for two axes
# too, is checked in test_sweep.c.)  Then the material sweep on 2 ranks:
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
# A re-optimized point's study results come from the rank that computed it
# and are there for every point.
n=$(ls "$TMP/chain.mpi/points" | wc -l)
[ "$n" = 3 ] && echo "ok: 3 point studies under points/" || { echo "not ok: $n point studies"; fail=1; }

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
