#!/usr/bin/env bash
# test_sweep_mpi.sh — a sweep run serially and with `mpirun -n 2` writes the
# same sweep.csv and sweep.json, byte for byte: the stiffness sweep (one
# point per unit of work) and a re-optimized sweep with warm starts (two
# units of two points).
#
#   bash tests/sweep/test_sweep_mpi.sh BUILD/flexpm SOURCE_ROOT HAVE_MPI
#
# Exit 77 (skipped) when flexpm was built without MPI or mpirun is absent.
set -u
FLEXPM=$1 SRC=$2 HAVE_MPI=${3:-false}
. "$(dirname "$0")/../mpi_common.sh"
fail=0
for sweep in configs/sweep_stiffness.yaml tests/sweep/reopt_units.yaml; do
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
# A re-optimized point's study results come from the rank that computed it
# and are there for every point.
n=$(ls "$TMP/reopt_units.mpi/points" | wc -l)
[ "$n" = 4 ] && echo "ok: 4 point studies under points/" || { echo "not ok: $n point studies"; fail=1; }
exit $fail
