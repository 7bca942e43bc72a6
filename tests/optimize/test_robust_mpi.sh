#!/usr/bin/env bash
# test_robust_mpi.sh — a robust study (robust_gains.yaml: three cases, one
# start) run serially and with `mpirun -n 2`, where the cases of every
# evaluation are shared over the ranks: the same optimum.json and
# design.yaml byte for byte, and the same case-by-case record in study.db.
# Then again with ranks that each may use 2 CPUs (`--bind-to none
# --threads 2`): each evaluates its share of the cases on 2 threads
# (meta.case_threads 2, where the machine has 2 CPUs), the same bytes.
#
#   bash tests/optimize/test_robust_mpi.sh BUILD/flexpm SOURCE_ROOT HAVE_MPI
#
# Exit 77 (skipped) when flexpm was built without MPI or mpirun is absent.
set -u
FLEXPM=$1 SRC=$2 HAVE_MPI=${3:-false}
. "$(dirname "$0")/../mpi_common.sh"
STUDY=$SRC/tests/optimize/robust_gains.yaml
fail=0
"$FLEXPM" optimize "$STUDY" -o "$TMP/serial" --no-report >"$TMP/serial.out" 2>/dev/null ||
  { echo "not ok: serial run"; exit 1; }
mpi2 "$FLEXPM" optimize "$STUDY" -o "$TMP/mpi" --no-report >"$TMP/mpi.out" 2>/dev/null ||
  { echo "not ok: mpirun run"; exit 1; }
for f in optimum.json design.yaml; do
  if cmp -s "$TMP/serial/$f" "$TMP/mpi/$f"; then echo "ok: $f identical"
  else echo "not ok: $f differs"; diff "$TMP/serial/$f" "$TMP/mpi/$f" | head -5; fail=1; fi
done
mpi2 --bind-to none "$FLEXPM" optimize "$STUDY" -o "$TMP/hybrid" --no-report --threads 2 \
  >"$TMP/hybrid.out" 2>/dev/null || { echo "not ok: mpirun run with 2 threads a rank"; exit 1; }
for f in optimum.json design.yaml; do
  if cmp -s "$TMP/serial/$f" "$TMP/hybrid/$f"; then echo "ok: $f identical, 2 threads a rank"
  else echo "not ok: $f differs, 2 threads a rank"; diff "$TMP/serial/$f" "$TMP/hybrid/$f" | head -5; fail=1; fi
done
q="select cases from scenarios order by case_id"
if command -v sqlite3 >/dev/null; then
  for run in mpi hybrid; do
    if [ "$(sqlite3 "$TMP/serial/study.db" "$q")" = "$(sqlite3 "$TMP/$run/study.db" "$q")" ] &&
       [ -n "$(sqlite3 "$TMP/serial/study.db" "$q")" ]; then echo "ok: study.db scenarios identical ($run)"
    else echo "not ok: study.db scenarios differ ($run)"; fail=1; fi
  done
  ct=$(sqlite3 "$TMP/hybrid/study.db" "select value from meta where key = 'case_threads'")
  ct1=$(sqlite3 "$TMP/mpi/study.db" "select value from meta where key = 'case_threads'")
  if [ "$(nproc)" -ge 2 ] && [ "$ct" != 2 ]; then echo "not ok: case_threads $ct, 2 expected"; fail=1
  else echo "ok: case_threads $ct with 2 threads a rank"; fi
  if [ "$ct1" = 1 ]; then echo "ok: case_threads 1 on ranks bound to a core"
  else echo "not ok: case_threads $ct1 on bound ranks, 1 expected"; fail=1; fi
fi
exit $fail
