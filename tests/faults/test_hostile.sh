#!/usr/bin/env bash
# test_hostile.sh — flexpm against a hostile user and an unlucky operator:
# damaged databases, hand-edited results, FIFOs, immutable files, very long
# paths, signals at bad moments, concurrent runs.  One case per class of
# attack (the numbers are those of the issue that listed them); each case
# fails on the code before its fix.  Every command runs under `timeout`, so
# a hang is a failure, and an exit status above 128 (a signal: a crash) is
# always a failure.
#
# usage: test_hostile.sh FLEXPM SOURCE_ROOT [MPI: true|false]
set -uo pipefail
flexpm=$(realpath "$1")
root=$(realpath "$2")
have_mpi=${3:-false}
configs=$root/configs
tmp=$(mktemp -d /tmp/fpm_test_hostile.XXXXXX)
trap 'chattr -R -i "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
cd "$tmp"
export SOURCE_DATE_EPOCH=1700000000
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# fx ARGS...: run flexpm (30 s at most), stdout in out, stderr in err, $rc.
fx() { timeout 30 "$flexpm" "$@" >out 2>err; rc=$?; [ $rc -lt 124 ] || echo "  (exit $rc)" >>err; }
# expect CASE RC [TEXT...]: the exit status is RC and stderr holds each TEXT.
expect() {
  local what=$1 want=$2
  shift 2
  [ "$rc" = "$want" ] || { fail "$what: exit $rc, expected $want: $(head -c 400 err)"; return 1; }
  for s in "$@"; do
    grep -qF -- "$s" err || { fail "$what: stderr lacks '$s': $(head -c 400 err)"; return 1; }
  done
}
sql() { python3 -c 'import sqlite3, sys; c = sqlite3.connect(sys.argv[1]); c.execute(sys.argv[2]); c.commit()' "$@"; }

# mk DIR: a study killed with SIGKILL after 2 of its 5 evaluations.
mk() {
  ( FLEXPM_FAULT=2:KILL timeout 60 "$flexpm" optimize "$configs/study_cross_section.yaml" \
      --set optimizer.max_evals=5 -o "$1" --quiet --no-report >/dev/null 2>&1 ) 2>/dev/null
  [ -s "$1/study.db" ] || fail "mk $1: no study.db"
}
mk base_study
fx optimize --resume base_study --quiet --no-report
expect "resume of the killed study" 0 || true
cp base_study/optimum.json optimum_ref.json
rm -rf base_study
mk base_study   # killed again: the copies below resume it

echo "== 1, 10, 13: values read back from study.db are checked"
for edit in "update meta set value='[1]' where key='sets'" \
            "update meta set value='{\"a\":1}' where key='sets'" \
            "update cases set f=NULL where id=2" \
            "update cases set status=99 where id=1" \
            "update cases set c=x'0000000000000000' || substr(c, 9) where id=2" \
            "update cases set iteration=iteration+1 where id=1"; do
  rm -rf d && cp -r base_study d && sql d/study.db "$edit"
  fx optimize --resume d --quiet --no-report
  expect "resume after '$edit'" 2 "d" || continue
  grep -q 'no valid evaluation' err && fail "'$edit': the cause was dropped: $(cat err)"
  [ ! -e d/optimum.json ] || fail "'$edit': optimum.json written from a damaged database"
done
# Random bytes in a page of the cases table: SQLite's integrity check still
# passes, the row checksums do not.
rm -rf d && cp -r base_study d
python3 - d/study.db <<'EOF'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
c.execute("pragma wal_checkpoint(truncate)")
page = c.execute("pragma page_size").fetchone()[0]
root = c.execute("select rootpage from sqlite_master where name='cases'").fetchone()[0]
c.close()
with open(sys.argv[1], "r+b") as f:
    f.seek((root - 1) * page + page - 200)   # the end of the page holds the row data
    data = bytearray(f.read(64))
    for i in range(0, 64, 3): data[i] ^= 0x5a
    f.seek((root - 1) * page + page - 200)
    f.write(data)
assert sqlite3.connect(sys.argv[1]).execute("pragma integrity_check").fetchone()[0] == "ok"
EOF
fx optimize --resume d --quiet --no-report
[ $rc = 2 ] || [ $rc = 1 ] || fail "random bytes in a cases page: exit $rc: $(cat err)"
[ ! -e d/optimum.json ] || cmp -s d/optimum.json optimum_ref.json ||
  fail "random bytes in a cases page gave another optimum.json with exit $rc"

echo "== 2: a damaged sweep.csv is reported with its row and column"
fx sweep "$configs/sweep_stiffness.yaml" --set simulation.horizon=0.02 -o sw --quiet --no-report
expect "stiffness sweep" 0 || true
for bad in 'point\n' 'point,"link.youngs_modulus\n' 'point,link.youngs_modulus,status\n1,2'; do
  rm -rf sb && cp -r sw sb && printf "$bad" >sb/sweep.csv
  fx report sb
  expect "report of sweep.csv '$bad'" 2 "sweep.csv" || true
done

echo "== 3: a FIFO is refused wherever an input is read, never waited on"
mkfifo ff
printf 'base: ff\n' >b.yaml
fx simulate b.yaml -o f1; expect "base: FIFO" 2 "ff" "not a regular file" || true
fx simulate ff -o f2; expect "config FIFO" 2 "not a regular file" || true
sed "s|system: .*|system: $tmp/ff|" "$configs/study_gains.yaml" | sed "s|problem: ../problems|problem: $root/problems|" >st.yaml
fx optimize st.yaml -o f3; expect "study.system FIFO" 2 "not a regular file" || true
rm -rf d && cp -r base_study d && rm d/study.db* && mkfifo d/study.db
fx optimize --resume d; [ $rc -lt 124 ] && [ $rc != 0 ] || fail "study.db FIFO under --resume: exit $rc"
rm -rf r && cp -r sw r && cp -r base_study/study.db r/ 2>/dev/null; rm -rf r; mkdir r
cp optimum_ref.json r/optimum.json && mkfifo r/study.db
fx report r; [ $rc -lt 124 ] && [ $rc != 0 ] || fail "report of a FIFO study.db: exit $rc"
rm -rf r && cp -r sw r
python3 - r/sweep.json "$tmp/ff" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1])); d["system"] = sys.argv[2]; json.dump(d, open(sys.argv[1], "w"))
EOF
fx report r; [ $rc -lt 124 ] || fail "report of a sweep whose system is a FIFO hangs"

echo "== 4: a failed group commit leaves the old files, whole"
fx simulate "$configs/rigid.yaml" -o old --quiet
cp old/trajectory.csv old_traj.csv
if chattr +i old/summary.json 2>/dev/null; then
  fx simulate "$configs/aluminium.yaml" -o old --quiet
  expect "simulate over an immutable summary.json" 1 "summary.json" || true
  cmp -s old/trajectory.csv old_traj.csv || fail "the old trajectory.csv was lost or changed"
  chattr -i old/summary.json
  fx report old; expect "report" 0 || true
  cp old/report.md old_report.md
  chattr +i old/report.html
  SOURCE_DATE_EPOCH=1700000001 fx report old
  expect "report over an immutable report.html" 1 "report.html" || true
  cmp -s old/report.md old_report.md && [ -s old/figures/error_x.svg ] ||
    fail "report.md or the figures were lost"
  chattr -i old/report.html
else
  echo "  (chattr not supported here: skipped)"
fi

echo "== 5: no temporaries are left: after a signal, or from a killed run"
printf 'junk' >old/trajectory.csv.tmp.AbC123
printf 'junk' >old/summary.json.old.XyZ789
fx simulate "$configs/rigid.yaml" -o old --quiet
ls old | grep -q '\.tmp\.\|\.old\.' && fail "stale temporaries are still there: $(ls old)"
# A 1 s horizon keeps the run going well past the signal (about 2 s here;
# the 100 ms move alone now ends in 0.2 s, before the signal at 0.3 s).
timeout 30 "$flexpm" simulate "$configs/paper.yaml" -o sig --quiet \
  --set simulation.horizon=1.0 2>err &
pid=$!
sleep 0.3
kill -TERM $pid
wait $pid; rc=$?
expect "SIGTERM during simulate" 1 "interrupted" || true
[ -z "$(ls -A sig 2>/dev/null)" ] || fail "SIGTERM left files: $(ls -A sig)"

echo "== 6: an output path that cannot be made is refused before anything is made"
fx simulate "$configs/rigid.yaml" -o "wrong$(printf '/%.0s' {1..4200})intended"
expect "-o of 4200 bytes" 2 "-o" || true
[ ! -e wrong ] || fail "a too-long -o made 'wrong'"
long=$(printf 'x%.0s' {1..300})
fx simulate "$configs/rigid.yaml" -o "a/b/$long/c"
expect "-o with a 300-byte component" 2 "component" || true
[ ! -e a ] || fail "a too-long component left directories"

echo "== 7: a sweep.json beyond the config size limit can still be reported"
rm -rf big && cp -r sw big
python3 - big/sweep.json <<'EOF'
import json, sys
d = json.load(open(sys.argv[1])); d["source"] += "#" * (6 << 20); json.dump(d, open(sys.argv[1], "w"))
EOF
fx report big; expect "report of a 6 MiB sweep.json" 0 || true

echo "== 8: reproduce reports a failed case as failed, with exit 1"
mkdir cfg && cp "$configs"/*.yaml cfg/
printf 'simulation:\n  max_steps: 5\n' >>cfg/aluminium.yaml
fx reproduce cfg -o repro --quiet
expect "reproduce with a failing case" 1 "aluminium.yaml" "failed" || true
grep -q 'cannot tell' repro/report.md || fail "the report gives verdicts on a failed case"

echo "== 9: a stop during the end-of-run report ends the command, exit 1"
FLEXPM_FAULT=report:INT fx optimize "$configs/study_gains.yaml" --set optimizer.max_evals=3 -o rep --quiet
expect "SIGINT as the report starts" 1 "flexpm report rep" || true
[ -s rep/optimum.json ] && [ ! -e rep/report.html ] || fail "results missing or report written: $(ls rep)"
ls rep | grep -q '\.tmp\.' && fail "the interrupted report left temporaries"

echo "== 11: one writer per results directory, and one kind of results"
# The co-design study, 8 evaluations, about 1.5 s: the cross-section study
# (6 evaluations) now ends in 0.3 s, before the two commands below ran.
timeout 60 "$flexpm" optimize "$configs/codesign.yaml" --set optimizer.max_evals=8 \
  -o busy --quiet --no-report >/dev/null 2>&1 &
pid=$!
for _ in $(seq 50); do [ -s busy/study.db ] && break; sleep 0.1; done
fx optimize --resume busy --quiet; expect "--resume while the run goes on" 1 "in use" || true
fx sweep "$configs/sweep_stiffness.yaml" -o busy --quiet; expect "sweep into a running study" 1 "in use" || true
wait $pid
fx sweep "$configs/sweep_stiffness.yaml" -o busy --quiet
expect "sweep into a study's directory" 2 "flexpm optimize" "another -o" || true
fx simulate "$configs/rigid.yaml" -o sw --quiet
expect "simulate into a sweep's directory" 2 "flexpm sweep" || true

echo "== 12: Ctrl-C to mpirun keeps sweep.csv and sweep.json of the rows done"
if $have_mpi && command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
  mpirun -n 2 --oversubscribe "$flexpm" sweep "$configs/sweep_materials.yaml" -o mpis --quiet \
    --no-report >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 200); do
    [ "$(python3 -c 'import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute("select count(*) from cases").fetchone()[0])' mpis/sweep.db 2>/dev/null)" \> 1 ] && break
    sleep 0.1
  done
  sleep 1
  kill -INT $pid; wait $pid
  [ -s mpis/sweep.csv ] && [ -s mpis/sweep.json ] || fail "Ctrl-C to mpirun left $(ls mpis)"
  [ "$(wc -l <mpis/sweep.csv)" -ge 2 ] || fail "sweep.csv holds no row"
else
  echo "  (no MPI: skipped)"
fi

echo "== 14-16: exit codes, advice and resume from elsewhere"
mkdir ro && fx simulate "$configs/rigid.yaml" -o ro/s --quiet && chmod 555 ro/s
if [ "$(id -u)" != 0 ]; then
  fx report ro/s; expect "report into an unwritable directory" 1 || true
fi
chmod 755 ro/s
fx report ro/s -o /proc/no/such.html; expect "report -o an unwritable file" 1 "such.html" || true
fx sweep "$configs/sweep_stiffness.yaml" -o sw --quiet
expect "a second sweep into sw" 1 "sweep.db exists" || true
grep -q -- '--resume' err && fail "sweep advises --resume, which it does not have"
mkdir z && : >z/study.db
fx optimize --resume z; expect "--resume of an empty study.db" 2 "empty" || true
fx optimize "$configs/study_gains.yaml" --set optimizer.max_evals=2 -o z --quiet --no-report
expect "a study into a directory with an empty study.db" 0 || true
mkdir -p elsewhere/configs && cp "$configs"/*.yaml elsewhere/configs/ && cp -r "$root/problems" elsewhere/
( cd elsewhere && FLEXPM_FAULT=1:KILL timeout 60 "$flexpm" optimize configs/study_gains.yaml \
    --set optimizer.max_evals=3 -o ../rel --quiet --no-report >/dev/null 2>&1 ) 2>/dev/null
fx optimize --resume rel --quiet --no-report
expect "--resume from another directory" 0 || true

echo "== 17-24: smaller defects"
fx simulate "$configs/rigid.yaml" --set simulation.output_dt=1e-11 -o s17
expect "sample limit" 2 "10000000000 samples" "at most 1000000" || true
fx simulate "$configs/rigid.yaml" --set simulation.atol=1e-320 -o s18
expect "subnormal atol" 2 ">= 1e-30" || true
fx simulate "$configs/rigid.yaml" --set trajectory.duration=1e-320 -o s18
expect "subnormal duration" 2 ">= 1e-06" || true
SOURCE_DATE_EPOCH=99999999999999999999 fx report old; expect "huge SOURCE_DATE_EPOCH" 2 "SOURCE_DATE_EPOCH" || true
SOURCE_DATE_EPOCH=12abc fx report old; expect "malformed SOURCE_DATE_EPOCH" 2 "SOURCE_DATE_EPOCH" || true
FLEXPM_FAULT=3:BOGUS fx optimize "$configs/study_gains.yaml" -o s20; expect "unknown FLEXPM_FAULT" 2 "FLEXPM_FAULT" || true
FLEXPM_SENS_NEWTON=batched fx simulate "$configs/rigid.yaml" --sens control.kp -o s21
expect "unknown FLEXPM_SENS_NEWTON" 2 "FLEXPM_SENS_NEWTON is 'batched'; expected 'cvodes'" || true
[ -e s21 ] && fail "a refused FLEXPM_SENS_NEWTON left s21"
for bad in 0 -1 2x 1025 '' 99999999999999999999; do
  fx sweep "$configs/sweep_stiffness.yaml" --threads "$bad" -o s22 --quiet
  expect "--threads '$bad'" 2 "--threads '$bad': expected a whole number from 1 to 1024" || true
  [ -e s22 ] && fail "a refused --threads '$bad' left s22"
done
fx simulate "$configs/rigid.yaml" --threads 1 --threads 2 -o s22
expect "--threads twice" 2 "--threads is given twice" || true
fx simulate "$configs/rigid.yaml" --threads
expect "--threads without a value" 2 "--threads needs a value" || true
name=$(printf 'n%.0s' {1..250}).html
fx report old -o "$tmp/$name"; expect "report -o a 255-byte name" 0 || true
[ -s "$tmp/$name" ] || fail "no report under a 255-byte name"
fx simulate "$configs/rigid.yaml" --sens "$(head -c 60000 /dev/zero | tr '\0' x)"
expect "60 KB --sens list" 2 "bytes" || true
[ "$(wc -c <err)" -lt 400 ] || fail "the bad --sens list is echoed in full ($(wc -c <err) bytes)"
mkdir nodrv
PLPLOT_DRV_DIR=$tmp/nodrv fx report old; expect "PLPLOT_DRV_DIR without drivers" 2 "PLPLOT_DRV_DIR" || true
grep -q 'IMMEDIATE EXIT' err && fail "PLplot exited the process"
fx simulate "$configs/rigid.yaml" --set simulation.max_steps=9223372036854775807 -o s24 --quiet
grep -q '"max_steps":[[:space:]]*9223372036854775807,' s24/summary.json ||
  fail "max_steps is not written as the integer: $(grep max_steps s24/summary.json | head -n 1)"

if [ $failures -gt 0 ]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "all hostile cases passed"
