#!/usr/bin/env bash
# test_optimize_mpi.sh — a multistart study (the gains study, 4 starts) run
# serially and with `mpirun -n 2` writes the same optimum.json and
# design.yaml, byte for byte, and the same evaluation count; rank 0 records
# the other rank's evaluations too, so a serial --resume of the MPI run
# answers every evaluation from study.db and computes none.
#
#   bash tests/optimize/test_optimize_mpi.sh BUILD/flexpm SOURCE_ROOT HAVE_MPI
#
# Exit 77 (skipped) when flexpm was built without MPI or mpirun is absent.
set -u
FLEXPM=$1 SRC=$2 HAVE_MPI=${3:-false}
. "$(dirname "$0")/../mpi_common.sh"
STUDY=$SRC/configs/study_gains.yaml
SET=optimizer.multistart=4
fail=0
"$FLEXPM" optimize "$STUDY" --set "$SET" -o "$TMP/serial" >"$TMP/serial.out" 2>/dev/null ||
  { echo "not ok: serial run"; exit 1; }
mpi2 "$FLEXPM" optimize "$STUDY" --set "$SET" \
  -o "$TMP/mpi" >"$TMP/mpi.out" 2>/dev/null || { echo "not ok: mpirun run"; exit 1; }
for f in optimum.json design.yaml; do
  if cmp -s "$TMP/serial/$f" "$TMP/mpi/$f"; then echo "ok: $f identical"
  else echo "not ok: $f differs"; diff "$TMP/serial/$f" "$TMP/mpi/$f" | head -5; fail=1; fi
done
n=$(sed -n 's/.*; \([0-9]*\) evaluations (\([0-9]*\) computed.*/\1 \2/p' "$TMP/serial.out")
m=$(sed -n 's/.*; \([0-9]*\) evaluations (\([0-9]*\) computed.*/\1 \2/p' "$TMP/mpi.out")
[ -n "$n" ] && [ "$n" = "$m" ] && echo "ok: evaluations (all, computed) $n on both" ||
  { echo "not ok: evaluations '$n' serial, '$m' mpirun"; fail=1; }
"$FLEXPM" optimize --resume "$TMP/mpi" >"$TMP/resume.out" 2>/dev/null || { echo "not ok: resume"; fail=1; }
grep -q "${n%% *} evaluations (0 computed" "$TMP/resume.out" &&
  echo "ok: resume of the MPI run computes nothing" ||
  { echo "not ok: resume: $(cat "$TMP/resume.out")"; fail=1; }
exit $fail
