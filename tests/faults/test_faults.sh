#!/usr/bin/env bash
# test_faults.sh — flexpm under faults, end to end:
#  1. optimizers driven into a region where the simulation fails (no voltage
#     saturation: an unstable mode throws a slider off its rail) take those
#     points as infeasible, never see a NaN, and end at a design that runs;
#  2. a study killed with SIGKILL at random moments, again and again, loses
#     no recorded evaluation and resumes to the uninterrupted result, byte
#     for byte;
#  3. a full disk (a file-size limit: writes fail with EFBIG) is reported,
#     with no result file left half-written;
#  4. the same config run twice gives byte-identical results (reports with a
#     fixed SOURCE_DATE_EPOCH).
#
# usage: test_faults.sh FLEXPM SOURCE_ROOT [KILL_ROUNDS]
set -euo pipefail
flexpm=$(realpath "$1")
root=$(realpath "$2")
rounds=${3:-8}
here=$root/tests/faults
tmp=$(mktemp -d /tmp/fpm_test_faults.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$tmp"
export SOURCE_DATE_EPOCH=1700000000

# Rows of study.db (0 if it is not there yet).
rows() { python3 - "$1" <<'EOF'
import os, sqlite3, sys
p = sys.argv[1]
if not os.path.exists(p):
    print(0)
else:
    c = sqlite3.connect(p)
    try:
        print(c.execute("select count(*) from cases").fetchone()[0])
    except sqlite3.OperationalError:
        print(0)  # killed before the schema was committed
EOF
}

# optimum.json without NaN or Infinity, the optimum feasible, and at least
# MIN failed evaluations; prints the counts.
check_optimum() { python3 - "$1" "$2" <<'EOF'
import json, sys
def reject(c):
    raise ValueError("non-finite number %s in optimum.json" % c)
d = json.load(open(sys.argv[1]), parse_constant=reject)
s = d["status"]
assert s["feasible"], "optimum not feasible: %s" % s
assert s["failed_evaluations"] >= int(sys.argv[2]), "expected failed evaluations: %s" % s
print("  %s: %d evaluations, %d failed, %s" % (d["optimizer"]["algorithm"], s["evaluations"],
      s["failed_evaluations"], s["solver"]))
EOF
}

echo "== 1. optimizers in a region where the simulation fails"
for spec in "LN_COBYLA 1 1" "LD_SLSQP 4 3" "LD_MMA 4 3" "IPOPT 4 3"; do
  set -- $spec
  "$flexpm" optimize "$here/study_unstable.yaml" --set optimizer.algorithm=$1 \
    --set optimizer.multistart=$2 -o "u_$1" --quiet --no-report ||
    fail "$1 did not finish the study"
  check_optimum "u_$1/optimum.json" $3 || fail "$1: bad optimum.json"
  # Failed points are recorded with their reason and no objective.
  python3 - "u_$1/study.db" <<'EOF' || fail "$1: failed points not recorded as such"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
bad = c.execute("select f, note from cases where status != 0").fetchall()
# The unstable mode grows until the mechanism leaves its workspace: a slider
# off its rail, or a pose with no inverse kinematics (Eq. 7) or a singular
# one (a link perpendicular to its rail, a singular reduced mass matrix).
# Which check trips first is an accident of the kernel: with the analytic
# Jacobians (issue 14) the runs fail at the same t and pose as before
# (0.0586703 s; 0.0251808 s at phi = -663 deg), but on a singular matrix
# where the old kernel's Eq. (7) found no root.
assert bad and all(f is None and any(w in n for w in ("rail", "no real root", "singular"))
                   for f, n in bad), bad
EOF
  "$flexpm" simulate "u_$1/design.yaml" -o "u_$1/sim" --quiet || fail "$1: its optimum does not run"
done

echo "== 2. SIGKILL at random moments, then --resume"
study=$root/configs/codesign.yaml
"$flexpm" optimize "$study" -o ref --quiet
# New evaluations of this run so far: "evaluation 7 (3 new, 0 failed)" on
# the progress line (a resumed study answers the recorded ones first).
new_evals() { local n; n=$(grep -o '([0-9]* new' "$1" | tail -n 1 | tr -dc 0-9); echo "${n:-0}"; }
RANDOM=20261214
last=0
kills=0
cmd=("$flexpm" optimize "$study" -o run)
for ((r = 0; r < rounds; r++)); do
  # Kill once 1-3 new evaluations are done (the progress lines on stderr),
  # 0-0.4 s later: anywhere in the next evaluation, its recording, or the
  # final writing of the results, whatever the speed of the machine.
  want=$((1 + RANDOM % 3))
  "${cmd[@]}" > /dev/null 2> progress.txt & pid=$!
  while kill -0 $pid 2>/dev/null && [ "$(new_evals progress.txt)" -lt $want ]; do
    sleep 0.05
  done
  sleep "$(awk -v r=$RANDOM 'BEGIN { printf "%.3f", 0.4 * r / 32768 }')"
  if kill -9 $pid 2>/dev/null; then kills=$((kills + 1)); fi
  wait $pid 2>/dev/null || true
  n=$(rows run/study.db)
  [ "$n" -ge "$last" ] || fail "round $r: study.db went from $last to $n evaluations"
  echo "  round $r: killed after $want new evaluation(s) + a moment; $n recorded"
  last=$n
  cmd=("$flexpm" optimize --resume run)
  [ -e run/optimum.json ] && [ "$n" -ge "$(rows ref/study.db)" ] && break
done
[ -e run/study.db ] || fail "no study.db after the kills"
"$flexpm" optimize --resume run --quiet || fail "the final resume failed"
[ "$(rows run/study.db)" -eq "$(rows ref/study.db)" ] ||
  fail "resumed study recorded $(rows run/study.db) evaluations, uninterrupted $(rows ref/study.db)"
for f in optimum.json design.yaml report.html; do
  cmp "ref/$f" "run/$f" || fail "$f after $kills kills differs from the uninterrupted run"
done
echo "  $kills kills survived; optimum.json, design.yaml, report.html identical"

echo "== 3. a full disk"
# ulimit -f: a write past 64 KiB fails with EFBIG (SIGXFSZ ignored, as a
# full disk's ENOSPC would); every command must say so and exit non-zero.
full() { (trap '' XFSZ; ulimit -f 64; exec "$@"); }
set +e
full "$flexpm" simulate "$root/configs/aluminium.yaml" -o disk_sim --quiet 2> err.txt; rc=$?
set -e
[ $rc -eq 1 ] || fail "simulate on a full disk: exit $rc, expected 1"
grep -qi "file too large\|no space\|cannot write" err.txt || fail "simulate: message: $(cat err.txt)"
[ ! -e disk_sim/trajectory.csv ] && [ ! -e disk_sim/summary.json ] || fail "simulate left results"
ls -A disk_sim 2>/dev/null | grep -q . && fail "simulate left files: $(ls -A disk_sim)"
echo "  simulate: $(head -c 160 err.txt)"
set +e
full "$flexpm" report run -o "$tmp/disk_report.html" 2> err.txt; rc=$?
set -e
[ $rc -ne 0 ] || fail "report on a full disk succeeded"
grep -qi "file too large\|no space\|cannot write" err.txt || fail "report: message: $(cat err.txt)"
[ ! -e disk_report.html ] || fail "report left a half-written page"
echo "  report: $(head -c 160 err.txt)"
set +e
full "$flexpm" sweep "$root/configs/sweep_stiffness.yaml" -o disk_sweep --quiet 2> err.txt; rc=$?
set -e
[ $rc -ne 0 ] || fail "sweep on a full disk succeeded"
[ ! -e disk_sweep/sweep.csv ] || fail "sweep left sweep.csv"
echo "  sweep: exit $rc: $(head -c 160 err.txt)"
set +e
(trap '' XFSZ; ulimit -f 16; exec "$flexpm" optimize "$study" -o disk_opt --quiet) 2> err.txt; rc=$?
set -e
[ $rc -ne 0 ] || fail "optimize on a full disk succeeded"
[ ! -e disk_opt/optimum.json ] || fail "optimize wrote optimum.json on a full disk"
echo "  optimize: exit $rc: $(head -c 160 err.txt)"

echo "== 4. the same config twice: the same bytes"
"$flexpm" optimize "$study" -o ref2 --quiet
for f in optimum.json design.yaml report.html report.md; do
  cmp "ref/$f" "ref2/$f" || fail "two runs of the same study differ in $f"
done
(cd ref && find figures -type f | sort | xargs sha256sum) > a.sum
(cd ref2 && find figures -type f | sort | xargs sha256sum) > b.sum
cmp a.sum b.sum || fail "two runs of the same study differ in their figures"
"$flexpm" sweep "$root/configs/sweep_stiffness.yaml" -o s1 --quiet
"$flexpm" sweep "$root/configs/sweep_stiffness.yaml" -o s2 --quiet
for f in sweep.csv sweep.json report.html; do
  cmp "s1/$f" "s2/$f" || fail "two runs of the same sweep differ in $f"
done
"$flexpm" simulate "$root/configs/paper.yaml" -o p1 --quiet
"$flexpm" simulate "$root/configs/paper.yaml" -o p2 --quiet
cmp p1/trajectory.csv p2/trajectory.csv && cmp p1/summary.json p2/summary.json ||
  fail "two runs of the same simulation differ"
echo "all fault checks passed"
