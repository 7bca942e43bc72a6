#!/usr/bin/env bash
# test_sweep_threads.sh — a sweep's units of work on the threads of one
# process (src/sweep/sweep_threads.c) against a process bound to one CPU
# (taskset): the same sweep.csv and sweep.json, byte for byte, and the same
# result files of every re-optimized point, for the stiffness sweep (ten
# plain points, a unit each), a re-optimized sweep of two chained units and
# a chain cut into two segments, and the report; one chain stays on one
# thread; sweep.db says how many threads ran; --threads 1 keeps one.  An
# interrupted threaded sweep keeps what it finished.
#
#   bash tests/sweep/test_sweep_threads.sh BUILD/flexpm SOURCE_ROOT
#
# Exit 77 (skipped) on a machine that gives the process one CPU.
set -u
FLEXPM=$1 SRC=$2
. "$(dirname "$0")/../threads_common.sh"
meta() { sqlite3 "$1/sweep.db" "select value from meta where key='$2'"; }

# same NAME SWEEP [--set ...]: threaded and on one CPU, compared.
same() {
  local name=$1 sweep=$2 units want
  shift 2
  "$FLEXPM" sweep "$sweep" "$@" -o "$TMP/$name.thr" --quiet --no-report || { bad "$name: threaded run"; return; }
  taskset -c 0 "$FLEXPM" sweep "$sweep" "$@" -o "$TMP/$name.one" --quiet --no-report ||
    { bad "$name: run on one CPU"; return; }
  for f in sweep.csv sweep.json; do
    cmp -s "$TMP/$name.one/$f" "$TMP/$name.thr/$f" && ok "$name: $f identical" || bad "$name: $f differs"
  done
  if [ -d "$TMP/$name.one/points" ]; then
    (cd "$TMP/$name.one" && find points -name optimum.json -o -name design.yaml | sort | xargs md5sum) >"$TMP/one.sum"
    (cd "$TMP/$name.thr" && find points -name optimum.json -o -name design.yaml | sort | xargs md5sum) >"$TMP/thr.sum"
    [ -s "$TMP/one.sum" ] && cmp -s "$TMP/one.sum" "$TMP/thr.sum" &&
      ok "$name: every point's optimum.json and design.yaml identical" || bad "$name: a point's results differ"
  fi
  units=$(meta "$TMP/$name.thr" units)
  want=$((cpus < units ? cpus : units))
  [ "$want" -gt 8 ] && want=8
  [ "$(meta "$TMP/$name.thr" threads)" = "$want" ] && [ "$(meta "$TMP/$name.one" threads)" = 1 ] &&
    ok "$name: $units units on $want threads (1 bound to one CPU)" ||
    bad "$name: threads '$(meta "$TMP/$name.thr" threads)' for $units units"
}
same stiffness "$SRC/configs/sweep_stiffness.yaml"
for d in stiffness.one stiffness.thr; do "$FLEXPM" report "$TMP/$d" >/dev/null 2>&1; done
cmp -s <(grep -v '^| report written' "$TMP/stiffness.one/report.md") \
  <(grep -v '^| report written' "$TMP/stiffness.thr/report.md") && ok "stiffness: report.md identical" ||
  bad "stiffness: report.md differs"
same units "$SRC/tests/sweep/reopt_units.yaml"
same segments "$SRC/tests/sweep/reopt_chain.yaml" --set sweep.segments=2
"$FLEXPM" sweep "$SRC/tests/sweep/reopt_chain.yaml" -o "$TMP/chain" --no-report >"$TMP/chain.out" 2>/dev/null &&
  [ "$(meta "$TMP/chain" threads)" = 1 ] && [ "$(meta "$TMP/chain" units)" = 1 ] &&
  grep -q "one chain of warm starts, run on one thread of the $cpus CPUs here; --set sweep.segments=[2-8] shares it" "$TMP/chain.out" &&
  ok "one chain: one unit, one thread, and the summary says how to share it" ||
  bad "one chain: threads '$(meta "$TMP/chain" threads)': $(cat "$TMP/chain.out")"
"$FLEXPM" sweep "$SRC/tests/sweep/reopt_chain.yaml" --threads 1 -o "$TMP/chain1" --no-report >"$TMP/chain1.out" 2>/dev/null &&
  ! grep -q "one chain of warm starts" "$TMP/chain1.out" && ok "one chain, --threads 1: no such note" ||
  bad "one chain, --threads 1: $(cat "$TMP/chain1.out")"

# --threads 1: one thread, the same rows.
"$FLEXPM" sweep "$SRC/configs/sweep_stiffness.yaml" --threads 1 -o "$TMP/t1" --quiet --no-report &&
  [ "$(meta "$TMP/t1" threads)" = 1 ] && cmp -s "$TMP/stiffness.thr/sweep.csv" "$TMP/t1/sweep.csv" &&
  ok "--threads 1: one thread, the same sweep.csv" || bad "--threads 1"

# Interrupted (SIGINT) while its threads work: the points done are kept,
# sweep.json says interrupted, the exit status is not 0.
"$FLEXPM" sweep "$SRC/configs/sweep_materials.yaml" -o "$TMP/int" --quiet --no-report 2>/dev/null &
pid=$!
sleep 1.5
kill -INT "$pid"
wait "$pid"
rc=$?
done_rows=$(($(wc -l <"$TMP/int/sweep.csv") - 1))
[ "$rc" != 0 ] && grep -Eq '"interrupted":[[:space:]]*true' "$TMP/int/sweep.json" && [ "$done_rows" -ge 1 ] &&
  ok "interrupted: exit $rc, $done_rows rows kept, sweep.json says so" ||
  bad "interrupted: exit $rc, rows $done_rows"
exit $fail
