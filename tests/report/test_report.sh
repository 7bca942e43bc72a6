#!/usr/bin/env bash
# test_report.sh — `flexpm report`, the reports written at the end of
# optimize and sweep, and `flexpm reproduce`, end to end: every report
# parses (HTML and XML), has its sections and figures, fetches nothing,
# escapes config text, follows the data, and Chromium renders it.
#
# usage: test_report.sh FLEXPM SOURCE_ROOT
set -euo pipefail
flexpm=$(realpath "$1")
root=$2
check="python3 $root/tests/report/check_report.py"
tmp=$(mktemp -d /tmp/fpm_test_report.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$tmp"

run_figs="error_x,error_y,error_phi,tip,modal,force"

echo "== a simulation, with config text that is markup"
# A config whose file name and comments hold markup; the name becomes the
# report's title and the figures' legends, the comments its provenance.
mkdir cfg
name='x<script>alert(1)<'
cat > "cfg/$name.yaml" <<EOF
# <script>alert("comment")</script> & <b>bold</b>
base: $root/configs/tip_patch.yaml
EOF
"$flexpm" simulate "cfg/$name.yaml" -o sim --quiet
"$flexpm" report sim > out.txt
grep -q "sim/report.html" out.txt || fail "report did not name its file"
$check html sim/report.html --sections summary,figures,provenance \
  --figures "$run_figs,voltage,eq34" --text "&lt;script&gt;alert(1)&lt;" \
  --text "&lt;b&gt;bold&lt;/b&gt;"
if grep -qi "<script\|<b>" sim/report.html sim/figures/*.svg; then
  fail "unescaped config text in the report"
fi
[ "$(ls sim/figures | wc -l)" -eq 8 ] || fail "expected 8 figure files, got $(ls sim/figures)"

echo "== two reports of the same results are identical (fixed date)"
export SOURCE_DATE_EPOCH=1700000000
"$flexpm" report sim -o one.html > /dev/null
"$flexpm" report sim -o two.html > /dev/null
cmp one.html two.html || fail "reports of the same results differ"
grep -q "2023-11-14 22:13:20 UTC" one.html || fail "SOURCE_DATE_EPOCH not used for the date"

echo "== figures follow the data"
cp -r sim sim2
# Double e_x in every sample: e_x's figure changes, the force's does not.
python3 - sim2/trajectory.csv <<'EOF'
import sys
p = sys.argv[1]
lines = open(p).read().splitlines()
head = lines[0].split(",")
c = head.index("ex")
out = [lines[0]]
for l in lines[1:]:
    v = l.split(",")
    v[c] = repr(2 * float(v[c]))
    out.append(",".join(v))
open(p + ".new", "w").write("\n".join(out) + "\n")
EOF
mv sim2/trajectory.csv.new sim2/trajectory.csv
"$flexpm" report sim2 > /dev/null
cmp -s sim/figures/error_x.svg sim2/figures/error_x.svg && fail "error_x.svg did not change with the data"
cmp sim/figures/force.svg sim2/figures/force.svg || fail "force.svg changed though its data did not"

echo "== bad input"
set +e
"$flexpm" report "$tmp/cfg" 2> err.txt; rc=$?
set -e
[ $rc -eq 2 ] || fail "report of a directory without results: exit $rc, expected 2"
grep -q "holds no flexpm results" err.txt || fail "message: $(cat err.txt)"
set +e
"$flexpm" report "$tmp/nowhere" 2> err.txt; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "is not a directory" err.txt || fail "missing directory: exit $rc, $(cat err.txt)"
echo '{"truncated": ' > sim2/summary.json
set +e
"$flexpm" report sim2 -o "$tmp/sim2/new.html" 2> err.txt; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "summary.json" err.txt || fail "bad summary.json: exit $rc, $(cat err.txt)"
[ ! -e sim2/new.html ] || fail "a failed report left a file"

echo "== an optimization (written by optimize itself)"
"$flexpm" optimize "$root/configs/study_gains.yaml" -o opt --quiet
$check html opt/report.html --sections summary,design,figures,provenance \
  --figures "$run_figs,voltage,eq34,history_objective,history_violation" \
  --text "control.kp" --text "pzt.kf" --text "stability_eig_1" --text "baseline" \
  --text "optimizer.algorithm"
[ ! -e opt/study.db-wal ] || fail "the report left study.db-wal behind"
"$flexpm" optimize "$root/configs/study_gains.yaml" -o opt_nr --quiet --no-report
[ ! -e opt_nr/report.html ] || fail "--no-report wrote a report"

echo "== sweeps: stiffness (numeric axis, rigid case) and materials (bars)"
"$flexpm" sweep "$root/configs/sweep_stiffness.yaml" -o sw --quiet
$check html sw/report.html --sections summary,figures,provenance \
  --figures settling_time_vs_axis1,residual_rms_vs_axis1,error_x --text "rigid model"
cat > mat.yaml <<EOF
sweep:
  name: two_materials
  system: $root/configs/aluminium.yaml
axes:
  - materials: [aluminium, steel, cfrp_ud]
EOF
"$flexpm" sweep mat.yaml -o mat --quiet
$check html mat/report.html --figures materials_settling_time,materials_residual_rms,error_x \
  --text "steel"

# Re-optimized at every point: the profiles are those of each point's optimum.
"$flexpm" sweep "$root/tests/sweep/reopt.yaml" -o reopt --quiet
$check html reopt/report.html --figures settling_time_vs_axis1,error_x --text "re-optimized"
grep -q "could not be simulated" reopt/report.html && fail "a re-optimized point was not simulated again"

# A Monte Carlo sweep with a spec: the yield section and the distributions.
cat > mc.yaml <<EOF
sweep:
  name: mc
  system: $root/configs/rigid.yaml
  design: latin_hypercube
  samples: 6
  seed: 3
axes:
  - key: control.kp
    range: {from: 5000, to: 20000, count: 2}
spec: {settling_time_max: 0.04, residual_rms_max: 1.8e-5, peak_force_max: 400}
EOF
"$flexpm" sweep mc.yaml -o mc --quiet
$check html mc/report.html --sections summary,yield,figures,provenance \
  --figures cdf_settling_time,cdf_residual_rms,cdf_peak_force,settling_time_vs_axis1 \
  --text "2 of 6 points meet every spec" --text "Wilson score, 95 % interval 9.7 % to 70.0 %" \
  --text "residual_rms_max (4 points)"

echo "== the paper reproduced"
"$flexpm" reproduce -o repro --quiet "$root/configs"
$check html repro/report.html --sections summary,statements,fig4,fig5-10,eq34,provenance \
  --figures "error_x,error_x_2,tip,modal,modal_2,force,voltage,eq34,eq34_2" \
  --text "the rigid-body model enters steady state after 30 ms" --text "differs"
for c in rigid aluminium stiff730 paper tip_patch; do
  [ -s "repro/$c/summary.json" ] || fail "reproduce did not keep $c/summary.json"
done
"$flexpm" report repro/aluminium > /dev/null

echo "== Chromium renders the reports"
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "SKIP: chromium is not installed (apt-get install chromium); render check not run"
  exit 0
fi
for r in opt repro; do
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --screenshot="$tmp/$r.png" --window-size=1000,1600 "file://$tmp/$r/report.html" \
    > /dev/null 2>&1 || true
  [ -s "$tmp/$r.png" ] || fail "chromium wrote no screenshot of $r/report.html"
  $check png "$tmp/$r.png"
done
echo "all report checks passed"
