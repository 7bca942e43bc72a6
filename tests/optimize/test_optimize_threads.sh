#!/usr/bin/env bash
# test_optimize_threads.sh — a multistart study's starts on the threads of
# one process (src/opt/threads.c, src/study/starts_threads.c): the gains
# study with 4 starts run by one process that may use every CPU and by one
# bound to a single CPU (taskset) writes the same optimum.json, design.yaml
# and report, byte for byte, and a study.db with the same rows in the same
# numbering (iteration, point, values, checksum); study.db's meta says how
# many threads ran the starts; --threads 1 keeps them on one; a study
# killed or interrupted on its threads and resumed ends as the
# uninterrupted one (optimum and rows); an Ipopt study keeps its starts on
# one thread.
#
#   bash tests/optimize/test_optimize_threads.sh BUILD/flexpm SOURCE_ROOT
#
# Exit 77 (skipped) on a machine that gives the process one CPU.
set -u
FLEXPM=$1 SRC=$2
. "$(dirname "$0")/../threads_common.sh"
STUDY=$SRC/configs/study_gains.yaml
SET=optimizer.multistart=4
meta() { python3 -c 'import sqlite3,sys; r=sqlite3.connect(sys.argv[1]).execute("select value from meta where key=?", (sys.argv[2],)).fetchone(); print(r[0] if r else "")' "$1/study.db" "$2"; }
rows() { sqlite3 "$1/study.db" "select iteration, x_text, f, c_text, status, checksum from cases order by iteration"; }

"$FLEXPM" optimize "$STUDY" --set "$SET" -o "$TMP/thr" >"$TMP/thr.out" 2>/dev/null || bad "threaded run"
taskset -c 0 "$FLEXPM" optimize "$STUDY" --set "$SET" -o "$TMP/one" >"$TMP/one.out" 2>/dev/null ||
  bad "run on one CPU"
for f in optimum.json design.yaml; do
  cmp -s "$TMP/one/$f" "$TMP/thr/$f" && ok "$f identical" || bad "$f differs"
done
# (but for the time it was written)
cmp -s <(grep -v '^| report written' "$TMP/one/report.md") <(grep -v '^| report written' "$TMP/thr/report.md") &&
  ok "report.md identical" || bad "report.md differs"
(cd "$TMP/one" && find . -name '*.svg' | sort | xargs md5sum) >"$TMP/one.svg"
(cd "$TMP/thr" && find . -name '*.svg' | sort | xargs md5sum) >"$TMP/thr.svg"
[ -s "$TMP/one.svg" ] && cmp -s "$TMP/one.svg" "$TMP/thr.svg" && ok "the report's figures identical" ||
  bad "the report's figures differ"
rows "$TMP/one" >"$TMP/one.rows"
rows "$TMP/thr" >"$TMP/thr.rows"
n=$(wc -l <"$TMP/one.rows")
[ "$n" -gt 4 ] && cmp -s "$TMP/one.rows" "$TMP/thr.rows" &&
  ok "study.db: the same $n rows, numbered as the serial run numbers them" ||
  { bad "study.db rows differ"; diff "$TMP/one.rows" "$TMP/thr.rows" | head -4; }
want=$((cpus < 4 ? cpus : 4))
[ "$(meta "$TMP/thr" start_threads)" = "$want" ] && [ "$(meta "$TMP/one" start_threads)" = 1 ] &&
  ok "study.db meta start_threads $want and 1" ||
  bad "start_threads '$(meta "$TMP/thr" start_threads)' / '$(meta "$TMP/one" start_threads)'"
# The resumed study answers every evaluation from study.db.
"$FLEXPM" optimize --resume "$TMP/thr" --no-report >"$TMP/res.out" 2>/dev/null &&
  grep -q "$n evaluations (0 computed" "$TMP/res.out" && ok "resume computes nothing" ||
  bad "resume: $(cat "$TMP/res.out")"

# --threads 1: the starts on one thread, the same results.
"$FLEXPM" optimize "$STUDY" --set "$SET" --threads 1 -o "$TMP/t1" --no-report >/dev/null 2>&1 &&
  [ "$(meta "$TMP/t1" start_threads)" = 1 ] && [ "$(meta "$TMP/t1" rank_cpus)" = 1 ] &&
  cmp -s "$TMP/one/optimum.json" "$TMP/t1/optimum.json" &&
  ok "--threads 1: one thread, rank_cpus 1, the same optimum.json" || bad "--threads 1"

# Killed (rows as they arrived) or interrupted on its threads, then resumed.
for fault in 9:KILL 14:INT; do
  d=$TMP/f${fault%%:*}
  FLEXPM_FAULT=$fault bash -c '"$@"; :' _ "$FLEXPM" optimize "$STUDY" --set "$SET" -o "$d" --no-report >/dev/null 2>&1
  k=$(sqlite3 "$d/study.db" "select count(*) from cases")
  "$FLEXPM" optimize --resume "$d" --no-report >"$d.out" 2>/dev/null || bad "$fault: resume failed"
  rows "$d" >"$d.rows"
  cmp -s "$TMP/one/optimum.json" "$d/optimum.json" && cmp -s "$TMP/one.rows" "$d.rows" &&
    ok "$fault after $k rows, resumed: the same optimum.json and rows" ||
    { bad "$fault: resumed study differs"; diff "$TMP/one.rows" "$d.rows" | head -4; }
done

# Ipopt is not reentrant: its starts stay on the calling thread.
"$FLEXPM" optimize "$STUDY" --set "$SET" --set optimizer.algorithm=IPOPT --set optimizer.max_evals=6 \
  -o "$TMP/ip" --no-report >"$TMP/ip.out" 2>/dev/null
[ "$(meta "$TMP/ip" start_threads)" = 1 ] &&
  grep -q "the 4 starts of IPOPT ran one after the other.*would run them on $want threads" "$TMP/ip.out" &&
  ok "Ipopt: start_threads 1, and the summary says what would share them" ||
  bad "Ipopt: start_threads '$(meta "$TMP/ip" start_threads)': $(cat "$TMP/ip.out")"
exit $fail
