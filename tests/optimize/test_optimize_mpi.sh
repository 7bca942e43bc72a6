#!/usr/bin/env bash
# test_optimize_mpi.sh — a multistart study (the gains study, 4 starts) run
# serially and with `mpirun -n 2` writes the same optimum.json and
# design.yaml, byte for byte, and the same evaluation count; rank 0 records
# the other rank's evaluations too, so a serial --resume of the MPI run
# answers every evaluation from study.db and computes none; study.db and
# the report record the ranks and the parallel efficiency; --resume under
# mpirun works, and a directory rank 0 refuses ends all ranks.  Ranks
# that may use 2 CPUs each (unbound, --threads 2) run their starts on 2
# threads: the same result files and evaluations.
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
# Threads inside the ranks: 2 unbound ranks, 2 threads each, every thread
# asking rank 0 for its starts: the same result files and the same
# evaluations in study.db (in the order they arrived).
mpi2 --bind-to none "$FLEXPM" optimize "$STUDY" --set "$SET" -o "$TMP/threads" --no-report --threads 2 \
  >"$TMP/threads.out" 2>/dev/null || { echo "not ok: mpirun run, 2 threads a rank"; fail=1; }
for f in optimum.json design.yaml; do
  cmp -s "$TMP/serial/$f" "$TMP/threads/$f" && echo "ok: $f identical, 2 threads a rank" ||
    { echo "not ok: $f differs, 2 threads a rank"; fail=1; }
done
q="select x, f, c, grad, cjac, status from cases order by x, iteration"
if command -v sqlite3 >/dev/null; then
  [ "$(sqlite3 "$TMP/serial/study.db" "$q" | md5sum)" = "$(sqlite3 "$TMP/threads/study.db" "$q" | md5sum)" ] &&
    echo "ok: study.db holds the serial run's evaluations, 2 threads a rank" ||
    { echo "not ok: study.db evaluations differ, 2 threads a rank"; fail=1; }
  st=$(sqlite3 "$TMP/threads/study.db" "select value from meta where key = 'start_threads'")
  if [ "$(nproc)" -ge 2 ] && [ "$st" != 2 ]; then echo "not ok: start_threads $st, 2 expected"; fail=1
  else echo "ok: start_threads $st with 2 threads a rank"; fi
fi
# The run's sharing: study.db's meta and the report's provenance.
meta() { python3 -c 'import sqlite3,sys; r=sqlite3.connect(sys.argv[1]).execute("select value from meta where key=?", (sys.argv[2],)).fetchone(); print(r[0] if r else "")' "$1/study.db" "$2"; }
e=$(meta "$TMP/mpi" parallel_efficiency)
[ "$(meta "$TMP/mpi" ranks)" = 2 ] && [ "$(meta "$TMP/serial" ranks)" = 1 ] &&
  [ "$(meta "$TMP/serial" parallel_efficiency)" = 1 ] && awk -v e="$e" 'BEGIN { exit !(e > 0 && e <= 1.5) }' &&
  [ -n "$(meta "$TMP/mpi" mpi_startup_s)" ] &&
  [ "$(meta "$TMP/serial" rank_cpus)" = "$(python3 -c 'import os; print(len(os.sched_getaffinity(0)))')" ] &&
  [ "$(meta "$TMP/mpi" rank_cpus)" -ge 1 ] &&
  echo "ok: study.db meta: ranks 2, efficiency $e, start-up, rank 0's CPUs" ||
  { echo "not ok: study.db meta (efficiency '$e')"; fail=1; }
estimate_bounds "$TMP/mpi/study.db" "$TMP/serial/study.db" &&
  echo "ok: serial_estimate_s within its bounds, rank0_wait_s in [0, wall_s] (0 serially)" ||
  { echo "not ok: serial_estimate_s or rank0_wait_s out of bounds"; fail=1; }
grep -q "| run | 2 ranks, .*parallel efficiency.*; $(meta "$TMP/mpi" rank_cpus) CPUs\{0,1\} for rank 0" "$TMP/mpi/report.md" && echo "ok: the report's provenance gives the run" ||
  { echo "not ok: no run row in report.md"; fail=1; }
"$FLEXPM" optimize --resume "$TMP/mpi" >"$TMP/resume.out" 2>/dev/null || { echo "not ok: resume"; fail=1; }
grep -q "${n%% *} evaluations (0 computed" "$TMP/resume.out" &&
  echo "ok: resume of the MPI run computes nothing" ||
  { echo "not ok: resume: $(cat "$TMP/resume.out")"; fail=1; }
# Under mpirun too: --resume (rank 0 reads the claimed directory and tells
# the others) gives the same optimum; a directory rank 0 refuses ends every
# rank, with rank 0's exit code, instead of leaving the others waiting.
cp -r "$TMP/mpi" "$TMP/mpi_resumed"
timeout 120 "$MPIRUN" --allow-run-as-root --oversubscribe -n 2 "$FLEXPM" optimize --resume "$TMP/mpi_resumed" \
  --no-report >/dev/null 2>&1 && cmp -s "$TMP/serial/optimum.json" "$TMP/mpi_resumed/optimum.json" &&
  echo "ok: --resume under mpirun gives the same optimum.json" || { echo "not ok: --resume under mpirun"; fail=1; }
"$FLEXPM" sweep "$SRC/configs/sweep_stiffness.yaml" -o "$TMP/sw" --quiet --no-report
timeout 60 "$MPIRUN" --allow-run-as-root --oversubscribe -n 2 "$FLEXPM" optimize "$STUDY" -o "$TMP/sw" --quiet \
  >/dev/null 2>"$TMP/clash.err"
rc=$?
[ "$rc" = 2 ] && grep -q "flexpm sweep" "$TMP/clash.err" && echo "ok: a refused directory ends both ranks (exit 2)" ||
  { echo "not ok: refused directory: exit $rc (124: a rank hung)"; fail=1; }
exit $fail
