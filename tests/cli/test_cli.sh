#!/usr/bin/env bash
# test_cli.sh — end-to-end and bad-input tests of the flexpm command line.
#
#   bash tests/cli/test_cli.sh [BUILD/flexpm [SOURCE_ROOT]]
#
# One function per case; each runs in a subshell in a fresh directory under
# a temporary root and prints `ok N - name` or `not ok N - name` (with `#`
# diagnostics).  A case marked TODO is a known bug: it is reported as
# `not ok N - name # TODO ...` and does not fail the run (TAP semantics);
# set FLEXPM_TEST_STRICT=1 to count TODO failures as failures.  The run
# exits non-zero if any case failed and ends with "cli: N passed, N failed,
# N skipped".  Needs bash, coreutils, grep, sed and awk (any POSIX awk,
# mawk included); no python3 or jq.  KEEP_TMP=1 keeps the temporary root.
set -u

SRC=${2:-$(cd "$(dirname "$0")/../.." && pwd)}
FLEXPM=${1:-$SRC/build/flexpm}
case $FLEXPM in /*) ;; *) FLEXPM=$(pwd)/$FLEXPM ;; esac
SRC=$(cd "$SRC" && pwd) || exit 1
CONFIGS=$SRC/configs
BAD=$SRC/tests/bad_inputs
# Every flexpm run is bounded: a hang is a failure, not a stuck CI.
RUN_TIMEOUT=${FLEXPM_TEST_TIMEOUT:-120}

if [ ! -x "$FLEXPM" ]; then
  echo "not ok 1 - flexpm executable '$FLEXPM' not found"
  echo "cli: 0 passed, 1 failed, 0 skipped"
  exit 1
fi

ROOT=$(mktemp -d "${TMPDIR:-/tmp}/flexpm-cli.XXXXXX") || exit 1
if [ "${KEEP_TMP:-0}" = 1 ]; then
  echo "# temporary files kept in $ROOT"
else
  trap 'rm -rf "$ROOT"' EXIT
fi

# ---- helpers ---------------------------------------------------------------

# diag MSG...: a diagnostic line; fail MSG...: diagnostic, then return 1.
diag() { printf '#   %s\n' "$*"; }
fail() { diag "$@"; return 1; }

# fx ARGS...: run flexpm; stdout -> ./out, stderr -> ./err, status -> $RC.
fx() {
  timeout "$RUN_TIMEOUT" "$FLEXPM" "$@" >out 2>err
  RC=$?
  return 0
}

show_err() { sed 's/^/#     stderr: /' err | head -n 12; }

# expect_rc N: the last fx exited with N.
expect_rc() {
  [ "$RC" = "$1" ] && return 0
  diag "exit status $RC, expected $1 (flexpm ${LAST_ARGS:-})"
  show_err
  return 1
}

# err_has TEXT...: each TEXT occurs in stderr (fixed strings).
err_has() {
  local s
  for s in "$@"; do
    grep -qF -- "$s" err || { diag "stderr lacks '$s'"; show_err; return 1; }
  done
}

# err_matches ERE: stderr matches the extended regular expression.
err_matches() {
  grep -qE -- "$1" err || { diag "stderr does not match /$1/"; show_err; return 1; }
}

# no_output DIR: DIR does not exist or is empty (a failed run writes nothing).
no_output() {
  if [ -e "$1" ] && [ -n "$(ls -A "$1" 2>/dev/null)" ]; then
    diag "failed run left files in $1:"
    ls -la "$1" | sed 's/^/#     /'
    return 1
  fi
  [ ! -e "$1" ] || [ -d "$1" ] || fail "failed run created the file $1"
}

# no_tmp_files DIR: no temporary file (NAME.tmp.XXXXXX) left anywhere under DIR.
no_tmp_files() {
  local left
  left=$(find "$1" -name '*.tmp.*' 2>/dev/null)
  [ -z "$left" ] || fail "temporary files left behind: $left"
}

# The JSON flattener: reads one JSON text, prints one "path<TAB>value" line
# per scalar (path like solver.stats.steps or locked[0].freq_hz; strings keep
# their quotes and escapes), exits 1 on a syntax error.  Written for any
# POSIX awk so that the tests need no python3 or jq.
JSON_AWK='
function fail(msg) { printf "json: %s at offset %d\n", msg, pos > "/dev/stderr"; bad = 1; exit 1 }
function skip_ws() { while (pos <= len && index(" \t\r\n", substr(s, pos, 1))) pos++ }
function value(path,   c, rest) {
  skip_ws(); c = substr(s, pos, 1)
  if (c == "{") return object(path)
  if (c == "[") return array(path)
  rest = substr(s, pos)
  if (c == "\"") { if (!match(rest, /^"([^"\\]|\\.)*"/)) fail("bad string") }
  else if (!match(rest, /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?/) &&
           !match(rest, /^(true|false|null)/)) fail("bad value")
  print path "\t" substr(rest, 1, RLENGTH); pos += RLENGTH
}
function object(path,   key, rest, c) {
  pos++; skip_ws()
  if (substr(s, pos, 1) == "}") { pos++; print path "\t{}"; return }
  for (;;) {
    skip_ws(); rest = substr(s, pos)
    if (!match(rest, /^"([^"\\]|\\.)*"/)) fail("expected a key")
    key = substr(rest, 2, RLENGTH - 2); pos += RLENGTH; skip_ws()
    if (substr(s, pos, 1) != ":") fail("expected a colon")
    pos++; value(path == "" ? key : path "." key); skip_ws()
    c = substr(s, pos, 1); pos++
    if (c == "}") return
    if (c != ",") fail("expected a comma or }")
  }
}
function array(path,   i, c) {
  pos++; skip_ws()
  if (substr(s, pos, 1) == "]") { pos++; print path "\t[]"; return }
  for (i = 0; ; i++) {
    value(path "[" i "]"); skip_ws()
    c = substr(s, pos, 1); pos++
    if (c == "]") return
    if (c != ",") fail("expected a comma or ]")
  }
}
{ s = s $0 "\n" }
END {
  if (bad) exit 1
  len = length(s); pos = 1
  if (len <= 1) fail("empty input")
  value(""); skip_ws()
  if (pos <= len) fail("trailing text")
}'

# json_flat FILE > FLAT: flatten a JSON file; fails on invalid JSON.
json_flat() {
  awk "$JSON_AWK" "$1" || { diag "$1 is not valid JSON"; return 1; }
}

# jget FLAT PATH: the value at PATH of a flattened JSON ("" if absent).
jget() { awk -F '\t' -v k="$2" '$1 == k { print substr($0, length(k) + 2); exit }' "$1"; }

# jhas FLAT PATH...: every PATH (an exact path, or a prefix of one such as
# "locked" for locked[0].freq_hz) is in the flattened JSON.
jhas() {
  local f=$1 k
  shift
  for k in "$@"; do
    awk -F '\t' -v k="$k" '$1 == k || index($1, k "[") == 1 || index($1, k ".") == 1 { found = 1 }
      END { exit !found }' "$f" || { diag "JSON has no key $k"; return 1; }
  done
}

# num_cmp A OP B: numeric comparison in awk (OP one of < <= > >= == !=).
num_cmp() { awk -v a="$1" -v b="$3" -v op="$2" 'BEGIN {
  if (op == "<") r = a < b; else if (op == "<=") r = a <= b; else if (op == ">") r = a > b
  else if (op == ">=") r = a >= b; else if (op == "==") r = a == b; else r = a != b
  exit !r }'; }

# The columns every trajectory.csv starts with, in this order.
CSV_PREFIX=t,xp,yp,phi,ex,ey,ephi,rho1,rho2,rho3,beta1,beta2,beta3,w1,w2,w3,F1,F2,F3,V1,V2,V3

# check_csv FILE HORIZON DT: header, one numeric row per DT from 0 to HORIZON.
check_csv() {
  local f=$1 h=$2 dt=$3 msg
  [ -s "$f" ] || fail "$f missing or empty" || return 1
  msg=$(awk -F, -v prefix="$CSV_PREFIX" -v h="$h" -v dt="$dt" '
    function abs(x) { return x < 0 ? -x : x }
    NR == 1 {
      n = split(prefix, want, ",")
      for (i = 1; i <= n; i++)
        if ($i != want[i]) { printf "header column %d is \"%s\", expected \"%s\"\n", i, $i, want[i]; bad = 1; exit }
      ncol = NF; next
    }
    {
      if (NF != ncol) { printf "row %d has %d fields, the header %d\n", NR, NF, ncol; bad = 1; exit }
      for (i = 1; i <= NF; i++)
        if ($i !~ /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][-+]?[0-9]+)?$/) {
          printf "row %d column %d is not a number: \"%s\"\n", NR, i, $i; bad = 1; exit }
      k = NR - 2
      if (abs($1 - k * dt) > 1e-9 * dt + 1e-15) {
        printf "row %d: t = %s, expected %.17g\n", NR, $1, k * dt; bad = 1; exit }
      last = $1
    }
    END {
      if (bad) exit 1
      rows = NR - 1; want_rows = int(h / dt + 0.5) + 1
      if (rows != want_rows) { printf "%d data rows, expected horizon/output_dt + 1 = %d\n", rows, want_rows; exit 1 }
      if (abs(last - h) > 1e-9 * dt) { printf "last t = %s, expected the horizon %s\n", last, h; exit 1 }
    }' "$f") || fail "$f: $msg"
}

# ---- the runner ------------------------------------------------------------

N=0 PASSED=0 FAILED=0 SKIPPED=0 TODO_OPEN=0

# t NAME FUNCTION [TODO-REASON]: run FUNCTION in a subshell in its own
# directory.  Exit status 0 = ok, 77 = skipped (reason on the last line of
# its output), anything else = not ok.
t() {
  local name=$1 fn=$2 todo=${3:-} dir rc output
  N=$((N + 1))
  dir=$ROOT/$N
  mkdir -p "$dir"
  output=$(cd "$dir" && (set -u; "$fn") 2>&1)
  rc=$?
  if [ "$rc" = 77 ]; then
    echo "ok $N - $name # SKIP ${output##*$'\n'}"
    SKIPPED=$((SKIPPED + 1))
  elif [ -n "$todo" ]; then
    if [ "$rc" = 0 ]; then
      echo "ok $N - $name # TODO $todo (passes now: remove the TODO)"
      PASSED=$((PASSED + 1))
    else
      echo "not ok $N - $name # TODO $todo"
      [ -n "$output" ] && printf '%s\n' "$output"
      TODO_OPEN=$((TODO_OPEN + 1))
      if [ "${FLEXPM_TEST_STRICT:-0}" = 1 ]; then FAILED=$((FAILED + 1)); else SKIPPED=$((SKIPPED + 1)); fi
    fi
  elif [ "$rc" = 0 ]; then
    echo "ok $N - $name"
    PASSED=$((PASSED + 1))
  else
    echo "not ok $N - $name"
    [ -n "$output" ] && printf '%s\n' "$output"
    FAILED=$((FAILED + 1))
  fi
}

skip() { echo "$*"; exit 77; }

# ---- 8. help and version ---------------------------------------------------

case_help_top() {
  local a
  for a in --help -h help; do
    fx "$a"; LAST_ARGS=$a
    expect_rc 0 || return 1
    grep -q '^usage: flexpm COMMAND' out || fail "flexpm $a: no usage line on stdout" || return 1
    grep -q 'simulate CONFIG' out && grep -q 'modes CONFIG' out ||
      fail "flexpm $a does not list the commands" || return 1
  done
}

# The lean flexpm (src/cli/main.c): a run's commands without MPI, NLopt,
# Ipopt or PLplot loaded; the others handed to flexpm-full beside it, and a
# clear error, exit 1, when that is missing.
case_lean_binary() {
  command -v ldd >/dev/null || skip "no ldd"
  local libs
  libs=$(ldd "$FLEXPM") || fail "ldd $FLEXPM failed" || return 1
  if printf '%s\n' "$libs" | grep -E 'libmpi|libipopt|libnlopt|libplplot'; then
    fail "flexpm loads the libraries of the other commands (above)"; return 1
  fi
  [ -x "$(dirname "$FLEXPM")/flexpm-full" ] || fail "no flexpm-full beside $FLEXPM" || return 1
  fx optimize --help; LAST_ARGS="optimize --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm optimize STUDY' out || fail "optimize --help not run by flexpm-full" || return 1
  mkdir alone && cp "$FLEXPM" alone/flexpm || return 1
  timeout "$RUN_TIMEOUT" ./alone/flexpm sweep "$CONFIGS/sweep_stiffness.yaml" -o s >out 2>err
  RC=$?; LAST_ARGS="sweep (no flexpm-full)"
  expect_rc 1 || return 1
  err_has "needs" && err_has "flexpm-full" || return 1
  [ ! -e s ] || fail "the refused sweep wrote its directory"
}

case_help_simulate() {
  fx simulate --help; LAST_ARGS="simulate --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm simulate CONFIG' out || fail "no usage line on stdout" || return 1
  grep -q -- '--set section.key=value' out && grep -q -- '-o DIR' out &&
    grep -q 'trajectory.csv' out && grep -q 'summary.json' out ||
    fail "the help does not describe --set, -o and the output files"
  [ ! -s err ] || fail "stderr not empty"
}

case_help_modes() {
  fx modes --help; LAST_ARGS="modes --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm modes CONFIG' out || fail "no usage line on stdout" || return 1
  grep -q 'closed_loop_stable' out || fail "the help does not mention closed_loop_stable"
}

case_help_after_config() {
  # --help anywhere among the options wins, and runs nothing.
  fx simulate "$CONFIGS/rigid.yaml" -o sim --help; LAST_ARGS="simulate CONFIG -o sim --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm simulate' out || fail "no usage" || return 1
  [ ! -e sim ] || fail "--help ran the simulation"
}

case_version() {
  fx --version; LAST_ARGS=--version
  expect_rc 0 || return 1
  grep -qE '^flexpm [0-9]+\.[0-9]+\.[0-9]+' out || fail "no version in: $(cat out)"
}

# ---- 1. outputs ------------------------------------------------------------

case_outputs() {
  local k flat
  fx simulate "$CONFIGS/rigid.yaml" -o x; LAST_ARGS="simulate rigid.yaml -o x"
  expect_rc 0 || return 1
  [ -f x/trajectory.csv ] && [ -f x/summary.json ] || fail "x/ lacks trajectory.csv or summary.json" || return 1
  check_csv x/trajectory.csv 0.1 1e-4 || return 1
  json_flat x/summary.json > flat || return 1
  jhas flat settling_time_s settled band_m residual_rms_m max_abs_w_m max_abs_V_V max_abs_F_N \
    flexpm_version config_source config_resolved solver.rtol solver.atol solver.output_dt_s \
    solver.max_steps solver.stats.steps || return 1
  [ "$(jget flat solver.rtol)" = 1e-08 ] || fail "solver.rtol = $(jget flat solver.rtol), expected 1e-08" || return 1
  [ "$(jget flat band_m)" = 2e-05 ] || fail "band_m = $(jget flat band_m)" || return 1
  fx --version
  [ "$(jget flat flexpm_version)" = "\"$(awk '{ print $2 }' out)\"" ] ||
    fail "summary flexpm_version $(jget flat flexpm_version) is not the version $(cat out)" || return 1
  no_tmp_files . || return 1
  [ "$(ls -A x | sort | tr '\n' ' ')" = "summary.json trajectory.csv " ] ||
    fail "unexpected files in x/: $(ls -A x)"
}

case_stdout_summary() {
  fx simulate "$CONFIGS/rigid.yaml" -o x; LAST_ARGS="simulate rigid.yaml -o x"
  expect_rc 0 || return 1
  grep -q 'settling time' out && grep -q 'results in *x/' out ||
    fail "stdout lacks the summary: $(cat out)" || return 1
  fx simulate "$CONFIGS/rigid.yaml" -o y --quiet; LAST_ARGS="simulate rigid.yaml -o y --quiet"
  expect_rc 0 || return 1
  [ ! -s out ] || fail "--quiet printed: $(cat out)" || return 1
  [ -f y/summary.json ] || fail "--quiet wrote no results"
}

case_short_grid() {
  # A coarser grid and a shorter horizon: 0.02/5e-4 + 1 = 41 rows.  The
  # rigid move does not settle in 20 ms: that is reported as such, not as
  # a settling time equal to the horizon.
  local flat
  fx simulate "$CONFIGS/rigid.yaml" --set simulation.horizon=0.02 --set simulation.output_dt=5e-4 -o x
  LAST_ARGS="simulate rigid.yaml horizon=0.02 output_dt=5e-4"
  expect_rc 0 || return 1
  check_csv x/trajectory.csv 0.02 5e-4 || return 1
  json_flat x/summary.json > flat || return 1
  [ "$(jget flat settled)" = false ] || fail "settled = $(jget flat settled), expected false" || return 1
  [ "$(jget flat settling_time_s)" = null ] ||
    fail "settling_time_s = $(jget flat settling_time_s), expected null when not settled"
}

case_default_outdir() {
  cp -R "$CONFIGS" configs || return 1
  fx simulate configs/rigid.yaml --quiet; LAST_ARGS="simulate configs/rigid.yaml (no -o)"
  expect_rc 0 || return 1
  [ -f results/rigid/trajectory.csv ] && [ -f results/rigid/summary.json ] ||
    fail "no results/rigid/{trajectory.csv,summary.json}: $(find . -path ./configs -prune -o -print)" || return 1
  check_csv results/rigid/trajectory.csv 0.1 1e-4 || return 1
  no_tmp_files .
}

case_overwrite() {
  # A second run into the same directory replaces the results completely.
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set control.kp=20000 -o x
  expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet -o x
  expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet -o fresh
  expect_rc 0 || return 1
  cmp -s x/trajectory.csv fresh/trajectory.csv || fail "trajectory.csv not replaced" || return 1
  cmp -s x/summary.json fresh/summary.json || fail "summary.json not replaced" || return 1
  no_tmp_files .
}

# ---- 2. settling time vs the CSV -------------------------------------------

# settle_consistent DIR: the last sample outside the band is before
# settling_time_s; every sample from settling_time_s + output_dt on is inside.
# Also the peaks of summary.json are the peaks of the samples.
settle_consistent() {
  local d=$1 flat ts band dt msg
  json_flat "$d/summary.json" > "$d.flat" || return 1
  flat=$d.flat
  [ "$(jget "$flat" settled)" = true ] || fail "$d: not settled" || return 1
  ts=$(jget "$flat" settling_time_s) band=$(jget "$flat" band_m) dt=$(jget "$flat" solver.output_dt_s)
  msg=$(awk -F, -v ts="$ts" -v band="$band" -v dt="$dt" \
      -v W="$(jget "$flat" max_abs_w_m)" -v F="$(jget "$flat" max_abs_F_N)" -v V="$(jget "$flat" max_abs_V_V)" '
    function abs(x) { return x < 0 ? -x : x }
    function max3(a, b, c) { a = abs(a); b = abs(b); c = abs(c); return a > b ? (a > c ? a : c) : (b > c ? b : c) }
    function close_to(a, b) { return abs(a - b) <= 1e-12 * abs(b) + 1e-300 }
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; R = 0.1 / sqrt(3); next }
    {
      t = $col["t"]
      m = max3($col["ex"], $col["ey"], R * $col["ephi"])
      if (m > band * (1 + 1e-9)) { last_out = t; any_out = 1 }
      if (t >= ts + dt && m > band * (1 + 1e-9)) {
        printf "sample t = %s is outside the band (%.6g m > %g m) after settling_time_s = %s\n", t, m, band, ts; bad = 1; exit }
      w = max3($col["w1"], $col["w2"], $col["w3"]); if (w > maxw) maxw = w
      f = max3($col["F1"], $col["F2"], $col["F3"]); if (f > maxf) maxf = f
      v = max3($col["V1"], $col["V2"], $col["V3"]); if (v > maxv) maxv = v
    }
    END {
      if (bad) exit 1
      if (!any_out) { print "no sample is ever outside the band: the check is vacuous"; exit 1 }
      if (!(last_out < ts)) { printf "last sample outside the band at t = %s, not before settling_time_s = %s\n", last_out, ts; exit 1 }
      if (!close_to(maxw, W)) { printf "max |w| of the samples %.17g != max_abs_w_m %s\n", maxw, W; exit 1 }
      if (!close_to(maxf, F)) { printf "max |F| of the samples %.17g != max_abs_F_N %s\n", maxf, F; exit 1 }
      if (!close_to(maxv, V)) { printf "max |V| of the samples %.17g != max_abs_V_V %s\n", maxv, V; exit 1 }
    }' "$d/trajectory.csv") || fail "$d: $msg"
}

case_settling_rigid() {
  fx simulate "$CONFIGS/rigid.yaml" --quiet -o rigid
  expect_rc 0 || return 1
  settle_consistent rigid
}

case_settling_flexible() {
  fx simulate "$CONFIGS/aluminium.yaml" --quiet -o alu
  expect_rc 0 || return 1
  settle_consistent alu
}

case_peaks_pzt() {
  # Short PZT run: the voltage peak of summary.json is the samples' peak.
  local flat
  fx simulate "$CONFIGS/paper.yaml" --quiet --set simulation.horizon=0.03 -o pzt
  expect_rc 0 || return 1
  check_csv pzt/trajectory.csv 0.03 1e-4 || return 1
  json_flat pzt/summary.json > flat || return 1
  num_cmp "$(jget flat max_abs_V_V)" '>' 0 || fail "max_abs_V_V is 0 with the PZT on" || return 1
  awk -F, -v V="$(jget flat max_abs_V_V)" 'function abs(x) { return x < 0 ? -x : x }
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { for (k = 1; k <= 3; k++) { v = abs($col["V" k]); if (v > m) m = v } }
    END { exit !(abs(m - V) <= 1e-12 * V) }' pzt/trajectory.csv ||
    fail "max |V| of the samples differs from max_abs_V_V"
}

case_grid_independence() {
  # The trajectory must not depend on the output grid: the samples of a
  # coarse grid (0.003 s, not a divisor of t_f = 0.01 s) and of a single
  # interval (output_dt = horizon) equal those of the fine grid.
  local msg
  fx simulate "$CONFIGS/rigid.yaml" --quiet -o fine
  expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set simulation.output_dt=0.003 --set simulation.horizon=0.099 -o coarse
  expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set simulation.output_dt=0.1 -o one
  expect_rc 0 || return 1
  msg=$(awk -F, 'function abs(x) { return x < 0 ? -x : x }
    FNR == 1 { file++; next }
    file == 1 { x[sprintf("%.6f", $1)] = $2; next }
    { key = sprintf("%.6f", $1)
      if (!(key in x)) next
      if (abs($2 - x[key]) > 1e-9) {
        printf "%s: xp(t = %s) = %s, the fine grid has %s\n", FILENAME, $1, $2, x[key]; bad = 1; exit } }
    END { exit bad }' fine/trajectory.csv coarse/trajectory.csv one/trajectory.csv) || { fail "$msg"; return 1; }
  json_flat fine/summary.json > f1 && json_flat one/summary.json > f2 || return 1
  [ "$(jget f1 settling_time_s)" = "$(jget f2 settling_time_s)" ] ||
    num_cmp "$(awk -v a="$(jget f1 settling_time_s)" -v b="$(jget f2 settling_time_s)" 'BEGIN { d = a - b; print (d < 0 ? -d : d) }')" '<' 1e-6 ||
    fail "settling_time_s is $(jget f1 settling_time_s) with output_dt = 1e-4, $(jget f2 settling_time_s) with output_dt = 0.1"
}

# ---- 3. determinism --------------------------------------------------------

case_determinism() {
  local cfg
  for cfg in rigid aluminium; do
    fx simulate "$CONFIGS/$cfg.yaml" --quiet -o "$cfg.1"; expect_rc 0 || return 1
    fx simulate "$CONFIGS/$cfg.yaml" --quiet -o "$cfg.2"; expect_rc 0 || return 1
    cmp "$cfg.1/trajectory.csv" "$cfg.2/trajectory.csv" >/dev/null || fail "$cfg: trajectory.csv differs between two runs" || return 1
    cmp "$cfg.1/summary.json" "$cfg.2/summary.json" >/dev/null || fail "$cfg: summary.json differs between two runs" || return 1
  done
}

# trajectory.csv is written by the sample thread while the run goes on
# (two CPUs); on one CPU (taskset) the rows are made and written by the
# integrating thread; with --sens too.  The same bytes every way.
case_sample_thread_same_bytes() {
  command -v taskset >/dev/null || skip "no taskset"
  local cfg
  for cfg in aluminium servo; do
    fx simulate "$CONFIGS/$cfg.yaml" --quiet -o "$cfg.two"; expect_rc 0 || return 1
    timeout "$RUN_TIMEOUT" taskset -c 0 "$FLEXPM" simulate "$CONFIGS/$cfg.yaml" --quiet -o "$cfg.one" >out 2>err
    RC=$?; expect_rc 0 || return 1
    local f
    for f in trajectory.csv summary.json; do
      cmp "$cfg.two/$f" "$cfg.one/$f" >/dev/null || fail "$cfg: $f differs between two CPUs and one" || return 1
    done
  done
  # with sensitivities the samples stay on the integrating thread
  fx simulate "$CONFIGS/aluminium.yaml" --sens control.kp --quiet -o sens.two; expect_rc 0 || return 1
  timeout "$RUN_TIMEOUT" taskset -c 0 "$FLEXPM" simulate "$CONFIGS/aluminium.yaml" --sens control.kp \
    --quiet -o sens.one >out 2>err
  RC=$?; expect_rc 0 || return 1
  cmp sens.two/trajectory.csv sens.one/trajectory.csv >/dev/null ||
    fail "--sens: trajectory.csv differs between two CPUs and one" || return 1
}

# A run that fails after the sample thread wrote rows of trajectory.csv
# leaves the previous results as they were, and no temporary file.
case_fail_mid_run_keeps_old() {
  fx simulate "$CONFIGS/aluminium.yaml" --quiet -o res; expect_rc 0 || return 1
  cp res/trajectory.csv before.csv
  fx simulate "$CONFIGS/aluminium.yaml" --set manipulator.slider_disturbance=20 \
    --set manipulator.rail_stroke=0.1596 --quiet -o res
  LAST_ARGS="slider_disturbance=20 rail_stroke=0.1596"
  expect_rc 1 && err_has 'slider left its rail' || return 1
  cmp res/trajectory.csv before.csv >/dev/null || fail "the previous trajectory.csv changed" || return 1
  [ -z "$(ls res | grep -v '^trajectory.csv$' | grep -v '^summary.json$')" ] ||
    fail "left in res/: $(ls res | tr '\n' ' ')" || return 1
}

# ---- 4. --set --------------------------------------------------------------

case_set_override() {
  fx simulate "$CONFIGS/rigid.yaml" --quiet -o base; expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set control.kp=20000 -o kp; expect_rc 0 || return 1
  json_flat base/summary.json > b && json_flat kp/summary.json > k || return 1
  [ "$(jget b settling_time_s)" != "$(jget k settling_time_s)" ] ||
    fail "control.kp=20000 did not change the settling time" || return 1
  if cmp -s base/trajectory.csv kp/trajectory.csv; then fail "control.kp=20000 did not change the trajectory"; return 1; fi
  jget k config_source | grep -qF '# --set control.kp=20000' ||
    fail "config_source does not record the --set" || return 1
  jget k config_resolved | grep -qF 'kp: 20000' ||
    fail "config_resolved does not have kp: 20000" || return 1
  if jget b config_source | grep -qF -- '# --set'; then fail "config_source of a run without --set records one"; return 1; fi
}

case_set_equals_form() {
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set control.kp=20000 -o a; expect_rc 0 || return 1
  fx simulate "$CONFIGS/rigid.yaml" --quiet --set=control.kp=20000 -o b; expect_rc 0 || return 1
  cmp -s a/trajectory.csv b/trajectory.csv || fail "--set=k=v and --set k=v give different results" || return 1
  # The last --set of a key wins; options may come before CONFIG.
  fx simulate --set control.kp=1 --quiet --set=control.kp=20000 "$CONFIGS/rigid.yaml" -o c; expect_rc 0 || return 1
  cmp -s a/trajectory.csv c/trajectory.csv || fail "the last --set did not win"
}

case_set_modes() {
  local a b
  fx modes "$CONFIGS/aluminium.yaml"; expect_rc 0 || return 1
  json_flat out > a || return 1
  fx modes "$CONFIGS/aluminium.yaml" --set=link.youngs_modulus=730e9; expect_rc 0 || return 1
  json_flat out > b || return 1
  num_cmp "$(jget b 'locked[0].freq_hz')" '>' "$(jget a 'locked[0].freq_hz')" ||
    fail "a stiffer link did not raise the first locked frequency"
}

case_material_library() {
  # The library is built into flexpm (this case runs outside the source
  # tree); a --set material gives its values, a later --set overrides one,
  # and the printed config reproduces itself.
  local want
  want=$(awk '/^steel:/ { f = 1 } f && $1 == "density:" { print $2; exit }' "$CONFIGS/materials.yaml")
  [ -n "$want" ] || fail "configs/materials.yaml has no steel density" || return 1
  fx config "$CONFIGS/paper.yaml" --set link.material=steel --set link.youngs_modulus=190e9
  LAST_ARGS="config paper.yaml --set link.material=steel --set link.youngs_modulus=190e9"
  expect_rc 0 || return 1
  [ "$(cfg_get out link.density)" = "$want" ] ||
    fail "link.density = $(cfg_get out link.density), expected steel's $want" || return 1
  [ "$(cfg_get out link.youngs_modulus)" = 190000000000 ] ||
    fail "link.youngs_modulus = $(cfg_get out link.youngs_modulus), expected the --set 190e9" || return 1
  cp out resolved.yaml
  fx config resolved.yaml; LAST_ARGS="config resolved.yaml"
  expect_rc 0 || return 1
  cmp -s out resolved.yaml || fail "flexpm config of its own output differs: $(diff resolved.yaml out | head -5)"
}

# ---- 5. modes --------------------------------------------------------------

case_modes_aluminium() {
  fx modes "$CONFIGS/aluminium.yaml"; LAST_ARGS="modes aluminium.yaml"
  expect_rc 0 || return 1
  json_flat out > flat || return 1
  jhas flat locked closed_loop real_poles_per_s closed_loop_stable 'locked[0].freq_hz' \
    'locked[0].damping_ratio' 'closed_loop[0].freq_hz' || return 1
  [ "$(jget flat closed_loop_stable)" = true ] || fail "closed_loop_stable = $(jget flat closed_loop_stable), expected true" || return 1
  if grep -q 'WARNING' err; then fail "a warning for a stable loop: $(cat err)"; return 1; fi
  # Frequencies are sorted and positive.
  awk -F '\t' '$1 ~ /^locked\[[0-9]+\]\.freq_hz$/ { if ($2 <= 0 || $2 < prev) bad = 1; prev = $2 } END { exit bad }' flat ||
    fail "locked frequencies not positive and sorted"
}

case_modes_paper_unstable() {
  fx modes "$CONFIGS/paper.yaml"; LAST_ARGS="modes paper.yaml"
  expect_rc 0 || return 1
  json_flat out > flat || return 1
  jhas flat locked closed_loop real_poles_per_s closed_loop_stable || return 1
  [ "$(jget flat closed_loop_stable)" = false ] || fail "closed_loop_stable = $(jget flat closed_loop_stable), expected false (PZT, r = 3)" || return 1
  grep 'WARNING' err | grep -q 'UNSTABLE' || fail "no WARNING ... UNSTABLE line on stderr" || return 1
  awk -F '\t' '$1 ~ /^closed_loop\[[0-9]+\]\.damping_ratio$/ && $2 < 0 { n++ } END { exit !n }' flat ||
    fail "unstable, yet no closed-loop mode has a negative damping ratio"
}

case_modes_rigid() {
  fx modes "$CONFIGS/rigid.yaml"; LAST_ARGS="modes rigid.yaml"
  expect_rc 0 || return 1
  json_flat out > flat || return 1
  [ "$(jget flat locked)" = "[]" ] || fail "rigid links have locked modes: $(jget flat locked)" || return 1
  [ "$(jget flat closed_loop_stable)" = true ] || fail "rigid closed loop not stable"
}

# ---- 6. the bad-input catalogue --------------------------------------------

# bad_file FILE: run simulate (and modes) on FILE; the exit status and a
# substring of the message come from its first line "# expect: CODE TEXT".
bad_file() {
  local f=$1 exp code text
  exp=$(sed -n '1s/^# expect: //p' "$f")
  [ -n "$exp" ] || fail "$f: no '# expect: CODE TEXT' first line" || return 1
  code=${exp%% *} text=${exp#* }
  fx simulate "$f" -o case_out; LAST_ARGS="simulate $(basename "$f") -o case_out"
  expect_rc "$code" || return 1
  err_has "$(basename "$f")" "$text" || return 1
  [ "$(wc -l < err)" -le 3 ] || fail "a message of $(wc -l < err) lines" || return 1
  no_output case_out || return 1
  [ ! -s out ] || fail "stdout not empty: $(head -3 out)" || return 1
  fx modes "$f"; LAST_ARGS="modes $(basename "$f")"
  expect_rc "$code" || return 1
  err_has "$text" || return 1
  [ ! -s out ] || fail "modes printed on stdout: $(head -3 out)"
}

# ---- 6. bad input on the command line --------------------------------------

case_missing_config() {
  fx simulate "$PWD/does_not_exist.yaml" -o case_out; LAST_ARGS="simulate does_not_exist.yaml"
  expect_rc 2 && err_has does_not_exist.yaml 'No such file' && no_output case_out
}

case_unreadable_config() {
  [ "$(id -u)" != 0 ] || skip "running as root: chmod 000 does not stop root from reading"
  cp "$CONFIGS/rigid.yaml" locked.yaml && chmod 000 locked.yaml || return 1
  fx simulate locked.yaml -o case_out; LAST_ARGS="simulate locked.yaml (mode 000)"
  chmod 644 locked.yaml
  expect_rc 2 && err_has locked.yaml 'Permission denied' && no_output case_out
}

case_config_is_directory() {
  mkdir cfgdir
  fx simulate cfgdir -o case_out; LAST_ARGS="simulate cfgdir"
  expect_rc 2 && err_has cfgdir 'Is a directory' && no_output case_out
}

case_empty_config() {
  : > empty.yaml
  fx simulate empty.yaml -o case_out; LAST_ARGS="simulate empty.yaml"
  expect_rc 2 && err_has empty.yaml 'missing required value' && no_output case_out
}

case_unknown_option() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --bogus; LAST_ARGS="simulate CONFIG --bogus"
  expect_rc 2 && err_has "unknown option '--bogus'" 'usage: flexpm simulate' && no_output case_out || return 1
  fx modes "$CONFIGS/rigid.yaml" -o case_out; LAST_ARGS="modes CONFIG -o case_out"
  expect_rc 2 && err_has "unknown option '-o'" 'usage: flexpm modes' && no_output case_out
}

case_missing_config_arg() {
  fx simulate -o case_out; LAST_ARGS="simulate -o case_out"
  expect_rc 2 && err_has 'missing CONFIG' 'usage: flexpm simulate' && no_output case_out || return 1
  fx modes; LAST_ARGS=modes
  expect_rc 2 && err_has 'missing CONFIG' 'usage: flexpm modes'
}

case_extra_argument() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" "$CONFIGS/paper.yaml"; LAST_ARGS="simulate CONFIG CONFIG"
  expect_rc 2 && err_has 'unexpected argument' && no_output case_out
}

case_o_without_dir() {
  fx simulate "$CONFIGS/rigid.yaml" -o; LAST_ARGS="simulate CONFIG -o"
  expect_rc 2 && err_has '-o needs a directory'
}

case_set_without_value() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set; LAST_ARGS="simulate CONFIG --set"
  expect_rc 2 && err_has '--set needs' && no_output case_out
}

case_set_without_equals() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set control.kp; LAST_ARGS="--set control.kp"
  expect_rc 2 && err_has "--set 'control.kp'" 'expected section.key=value' && no_output case_out
}

case_set_without_dot() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set kp=1; LAST_ARGS="--set kp=1"
  expect_rc 2 && err_has "--set 'kp=1'" 'expected section.key=value' && no_output case_out
}

case_set_unknown_key() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set control.kq=1; LAST_ARGS="--set control.kq=1"
  expect_rc 2 && err_has "--set 'control.kq=1'" 'control.kq: unknown key' 'kp, kd' && no_output case_out
}

case_set_unknown_section() {
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set controls.kp=1; LAST_ARGS="--set controls.kp=1"
  expect_rc 2 && err_has "unknown section 'controls'" && no_output case_out
}

case_set_bad_value() {
  local v
  for v in abc 12abc 010 nan .inf 1e999 '"5"' -1 ''; do
    fx simulate -o case_out "$CONFIGS/rigid.yaml" --set "control.kp=$v"; LAST_ARGS="--set control.kp=$v"
    expect_rc 2 && err_has "--set 'control.kp=$v'" 'control.kp: expected a number >= 0 [N/m]' &&
      no_output case_out || return 1
  done
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set model.modes=9; LAST_ARGS="--set model.modes=9"
  expect_rc 2 && err_has 'model.modes: expected an integer from 0 to 8' && no_output case_out || return 1
  fx simulate -o case_out "$CONFIGS/rigid.yaml" --set 'control.kp=[1'; LAST_ARGS="--set control.kp=[1"
  expect_rc 2 && err_has 'YAML syntax error' && no_output case_out || return 1
  # A cross-key check broken by a --set names the --set.
  fx simulate -o case_out "$CONFIGS/paper.yaml" --set pzt.a2=0.3; LAST_ARGS="--set pzt.a2=0.3"
  expect_rc 2 && err_has "--set 'pzt.a2=0.3'" 'patch outside the link' && no_output case_out
}

case_unknown_command() {
  fx frobnicate "$CONFIGS/rigid.yaml"; LAST_ARGS=frobnicate
  expect_rc 2 && err_has "unknown command 'frobnicate'"
}

case_no_arguments() {
  fx; LAST_ARGS="(none)"
  expect_rc 2 || return 1
  grep -q 'usage: flexpm COMMAND' err || fail "no usage on stderr" || return 1
  [ ! -s out ] || fail "usage went to stdout"
}

# ---- 7. a desired path that cannot be followed: bad input (exit 2) ---------
# The whole path is checked before anything is integrated; the error names
# the keys to change with their values, and keeps the reason.

case_fail_home_unreachable() {
  fx simulate "$CONFIGS/rigid.yaml" --set trajectory.home_x=0.5 -o case_out; LAST_ARGS="home_x=0.5"
  expect_rc 2 && err_has 'chain 1' 'Eq. (7) has no real root' 't = 0 s' \
    'trajectory.home_x = 0.5 m' 'trajectory.home_y = 0 m' 'trajectory.home_phi_deg = 10' &&
    no_output case_out || return 1
  fx modes "$CONFIGS/rigid.yaml" --set trajectory.home_x=0.5; LAST_ARGS="modes home_x=0.5"
  expect_rc 2 && err_has 'no real root' 'trajectory.home_x = 0.5 m'
}

case_fail_target_unreachable() {
  fx simulate "$CONFIGS/rigid.yaml" --set trajectory.stroke=0.3 -o case_out; LAST_ARGS="stroke=0.3"
  expect_rc 2 && err_has 'no real root' 'trajectory.stroke = 0.3 m' 'trajectory.direction_deg = 0' &&
    err_matches 'chain [123]' && err_matches 't = [0-9.e-]+ s' && no_output case_out
}

case_fail_off_rail() {
  # A reachable move that needs a slider beyond its rail.
  fx simulate "$CONFIGS/rigid.yaml" --set trajectory.stroke=0.15 --set trajectory.direction_deg=90 -o case_out
  LAST_ARGS="stroke=0.15 direction_deg=90"
  expect_rc 2 && err_has 'chain 2' 'outside the rail stroke' 'manipulator.rail_stroke' \
    'trajectory.stroke = 0.15 m' 'trajectory.direction_deg = 90' &&
    err_matches 't = [0-9.e-]+ s' && no_output case_out
}

# ---- 7b. run failures (exit 1) ----------------------------------------------

case_fail_integrator() {
  fx simulate "$CONFIGS/rigid.yaml" --set simulation.max_steps=5 -o case_out; LAST_ARGS="max_steps=5"
  expect_rc 1 && err_matches 'at t = [0-9][0-9.e+-]* s' && no_output case_out
}

case_fail_integrator_message() {
  # The message should tell the user which setting ran out, in the
  # command's own words, without the solver library's raw dump.
  fx simulate "$CONFIGS/rigid.yaml" --set simulation.max_steps=5 -o case_out; LAST_ARGS="max_steps=5"
  expect_rc 1 || return 1
  err_has 'max_steps' || return 1
  if grep -q 'CVODES ERROR' err; then fail "the library's own error text is on stderr"; return 1; fi
}

case_fail_unsaturated_pzt() {
  fx simulate "$CONFIGS/paper.yaml" --set pzt.saturate=false --set simulation.horizon=0.03 -o case_out
  LAST_ARGS="paper.yaml pzt.saturate=false"
  expect_rc 1 && err_matches 'chain [123]' && err_matches 't = [0-9][0-9.e+-]* s' && no_output case_out
}

case_fail_outdir_under_file() {
  : > file.txt
  fx simulate "$CONFIGS/rigid.yaml" -o "$PWD/file.txt/sub"; LAST_ARGS="-o file.txt/sub"
  expect_rc 1 && err_has "file.txt/sub" && [ ! -s file.txt ] || return 1
  fx simulate "$CONFIGS/rigid.yaml" -o file.txt; LAST_ARGS="-o file.txt"
  expect_rc 1 && err_has 'file.txt' 'not a directory' && [ ! -s file.txt ]
}

case_fail_outdir_proc() {
  fx simulate "$CONFIGS/rigid.yaml" -o /proc/flexpm_test; LAST_ARGS="-o /proc/flexpm_test"
  expect_rc 1 && err_has /proc/flexpm_test && [ ! -e /proc/flexpm_test ]
}

case_fail_summary_blocked() {
  # summary.json cannot be written (a non-empty directory of that name).
  mkdir -p o/summary.json/keep
  fx simulate "$CONFIGS/rigid.yaml" -o o; LAST_ARGS="-o o (o/summary.json is a directory)"
  expect_rc 1 && err_has 'o/summary.json' && no_tmp_files o
}

case_fail_summary_blocked_no_partial() {
  # ... and then nothing else is left either ("Files are written only
  # when the run succeeds").
  mkdir -p o/summary.json/keep
  fx simulate "$CONFIGS/rigid.yaml" -o o; LAST_ARGS="-o o (o/summary.json is a directory)"
  expect_rc 1 || return 1
  [ ! -e o/trajectory.csv ] || fail "a failed run (exit 1) left o/trajectory.csv behind"
}

case_huge_sample_count() {
  # horizon / output_dt = 1e11 samples cannot be stored: bad input (2),
  # said at once, not an out-of-memory after minutes.  Memory and time
  # are capped here so that the case cannot take the machine down.  A
  # sanitizer build (.ci/hardening) reserves terabytes of address space for
  # its shadow memory and cannot start under ulimit -v; it gets the same
  # 1 GB cap from ASan instead: a larger allocation is an ASan error, and
  # more than 1 GB resident kills it.
  local cap='ulimit -v 1000000 2>/dev/null'
  if ! ( (ulimit -v 1000000 2>/dev/null; exec "$FLEXPM" --version); exit $? ) >/dev/null 2>&1; then
    cap='export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}max_allocation_size_mb=1000:hard_rss_limit_mb=1000"'
  fi
  ( eval "$cap"; exec timeout 30 "$FLEXPM" simulate "$CONFIGS/rigid.yaml" \
      --set simulation.output_dt=1e-12 -o case_out >out 2>err )
  RC=$?; LAST_ARGS="output_dt=1e-12"
  no_output case_out || return 1
  [ "$RC" = 1 ] || [ "$RC" = 2 ] || fail "exit status $RC (killed or crashed)" || return 1
  expect_rc 2 && err_has output_dt
}

case_empty_outdir_name() {
  fx simulate "$CONFIGS/rigid.yaml" -o ''; LAST_ARGS="-o ''"
  expect_rc 2 && err_has 'output directory'
}

# ---- 9. sensitivities (simulate --sens) and gradcheck ----------------------

# Every metric of summary.json, in the order of fpm_metric_id.
METRICS="settling_time residual_rms settling_surrogate peak_voltage peak_force peak_stress
  peak_deflection moving_mass eq34_margin_1 eq34_margin_2 eq34_margin_3 eq34_margin_4
  eq34_margin_5 eq34_margin_6 eq34_margin_7 eq34_margin_8"
# The metrics that depend on the trajectory (withheld when the loop is unstable).
TRAJ_METRICS="settling_time residual_rms settling_surrogate peak_voltage peak_force peak_stress
  peak_deflection"
# The stable PZT configuration (r = 2) every sensitivity case uses.
PAPER2="$CONFIGS/paper.yaml --set model.modes=2"
# Tight tolerances for the runs that are differenced.
TIGHT="--set simulation.rtol=1e-12 --set simulation.atol=1e-16"
JSON_NUM='^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?$'

# is_num VALUE: VALUE is a JSON number (cJSON writes no inf or nan: those are null).
is_num() { [[ $1 =~ $JSON_NUM ]]; }

# rel_close A B TOL: |A - B| <= TOL max(|A|, |B|) (A = B = 0 passes).
rel_close() {
  is_num "$1" && is_num "$2" || { diag "not numbers: '$1', '$2'"; return 1; }
  awk -v a="$1" -v b="$2" -v tol="$3" 'function abs(x) { return x < 0 ? -x : x }
    BEGIN { m = abs(a) > abs(b) ? abs(a) : abs(b); exit !(abs(a - b) <= tol * m) }'
}

# cfg_get RESOLVED SECTION.KEY: a value of the YAML printed by `flexpm config`.
cfg_get() {
  awk -v want="$2" '/^[A-Za-z_]+:/ { sec = $1; sub(/:$/, "", sec); next }
    /^  [A-Za-z_0-9]+:/ { k = $1; sub(/:$/, "", k); if (sec "." k == want) { print $2; exit } }' "$1"
}

# check_gradients FLAT NULLS NOTE PARAM...: "metrics" has every metric with
# a numeric value, and "gradients" every metric with exactly the PARAMs.
# The gradients of the metrics in NULLS are null with the reason in
# "gradient_notes" (containing NOTE, when not empty; an empty NOTE also lets
# their value be null); every other gradient is a number.
check_gradients() {
  local f=$1 nulls=$2 note=$3 msg
  shift 3
  msg=$(awk -F '\t' -v metrics="$METRICS" -v nulls="$nulls" -v note="$note" -v params="$*" -v re="$JSON_NUM" '
    { v[$1] = $2; key[NR] = $1 }
    END {
      nm = split(metrics, M, " "); np = split(params, P, " "); split(nulls, N, " ")
      for (i in N) isnull[N[i]] = 1
      for (k = 1; k <= NR; k++) if (key[k] == "gradient_notes" || index(key[k], "gradient_notes.") == 1) notes = 1
      if (!notes) { print "no gradient_notes"; exit 1 }
      for (i = 1; i <= nm; i++) {
        m = M[i]; val = v["metrics." m ".value"]
        if (!(val ~ re) && !(val == "null" && isnull[m] && note == "")) {
          printf "metrics.%s.value is \"%s\"\n", m, val; exit 1 }
        n = 0
        for (k = 1; k <= NR; k++) if (index(key[k], "gradients." m ".") == 1) n++
        if (n != np) { printf "gradients.%s has %d entries, expected %d (%s)\n", m, n, np, params; exit 1 }
        for (j = 1; j <= np; j++) {
          g = "gradients." m "." P[j]
          if (!(g in v)) { printf "no %s\n", g; exit 1 }
          if (isnull[m]) {
            if (v[g] != "null") { printf "%s = %s, expected null\n", g, v[g]; exit 1 }
            r = v["gradient_notes." m]
            if (r == "") { printf "%s is null, and gradient_notes.%s gives no reason\n", g, m; exit 1 }
            if (note != "" && index(r, note) == 0) { printf "gradient_notes.%s = %s does not say %s\n", m, r, note; exit 1 }
          } else if (!(v[g] ~ re)) { printf "%s = \"%s\", expected a number\n", g, v[g]; exit 1 }
        }
      }
    }' "$f") || fail "$f: $msg"
}

case_sens_summary() {
  local m
  fx simulate $PAPER2 --sens control.kp,link.thickness -o s
  LAST_ARGS="simulate paper.yaml modes=2 --sens control.kp,link.thickness -o s"
  expect_rc 0 || return 1
  grep -q 'results in *s/' out || fail "no summary on stdout: $(head -3 out)" || return 1
  [ "$(ls -A s | sort | tr '\n' ' ')" = "summary.json trajectory.csv " ] ||
    fail "without --sens-trajectory s/ should hold summary.json and trajectory.csv only: $(ls -A s)" || return 1
  json_flat s/summary.json > f || return 1
  # The stable loop: every metric is defined and every gradient a number.
  check_gradients f "" "" control.kp link.thickness || return 1
  # The metrics agree with the summary fields of the same run; a KS
  # aggregate is an upper bound of the exact maximum.
  [ "$(jget f metrics.settling_time.value)" = "$(jget f settling_time_s)" ] ||
    fail "metrics.settling_time.value $(jget f metrics.settling_time.value) != settling_time_s $(jget f settling_time_s)" || return 1
  [ "$(jget f metrics.residual_rms.value)" = "$(jget f residual_rms_m)" ] ||
    fail "metrics.residual_rms.value != residual_rms_m" || return 1
  [ "$(jget f metrics.peak_voltage.exact_max)" = "$(jget f max_abs_V_V)" ] &&
    [ "$(jget f metrics.peak_force.exact_max)" = "$(jget f max_abs_F_N)" ] &&
    [ "$(jget f metrics.peak_deflection.exact_max)" = "$(jget f max_abs_w_m)" ] ||
    fail "the exact_max of the peaks differ from max_abs_V_V, max_abs_F_N, max_abs_w_m" || return 1
  for m in peak_voltage peak_force peak_stress peak_deflection; do
    num_cmp "$(jget f "metrics.$m.value")" '>=' "$(jget f "metrics.$m.exact_max")" ||
      fail "KS aggregate $m = $(jget f "metrics.$m.value") below its exact_max $(jget f "metrics.$m.exact_max")" || return 1
  done
  # Rigid links, no PZT: stress and voltage are zero by construction (value
  # 0, gradient 0, a note says why); every metric is defined.
  fx simulate "$CONFIGS/rigid.yaml" --quiet --sens control.kp,pzt.a1 -o r; LAST_ARGS="simulate rigid.yaml --sens control.kp,pzt.a1"
  expect_rc 0 || return 1
  json_flat r/summary.json > rf || return 1
  check_gradients rf "" "" control.kp pzt.a1 || return 1
  [ "$(jget rf metrics.peak_stress.value)" = 0 ] && [ "$(jget rf gradients.peak_stress.control.kp)" = 0 ] ||
    fail "rigid peak_stress is not exactly 0 with a zero gradient" || return 1
  [ ! -e r/sensitivity.csv ] || fail "sensitivity.csv written without --sens-trajectory"
}

case_sens_trajectory() {
  local msg
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.03 --set simulation.output_dt=3e-4 \
    --sens control.kp,link.thickness --sens-trajectory -o s
  LAST_ARGS="simulate paper.yaml modes=2 --sens control.kp,link.thickness --sens-trajectory"
  expect_rc 0 || return 1
  [ -f s/sensitivity.csv ] || fail "no s/sensitivity.csv: $(ls -A s)" || return 1
  check_csv s/trajectory.csv 0.03 3e-4 || return 1
  [ "$(head -n 1 s/sensitivity.csv)" = 't,dxp_d(control.kp),dyp_d(control.kp),dphi_d(control.kp),dxp_d(link.thickness),dyp_d(link.thickness),dphi_d(link.thickness)' ] ||
    fail "sensitivity.csv header: $(head -n 1 s/sensitivity.csv)" || return 1
  [ "$(wc -l < s/sensitivity.csv)" = "$(wc -l < s/trajectory.csv)" ] ||
    fail "sensitivity.csv has $(wc -l < s/sensitivity.csv) lines, trajectory.csv $(wc -l < s/trajectory.csv)" || return 1
  cut -d, -f1 s/trajectory.csv > t1 && cut -d, -f1 s/sensitivity.csv > t2 || return 1
  cmp -s t1 t2 || fail "the t columns differ: $(diff t1 t2 | head -4 | tr '\n' ' ')" || return 1
  msg=$(awk -F, -v re="$JSON_NUM" 'function abs(x) { return x < 0 ? -x : x }
    NR == 1 { next }
    NF != 7 { printf "row %d has %d fields, expected 7\n", NR, NF; bad = 1; exit }
    { for (i = 1; i <= NF; i++) if ($i !~ re) { printf "row %d column %d is not a number: %s\n", NR, i, $i; bad = 1; exit } }
    NR == 2 { for (i = 1; i <= NF; i++) if ($i + 0 != 0) { printf "first row is not all zeros: %s\n", $0; bad = 1; exit } }
    NR > 2 { for (i = 2; i <= NF; i++) if (abs($i) > mx[i]) mx[i] = abs($i) }
    END { if (bad) exit 1
      for (i = 2; i <= 7; i++) if (!(mx[i] > 0)) { printf "column %d is zero throughout\n", i; exit 1 } }' s/sensitivity.csv) ||
    fail "s/sensitivity.csv: $msg"
}

case_sens_vs_differences() {
  # The gradients of summary.json and the columns of sensitivity.csv against
  # central differences of plain runs (h = 10 N/m in control.kp; the
  # moving mass is linear in link.thickness, so its difference is exact).
  local msg g fd e
  fx simulate $PAPER2 $TIGHT --quiet --sens control.kp,link.thickness --sens-trajectory -o s
  LAST_ARGS="simulate paper.yaml modes=2 rtol=1e-12 --sens control.kp,link.thickness --sens-trajectory"
  expect_rc 0 || return 1
  fx simulate $PAPER2 $TIGHT --quiet --set control.kp=10010 -o kp_p; expect_rc 0 || return 1
  fx simulate $PAPER2 $TIGHT --quiet --set control.kp=9990 -o kp_m; expect_rc 0 || return 1
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.01 --set link.thickness=0.0015015 -o h_p; expect_rc 0 || return 1
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.01 --set link.thickness=0.0014985 -o h_m; expect_rc 0 || return 1
  fx config $PAPER2; expect_rc 0 || return 1
  cp out resolved
  for d in s kp_p kp_m h_p h_m; do json_flat $d/summary.json > $d.flat || return 1; done
  # d(moving mass)/d(thickness) = 3 rho b l exactly.
  e=$(awk -v r="$(cfg_get resolved link.density)" -v b="$(cfg_get resolved link.width)" \
        -v l="$(cfg_get resolved manipulator.link_length)" 'BEGIN { printf "%.17g", 3 * r * b * l }')
  g=$(jget s.flat gradients.moving_mass.link.thickness)
  rel_close "$g" "$e" 1e-9 || fail "d moving_mass/d link.thickness = $g, expected 3 density width link_length = $e" || return 1
  fd=$(awk -v a="$(jget h_p.flat metrics.moving_mass.value)" -v b="$(jget h_m.flat metrics.moving_mass.value)" \
         'BEGIN { printf "%.17g", (a - b) / 3e-6 }')
  rel_close "$g" "$fd" 1e-7 || fail "d moving_mass/d link.thickness = $g, central difference $fd" || return 1
  [ "$(jget s.flat gradients.moving_mass.control.kp)" = 0 ] ||
    fail "d moving_mass/d control.kp = $(jget s.flat gradients.moving_mass.control.kp), expected 0" || return 1
  # d(residual RMS)/d kp.
  g=$(jget s.flat gradients.residual_rms.control.kp)
  fd=$(awk -v a="$(jget kp_p.flat metrics.residual_rms.value)" -v b="$(jget kp_m.flat metrics.residual_rms.value)" \
         'BEGIN { printf "%.17g", (a - b) / 20 }')
  rel_close "$g" "$fd" 1e-3 || fail "d residual_rms/d control.kp = $g, central difference $fd (h = 10 N/m)" || return 1
  # d(settling time)/d kp (smooth here: the same band crossing at kp +- h).
  g=$(jget s.flat gradients.settling_time.control.kp)
  fd=$(awk -v a="$(jget kp_p.flat metrics.settling_time.value)" -v b="$(jget kp_m.flat metrics.settling_time.value)" \
         'BEGIN { printf "%.17g", (a - b) / 20 }')
  rel_close "$g" "$fd" 1e-3 || fail "d settling_time/d control.kp = $g, central difference $fd (h = 10 N/m)" || return 1
  # d(xp, yp, phi)/d kp per sample.
  msg=$(awk -F, 'function abs(x) { return x < 0 ? -x : x }
    FNR == 1 { file++; if (file == 3) for (i = 1; i <= NF; i++) col[$i] = i; next }
    file == 1 { p[FNR, 1] = $2; p[FNR, 2] = $3; p[FNR, 3] = $4; next }
    file == 2 { m[FNR, 1] = $2; m[FNR, 2] = $3; m[FNR, 3] = $4; next }
    { for (c = 1; c <= 3; c++) {
        a = $(col["d" (c == 1 ? "xp" : c == 2 ? "yp" : "phi") "_d(control.kp)"])
        e = abs(a - (p[FNR, c] - m[FNR, c]) / 20); if (e > err[c]) { err[c] = e; at[c] = $1 }
        if (abs(a) > mx[c]) mx[c] = abs(a) } }
    END { for (c = 1; c <= 3; c++)
      if (!(err[c] <= 1e-3 * mx[c])) { printf "column %d: |sensitivity - central difference| = %g at t = %s, the largest sensitivity %g\n", c, err[c], at[c], mx[c]; exit 1 } }' \
    kp_p/trajectory.csv kp_m/trajectory.csv s/sensitivity.csv) || fail "sensitivity.csv vs differences of trajectory.csv: $msg"
}

case_sens_unstable() {
  fx simulate "$CONFIGS/paper.yaml" --quiet --sens pzt.kf --set simulation.horizon=0.02 -o u
  LAST_ARGS="simulate paper.yaml (r = 3, unstable) --sens pzt.kf horizon=0.02"
  expect_rc 0 || return 1
  json_flat u/summary.json > f || return 1
  # The trajectory metrics keep their values, their gradients are null
  # ("unstable"); moving_mass and the Eq. (34) margins keep their gradients.
  check_gradients f "$TRAJ_METRICS" unstable pzt.kf
}

GC_ARGS="--params control.kp,pzt.a1 --metrics residual_rms,moving_mass,eq34_margin_1"

# gc_rows: the rows of the gradcheck table in ./out for the 3 metrics x 2
# parameters of GC_ARGS, as "metric parameter analytic status".
gc_rows() {
  awk '($1 == "residual_rms" || $1 == "moving_mass" || $1 == "eq34_margin_1") &&
       ($2 == "control.kp" || $2 == "pzt.a1") { print $1, $2, $3, $8 }' out
}

case_gradcheck_table() {
  local rows
  fx gradcheck $PAPER2 $GC_ARGS; LAST_ARGS="gradcheck paper.yaml modes=2 $GC_ARGS"
  expect_rc 0 || return 1
  rows=$(gc_rows)
  [ "$(printf '%s\n' "$rows" | awk '{ print $1, $2 }' | sort -u | wc -l)" = 6 ] ||
    fail "the table lacks some of the 6 metric x parameter rows: $(cat out)" || return 1
  [ "$(printf '%s\n' "$rows" | awk '$4 == "ok"' | wc -l)" = 6 ] ||
    fail "not every row is ok: $(cat out)" || return 1
  [ "$(awk 'NF' out | wc -l)" = 8 ] || fail "expected a header, 6 rows and a summary line: $(cat out)" || return 1
  tail -n 1 out | grep -qE '^0 of 6 checked entries exceed' ||
    fail "last line: $(tail -n 1 out)" || return 1
  # The analytic d moving_mass/d a1 is -3 rho_p b_p t_p.
  printf '%s\n' "$rows" | awk '$1 == "moving_mass" && $2 == "pzt.a1" { print $3 }' > g
  fx config $PAPER2
  rel_close "$(cat g)" "$(awk -v r="$(cfg_get out pzt.density)" -v b="$(cfg_get out pzt.width)" \
      -v t="$(cfg_get out pzt.thickness)" 'BEGIN { printf "%.17g", -3 * r * b * t }')" 1e-7 ||
    fail "d moving_mass/d pzt.a1 = $(cat g), expected -3 pzt.density pzt.width pzt.thickness"
}

case_gradcheck_json() {
  local msg
  fx gradcheck $PAPER2 $GC_ARGS --json; LAST_ARGS="gradcheck paper.yaml modes=2 $GC_ARGS --json"
  expect_rc 0 || return 1
  json_flat out > f || return 1
  [ "$(jget f failures)" = 0 ] || fail "failures = $(jget f failures)" || return 1
  # 6 entries, one per metric x parameter pair, each passing: numbers,
  # rel_error <= tolerance, abs_error = |analytic - fd|.
  msg=$(awk -F '\t' -v re="$JSON_NUM" 'function abs(x) { return x < 0 ? -x : x }
    { v[$1] = $2 }
    $1 ~ /^entries\[[0-9]+\]\.metric$/ { n++ }
    END {
      if (n != 6) { printf "%d entries, expected 6\n", n; exit 1 }
      for (k = 0; k < 6; k++) {
        e = "entries[" k "]."
        split("analytic fd abs_error rel_error", F, " ")
        for (i = 1; i <= 4; i++)
          if (!(v[e F[i]] ~ re)) { printf "%s%s = \"%s\", not a number\n", e, F[i], v[e F[i]]; exit 1 }
        pair = v[e "metric"] " " v[e "parameter"]
        if (!(v[e "metric"] ~ /^"(residual_rms|moving_mass|eq34_margin_1)"$/) ||
            !(v[e "parameter"] ~ /^"(control\.kp|pzt\.a1)"$/) || (pair in seen)) {
          printf "%s is (%s), not a new one of the 6 pairs\n", e, pair; exit 1 }
        seen[pair] = 1
        if (v[e "pass"] != "true" || v[e "checked"] != "true") { printf "%s(%s) checked %s, pass %s\n", e, pair, v[e "checked"], v[e "pass"]; exit 1 }
        if (!(v[e "rel_error"] + 0 <= v["tolerance"] + 0)) { printf "%s passes with rel_error %s > tolerance %s\n", e, v[e "rel_error"], v["tolerance"]; exit 1 }
        d = abs(v[e "analytic"] - v[e "fd"])
        if (abs(v[e "abs_error"] - d) > 1e-6 * d) { printf "%sabs_error %s is not |analytic - fd| = %.17g\n", e, v[e "abs_error"], d; exit 1 }
      }
    }' f) || fail "gradcheck --json: $msg"
}

case_gradcheck_tol_fail() {
  fx gradcheck $PAPER2 $GC_ARGS --tol 1e-30; LAST_ARGS="gradcheck paper.yaml modes=2 $GC_ARGS --tol 1e-30"
  expect_rc 1 || return 1
  gc_rows | grep -q ' FAIL$' || fail "exit 1, but no row says FAIL: $(cat out)" || return 1
  tail -n 1 out | grep -qE '^[1-6] of 6 checked entries exceed the tolerance 1e-30' ||
    fail "last line: $(tail -n 1 out)"
}

case_gradcheck_summary_counts_checked() {
  # A metric that is not differentiable is "not checked"; the summary line
  # must not count it among the checked entries.  Rigid links, 20 ms: the
  # move has not settled (settling_time not checked); the stress is zero by
  # construction and moving_mass analytic (both checked).
  fx gradcheck "$CONFIGS/rigid.yaml" --set simulation.horizon=0.02 --params control.kp \
    --metrics settling_time,peak_stress,moving_mass
  LAST_ARGS="gradcheck rigid.yaml horizon=0.02 --params control.kp --metrics settling_time,peak_stress,moving_mass"
  expect_rc 0 || return 1
  [ "$(grep -c 'not checked' out)" = 2 ] || fail "expected 2 'not checked' (1 row, 1 summary): $(cat out)" || return 1
  tail -n 1 out | grep -qE '^0 of 2 checked entries exceed .*\(1 not checked\)' ||
    fail "1 of 3 entries is not checked, yet the summary says: $(tail -n 1 out)"
}

case_gradcheck_json_undefined_value() {
  # A metric without a value (never settled) is null in summary.json; the
  # gradcheck JSON should not report it as 0 s.
  fx gradcheck "$CONFIGS/rigid.yaml" --set simulation.horizon=0.02 --params control.kp \
    --metrics settling_time --json
  LAST_ARGS="gradcheck rigid.yaml horizon=0.02 --params control.kp --metrics settling_time --json"
  expect_rc 0 || return 1
  json_flat out > f || return 1
  [ "$(jget f 'entries[0].checked')" = false ] || fail "settling_time checked although never settled" || return 1
  [ "$(jget f 'entries[0].value')" = null ] ||
    fail "never settled, yet entries[0].value = $(jget f 'entries[0].value') (summary.json has null)"
}

# bad_cli TEXT ARGS...: flexpm ARGS exits 2, stderr names TEXT in at most 3
# lines, stdout is empty and no case_out/ is created.
bad_cli() {
  local text=$1
  shift
  fx "$@"; LAST_ARGS="$*"
  expect_rc 2 || return 1
  err_has "$text" || return 1
  [ "$(wc -l < err)" -le 3 ] || fail "flexpm $*: a message of $(wc -l < err) lines" || return 1
  [ ! -s out ] || fail "flexpm $*: stdout not empty: $(head -3 out)" || return 1
  [ ! -e case_out ] || fail "flexpm $*: created case_out" || return 1
}

case_sens_bad_input() {
  local R=$CONFIGS/rigid.yaml
  bad_cli "'nosuch.param'" simulate "$R" --sens nosuch.param -o case_out || return 1
  bad_cli 'empty design parameter list' simulate "$R" --sens '' -o case_out || return 1
  bad_cli "'control.kp' is listed twice" simulate "$R" --sens control.kp,control.kp -o case_out || return 1
  bad_cli "'control.kp,,link.width'" simulate "$R" --sens control.kp,,link.width -o case_out || return 1
  bad_cli "',control.kp'" simulate "$R" --sens ,control.kp -o case_out || return 1
  bad_cli '--sens-trajectory needs --sens' simulate "$R" --sens-trajectory -o case_out || return 1
  bad_cli '--sens needs a value' simulate "$R" -o case_out --sens || return 1
}

case_gradcheck_bad_input() {
  local R=$CONFIGS/rigid.yaml
  bad_cli '--params is required' gradcheck "$R" || return 1
  bad_cli '--params needs a value' gradcheck "$R" --params || return 1
  bad_cli "unknown parameter 'nosuch'" gradcheck "$R" --params nosuch || return 1
  bad_cli "'control.kp' is listed twice" gradcheck "$R" --params control.kp,control.kp || return 1
  bad_cli "unknown metric 'nosuch'" gradcheck "$R" --params control.kp --metrics nosuch || return 1
  bad_cli "metric 'moving_mass' is listed twice" gradcheck "$R" --params control.kp --metrics moving_mass,moving_mass || return 1
  bad_cli "--step expects a number > 0 and <= 0.1, got '-1'" gradcheck "$R" --params control.kp --step -1 || return 1
  bad_cli "--step expects a number > 0 and <= 0.1, got '0'" gradcheck "$R" --params control.kp --step 0 || return 1
  bad_cli "--tol expects a number > 0 and <= 1, got 'abc'" gradcheck "$R" --params control.kp --tol abc || return 1
  bad_cli "--tol expects a number > 0 and <= 1, got 'nan'" gradcheck "$R" --params control.kp --tol nan || return 1
  bad_cli "--atol expects a number > 0 and <= 1, got '-1'" gradcheck "$R" --params control.kp --atol -1 || return 1
  bad_cli "unknown option '-o'" gradcheck "$R" --params control.kp -o case_out || return 1
  bad_cli 'missing CONFIG' gradcheck --params control.kp || return 1
}

case_gradcheck_bad_order() {
  # --order 3 must say what is wrong (it exits 2 without a word).
  local v
  for v in 3 2.5; do
    bad_cli '--order' gradcheck "$CONFIGS/rigid.yaml" --params control.kp --order "$v" || return 1
  done
}

case_gradcheck_bad_numbers() {
  # Values the simulation cannot use are bad input (2), said at once: an
  # infinite step, a tolerance outside the range simulation.rtol accepts.
  bad_cli '--step' gradcheck "$CONFIGS/rigid.yaml" --params control.kp --metrics moving_mass --step inf || return 1
  bad_cli '--rtol' gradcheck "$CONFIGS/rigid.yaml" --params control.kp --metrics moving_mass --rtol 0.5
}

case_sens_trailing_comma() {
  # 'control.kp,' is as malformed as ',control.kp' (rejected): it is accepted.
  bad_cli "'control.kp,'" simulate "$CONFIGS/rigid.yaml" --sens control.kp, -o case_out
}

case_sens_help_wins() {
  # "--help anywhere among the options wins, and runs nothing" (as with a
  # bad --set): also with a bad --sens list.
  local a
  for a in "--sens nosuch" "--sens-trajectory"; do
    fx simulate "$CONFIGS/rigid.yaml" $a --help; LAST_ARGS="simulate CONFIG $a --help"
    expect_rc 0 || return 1
    grep -q '^usage: flexpm simulate' out || fail "$a --help: no usage on stdout" || return 1
  done
}

case_sens_determinism() {
  local f1 f2 k
  for k in 1 2; do
    fx simulate $PAPER2 --quiet --set simulation.horizon=0.03 --sens control.kp,link.thickness,pzt.a1 \
      --sens-trajectory -o "run$k"
    LAST_ARGS="simulate paper.yaml modes=2 --sens control.kp,link.thickness,pzt.a1 --sens-trajectory"
    expect_rc 0 || return 1
  done
  for k in summary.json sensitivity.csv trajectory.csv; do
    cmp -s "run1/$k" "run2/$k" || fail "$k differs between two identical runs" || return 1
  done
  # The order of the parameters changes the order of the columns only.
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.03 --sens link.thickness,pzt.a1,control.kp \
    --sens-trajectory -o rev
  expect_rc 0 || return 1
  [ "$(head -n 1 rev/sensitivity.csv | cut -d, -f2)" = 'dxp_d(link.thickness)' ] ||
    fail "reordered --sens: header $(head -n 1 rev/sensitivity.csv)" || return 1
  json_flat run1/summary.json > f1 && json_flat rev/summary.json > f2 || return 1
  for k in residual_rms.control.kp residual_rms.link.thickness peak_force.pzt.a1 moving_mass.pzt.a1; do
    rel_close "$(jget f1 "gradients.$k")" "$(jget f2 "gradients.$k")" 1e-9 ||
      fail "gradients.$k is $(jget f1 "gradients.$k"), $(jget f2 "gradients.$k") with the parameters reordered" || return 1
  done
}

case_sens_run_failure() {
  # A failed run with sensitivities writes nothing: the integrator gives up,
  # or summary.json cannot be written (no sensitivity.csv left either).
  fx simulate $PAPER2 --sens control.kp --sens-trajectory --set simulation.max_steps=5 -o case_out
  LAST_ARGS="--sens control.kp --sens-trajectory max_steps=5"
  expect_rc 1 && err_has max_steps && no_output case_out || return 1
  mkdir -p o/summary.json/keep
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.03 --sens control.kp --sens-trajectory -o o
  LAST_ARGS="--sens-trajectory -o o (o/summary.json is a directory)"
  expect_rc 1 && err_has 'o/summary.json' && no_tmp_files o || return 1
  [ ! -e o/sensitivity.csv ] && [ ! -e o/trajectory.csv ] ||
    fail "a failed run left $(ls -A o | tr '\n' ' ')"
}

case_sens_stale_file() {
  # A run replaces the results of the one before in the same directory
  # completely: a plain run after a --sens-trajectory run must not leave
  # the old sensitivity.csv (of another trajectory) beside the new files.
  fx simulate $PAPER2 --quiet --set simulation.horizon=0.03 --sens control.kp --sens-trajectory -o x
  expect_rc 0 || return 1
  fx simulate $PAPER2 --quiet -o x; LAST_ARGS="simulate paper.yaml modes=2 -o x (after --sens-trajectory -o x)"
  expect_rc 0 || return 1
  [ ! -e x/sensitivity.csv ] ||
    fail "x/sensitivity.csv of the earlier run is left: $(wc -l < x/sensitivity.csv) lines, x/trajectory.csv $(wc -l < x/trajectory.csv)"
}

case_help_gradcheck() {
  fx --help; LAST_ARGS=--help
  expect_rc 0 || return 1
  grep -q 'gradcheck CONFIG' out || fail "flexpm --help does not list gradcheck" || return 1
  fx gradcheck --help; LAST_ARGS="gradcheck --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm gradcheck CONFIG --params' out || fail "no usage line on stdout" || return 1
  grep -q -- '--metrics' out && grep -q -- '--tol' out && grep -q -- '--json' out &&
    grep -q 'control.kp' out && grep -q 'eq34_margin_1' out ||
    fail "the help does not describe --metrics, --tol, --json, the parameters and metrics" || return 1
  [ ! -s err ] || fail "stderr not empty" || return 1
  fx simulate --help; LAST_ARGS="simulate --help"
  grep -q -- '--sens p1,p2' out && grep -q -- '--sens-trajectory' out ||
    fail "simulate --help does not describe --sens and --sens-trajectory"
}

# ---- optimize --------------------------------------------------------------

STUDY_GAINS=$CONFIGS/study_gains.yaml

case_optimize_help() {
  fx optimize --help; LAST_ARGS="optimize --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm optimize STUDY' out && grep -q -- '--resume DIR' out &&
    grep -q 'study.db' out && grep -q 'optimum.json' out && grep -q 'design.yaml' out ||
    fail "optimize --help does not describe STUDY, --resume and the outputs" || return 1
  fx --help; LAST_ARGS=--help
  grep -q 'optimize STUDY' out || fail "flexpm --help does not list optimize"
}

case_optimize_bad_args() {
  fx optimize; LAST_ARGS=optimize
  expect_rc 2 && err_has "missing STUDY argument" || return 1
  fx optimize nonexistent.yaml -o o; LAST_ARGS="optimize nonexistent.yaml"
  expect_rc 2 && err_has "nonexistent.yaml" && no_output o || return 1
  mkdir empty
  fx optimize --resume empty; LAST_ARGS="optimize --resume empty"
  expect_rc 2 && err_has "empty/study.db" || return 1
  fx optimize "$STUDY_GAINS" --set optimizer.algorithm=FOO -o o; LAST_ARGS="--set optimizer.algorithm=FOO"
  expect_rc 2 && err_has "optimizer.algorithm" "FOO" "LD_SLSQP" && no_output o || return 1
  fx optimize "$STUDY_GAINS" --set control.kp=abc -o o; LAST_ARGS="--set control.kp=abc"
  expect_rc 2 && err_has "control.kp" "abc" && no_output o || return 1
  fx optimize "$CONFIGS/paper.yaml" -o o; LAST_ARGS="optimize paper.yaml"
  expect_rc 2 && err_has "paper.yaml" "study" && no_output o
}

# The gains study end to end: a feasible optimum whose design.yaml, simulated
# again, gives the settling time optimum.json reports; a second -o into the
# same directory is refused; --resume of the finished study computes nothing.
case_optimize_end_to_end() {
  fx optimize "$STUDY_GAINS" -o g --quiet; LAST_ARGS="optimize study_gains.yaml"
  expect_rc 0 || return 1
  [ ! -s err ] && [ ! -s out ] || fail "--quiet but output on stdout or stderr" || return 1
  [ -s g/study.db ] && [ -s g/design.yaml ] && [ -s g/optimum.json ] ||
    fail "missing study.db, design.yaml or optimum.json" || return 1
  no_tmp_files g || return 1
  json_flat g/optimum.json >opt.tsv || fail "optimum.json is not JSON" || return 1
  [ "$(jget opt.tsv status.feasible)" = true ] || fail "status.feasible is not true" || return 1
  local ts n
  ts=$(jget opt.tsv metrics.optimum.settling_time)
  n=$(jget opt.tsv status.evaluations)
  num_cmp "$ts" '>' 0 || fail "no optimum settling time" || return 1
  fx simulate g/design.yaml -o sim --quiet; LAST_ARGS="simulate g/design.yaml"
  expect_rc 0 || return 1
  json_flat sim/summary.json >sim.tsv || return 1
  local ts2
  ts2=$(jget sim.tsv settling_time_s)
  awk -v a="$ts" -v b="$ts2" 'BEGIN { d = a - b; exit !(d < 1e-9 && d > -1e-9) }' ||
    fail "design.yaml settles at $ts2 s, optimum.json says $ts s" || return 1
  fx optimize "$STUDY_GAINS" -o g; LAST_ARGS="optimize -o g (again)"
  expect_rc 1 && err_has "resume" || return 1
  fx optimize --resume g; LAST_ARGS="optimize --resume g"
  expect_rc 0 || return 1
  grep -q 'feasible' out && grep -q 'evaluation 1 ' err ||
    fail "no summary line on stdout or no progress on stderr" || return 1
  grep -q "$n evaluations (0 computed" out || fail "resume of a finished study recomputed: $(cat out)"
}

# An interrupt (SIGINT after the 3rd evaluation) stops cleanly with exit 1
# and the best design so far; --resume finishes with the results of an
# uninterrupted run, byte for byte.
case_optimize_interrupt_resume() {
  FLEXPM_FAULT=3:INT fx optimize "$STUDY_GAINS" -o i --quiet; LAST_ARGS="FLEXPM_FAULT=3:INT optimize"
  expect_rc 1 || return 1
  json_flat i/optimum.json >i.tsv || fail "no optimum.json after the interrupt" || return 1
  [ "$(jget i.tsv status.interrupted)" = true ] || fail "status.interrupted is not true" || return 1
  [ -s i/design.yaml ] || fail "no design.yaml after the interrupt" || return 1
  fx optimize --resume i --quiet; LAST_ARGS="optimize --resume i"
  expect_rc 0 || return 1
  fx optimize "$STUDY_GAINS" -o ref --quiet; LAST_ARGS="optimize (reference)"
  expect_rc 0 || return 1
  cmp -s i/optimum.json ref/optimum.json && cmp -s i/design.yaml ref/design.yaml ||
    fail "resumed results differ from an uninterrupted run"
}

# ---- sweep -----------------------------------------------------------------

case_sweep_help() {
  fx sweep --help; LAST_ARGS="sweep --help"
  expect_rc 0 || return 1
  grep -q '^usage: flexpm sweep SWEEP' out && grep -q 'sweep.csv' out && grep -q 'sweep.db' out &&
    grep -q 'sweep.json' out && grep -q 'mpirun' out ||
    fail "sweep --help does not describe SWEEP, the outputs and mpirun" || return 1
  fx --help; LAST_ARGS=--help
  grep -q 'sweep SWEEP' out || fail "flexpm --help does not list sweep"
}

case_sweep_bad_args() {
  fx sweep; LAST_ARGS=sweep
  expect_rc 2 && err_has "missing SWEEP argument" || return 1
  fx sweep nonexistent.yaml -o o; LAST_ARGS="sweep nonexistent.yaml"
  expect_rc 2 && err_has "nonexistent.yaml" && no_output o || return 1
  fx sweep "$CONFIGS/sweep_stiffness.yaml" --set link.density=-1 -o o; LAST_ARGS="--set link.density=-1"
  expect_rc 2 && err_has "point 1" "link.density" "-1" && no_output o || return 1
  fx sweep "$CONFIGS/sweep_stiffness.yaml" --set sweep.colour=red -o o; LAST_ARGS="--set sweep.colour=red"
  expect_rc 2 && err_has "sweep.colour=red" "reoptimize" && no_output o || return 1
  printf 'sweep:\n  system: %s\naxes:\n  - {key: link.nokey, values: [1]}\n' "$CONFIGS/rigid.yaml" >k.yaml
  fx sweep k.yaml -o o; LAST_ARGS="sweep k.yaml (unknown key)"
  expect_rc 2 && err_has "link.nokey" && no_output o || return 1
  printf 'sweep:\n  system: %s\naxes:\n  - key: control.kp\n    values: [1000]\n    range: {from: 1, to: 2, count: 2}\n' \
    "$CONFIGS/rigid.yaml" >two.yaml
  fx sweep two.yaml -o o; LAST_ARGS="sweep two.yaml (values and range)"
  expect_rc 2 && err_has "two.yaml:4" "one of values, range and materials" && no_output o || return 1
  printf 'sweep:\n  system: %s\naxes:\n  - {materials: [aluminium, unobtainium]}\n' "$CONFIGS/rigid.yaml" >m.yaml
  fx sweep m.yaml -o o; LAST_ARGS="sweep m.yaml (unknown material)"
  expect_rc 2 && err_has "m.yaml:4:5: axes[1]: point 2" "unobtainium" "aluminium_730" && no_output o || return 1
  fx sweep "$CONFIGS/sweep_materials.yaml" --set sweep.segments=2 -o o; LAST_ARGS="--set sweep.segments=2 (materials)"
  expect_rc 2 && err_has "sweep.segments" "categorical" && no_output o
}

# The stiffness sweep end to end: 10 rows, the rigid row as configs/rigid.yaml
# simulated on its own, determinism, and no overwrite of a finished sweep.
case_sweep_end_to_end() {
  fx sweep "$CONFIGS/sweep_stiffness.yaml" -o s --quiet; LAST_ARGS="sweep sweep_stiffness.yaml"
  expect_rc 0 || return 1
  [ ! -s out ] && [ ! -s err ] || fail "--quiet but output on stdout or stderr" || return 1
  [ -s s/sweep.csv ] && [ -s s/sweep.db ] && [ -s s/sweep.json ] || fail "missing outputs" || return 1
  no_tmp_files s || return 1
  [ "$(wc -l <s/sweep.csv)" = 11 ] || fail "sweep.csv has $(wc -l <s/sweep.csv) lines, expected 11" || return 1
  head -n 1 s/sweep.csv | grep -q '^point,link.youngs_modulus,status,settling_time,residual_rms,' ||
    fail "unexpected header: $(head -n 1 s/sweep.csv | cut -c1-120)" || return 1
  json_flat s/sweep.json >sw.tsv || fail "sweep.json is not JSON" || return 1
  [ "$(jget sw.tsv status.points)" = 10 ] && [ "$(jget sw.tsv status.failed)" = 0 ] ||
    fail "sweep.json status: $(grep status sw.tsv)" || return 1
  local ts_row ts_rigid
  ts_row=$(awk -F, 'NR == 2 { print $4 }' s/sweep.csv)
  awk -F, 'NR == 2 { exit !($2 == "rigid" && $3 == "ok") }' s/sweep.csv || fail "row 1 is not the rigid case" || return 1
  fx simulate "$CONFIGS/rigid.yaml" -o r --quiet; LAST_ARGS="simulate rigid.yaml"
  json_flat r/summary.json >r.tsv
  ts_rigid=$(jget r.tsv settling_time_s)
  awk -v a="$ts_row" -v b="$ts_rigid" 'BEGIN { d = a - b; exit !(d < 1e-12 && d > -1e-12) }' ||
    fail "rigid row settles at $ts_row s, rigid.yaml at $ts_rigid s" || return 1
  fx sweep "$CONFIGS/sweep_stiffness.yaml" -o s; LAST_ARGS="sweep -o s (again)"
  expect_rc 1 && err_has "sweep.db" "exists" || return 1
  fx sweep "$CONFIGS/sweep_stiffness.yaml" -o s2; LAST_ARGS="sweep -o s2"
  expect_rc 0 && grep -q '10 points (0 failed)' out || fail "no summary line: $(cat out)" || return 1
  grep -q 'point 10/10' err || fail "no progress line on stderr" || return 1
  cmp -s s/sweep.csv s2/sweep.csv && cmp -s s/sweep.json s2/sweep.json ||
    fail "two runs of the same sweep differ"
}

case_sweep_failed_point() {
  fx sweep "$SRC/tests/sweep/fail_point.yaml" -o f; LAST_ARGS="sweep fail_point.yaml"
  expect_rc 0 || return 1
  grep -q '2 points (1 failed)' out || fail "summary: $(cat out)" || return 1
  awk -F, 'NR == 2 { exit !($3 == "failed") } NR == 3 { exit !($3 == "ok") }' f/sweep.csv ||
    fail "statuses: $(cut -d, -f1-3 f/sweep.csv | tr '\n' ' ')" || return 1
  sed -n 2p f/sweep.csv | grep -q 'max_steps' || fail "the failed row does not say why"
}

# A Monte Carlo sweep's spec: a bad one is bad input naming file:line:column
# and the key, with nothing written; a good one gives the yield in
# sweep.json.
case_sweep_spec() {
  printf 'sweep:\n  system: %s\n  design: latin_hypercube\n  samples: 4\naxes:\n  - key: control.kp\n    range: {from: 5000, to: 20000, count: 2}\nspec:\n  settling_time_max: fast\n' \
    "$CONFIGS/rigid.yaml" >bad.yaml
  fx sweep bad.yaml -o o; LAST_ARGS="sweep bad.yaml (spec value)"
  expect_rc 2 && err_has "bad.yaml:9:22" "spec.settling_time_max" "expected a finite number [s]" "fast" &&
    no_output o || return 1
  sed 's/settling_time_max: fast/settling_time_maximum: 0.04/' bad.yaml >key.yaml
  fx sweep key.yaml -o o; LAST_ARGS="sweep key.yaml (spec key)"
  expect_rc 2 && err_has "key.yaml:9:3" "spec.settling_time_maximum: unknown key" && no_output o || return 1
  sed 's/settling_time_max: fast/settling_time_max: 0.04/' bad.yaml >good.yaml
  fx sweep good.yaml -o g --quiet --no-report; LAST_ARGS="sweep good.yaml"
  expect_rc 0 || return 1
  grep -q '"meeting_spec":' g/sweep.json && grep -q '"meets_spec":' g/sweep.json ||
    fail "sweep.json has no yield or meets_spec" || return 1
}

# ---- run ----------------------------------------------------------------------

echo "# flexpm: $FLEXPM"
echo "# source: $SRC"

t "flexpm --help, -h, help print the usage" case_help_top
t "flexpm simulate --help prints its usage" case_help_simulate
t "flexpm loads no MPI/NLopt/Ipopt/PLplot; flexpm-full runs the other commands" case_lean_binary
t "flexpm modes --help prints its usage" case_help_modes
t "--help after other options runs nothing" case_help_after_config
t "flexpm --version prints a version" case_version

t "simulate rigid -o DIR: trajectory.csv and summary.json" case_outputs
t "simulate prints a summary; --quiet prints nothing" case_stdout_summary
t "short horizon, coarse grid: 41 rows; not settled is null" case_short_grid
t "default output directory results/<config>/" case_default_outdir
t "a second run into the same directory replaces the results" case_overwrite

t "settling time agrees with the samples (rigid)" case_settling_rigid
t "settling time and peaks agree with the samples (aluminium)" case_settling_flexible
t "voltage peak agrees with the samples (paper, PZT on)" case_peaks_pzt
t "the trajectory does not depend on the output grid" case_grid_independence

t "two runs give byte-identical results" case_determinism
t "trajectory.csv streamed by the sample thread = written on one CPU, and with --sens" case_sample_thread_same_bytes
t "a run failing after rows were streamed keeps the old results, no temporary" case_fail_mid_run_keeps_old

t "--set control.kp=20000 changes the run and is recorded" case_set_override
t "--set=k=v form; the last --set wins" case_set_equals_form
t "--set= with modes" case_set_modes
t "link.material from the built-in library; its config reproduces itself" case_material_library

t "modes aluminium: JSON, stable" case_modes_aluminium
t "modes paper (PZT, r = 3): unstable, WARNING on stderr" case_modes_paper_unstable
t "modes rigid: no link modes" case_modes_rigid

for f in "$BAD"/*.yaml; do
  [ -e "$f" ] || { t "bad-input catalogue present" false; break; }
  eval "case_bad_$N() { bad_file '$f'; }"
  t "bad input $(basename "$f"): $(sed -n '1s/^# expect: //p' "$f" | cut -c1-70)" "case_bad_$N"
done

t "missing config file -> 2" case_missing_config
t "unreadable config file -> 2" case_unreadable_config
t "config that is a directory -> 2" case_config_is_directory
t "empty config file -> 2" case_empty_config
t "unknown option -> 2" case_unknown_option
t "missing CONFIG -> 2" case_missing_config_arg
t "second CONFIG -> 2" case_extra_argument
t "-o without a directory -> 2" case_o_without_dir
t "--set without an argument -> 2" case_set_without_value
t "--set without = -> 2" case_set_without_equals
t "--set without section. -> 2" case_set_without_dot
t "--set of an unknown key -> 2" case_set_unknown_key
t "--set of an unknown section -> 2" case_set_unknown_section
t "--set with bad values -> 2" case_set_bad_value
t "unknown command -> 2" case_unknown_command
t "no arguments -> 2 with usage on stderr" case_no_arguments
t "-o '' -> 2 (bad input)" case_empty_outdir_name

t "home pose without a real root of Eq. (7) -> 2, naming trajectory.home_*" case_fail_home_unreachable
t "move to an unreachable pose -> 2, naming stroke and direction" case_fail_target_unreachable
t "move that drives a slider off its rail -> 2, naming stroke and direction" case_fail_off_rail
t "integrator failure (max_steps=5) -> 1 with the time" case_fail_integrator
t "integrator failure names simulation.max_steps, no raw CVODES dump" case_fail_integrator_message
t "unsaturated unstable PZT loop -> 1 naming chain and t" case_fail_unsaturated_pzt
t "output directory under a regular file -> 1" case_fail_outdir_under_file
t "output directory in /proc -> 1" case_fail_outdir_proc
t "summary.json not writable -> 1, no temporary files" case_fail_summary_blocked
t "summary.json not writable -> no trajectory.csv left" case_fail_summary_blocked_no_partial
t "horizon/output_dt = 1e11 samples -> 2, not out of memory" case_huge_sample_count


t "flexpm --help lists gradcheck; gradcheck --help; simulate --help has --sens" case_help_gradcheck
t "simulate --sens: gradients of every metric in summary.json" case_sens_summary
t "simulate --sens-trajectory: sensitivity.csv rows, t column, zero start" case_sens_trajectory
t "--sens gradients and sensitivity.csv agree with central differences" case_sens_vs_differences
t "unstable loop (paper, r = 3): trajectory gradients null, 'unstable'" case_sens_unstable
t "gradcheck: table of 6 entries, all ok" case_gradcheck_table
t "gradcheck --json: 6 entries, failures 0" case_gradcheck_json
t "gradcheck --tol 1e-30 -> 1 with FAIL rows" case_gradcheck_tol_fail
t "gradcheck summary line counts only checked entries" case_gradcheck_summary_counts_checked
t "gradcheck --json: an undefined metric value is null, not 0" case_gradcheck_json_undefined_value
t "simulate --sens bad lists -> 2" case_sens_bad_input
t "gradcheck bad options -> 2" case_gradcheck_bad_input
t "gradcheck --order 3 -> 2 with a message" case_gradcheck_bad_order
t "gradcheck --step inf, --rtol 0.5 -> 2" case_gradcheck_bad_numbers
t "simulate --sens 'control.kp,' (trailing comma) -> 2" case_sens_trailing_comma
t "--help wins over a bad --sens / lone --sens-trajectory" case_sens_help_wins
t "two --sens --sens-trajectory runs give byte-identical files" case_sens_determinism
t "failed --sens runs write nothing" case_sens_run_failure
t "a plain run replaces an earlier sensitivity.csv" case_sens_stale_file

t "optimize --help describes STUDY, --resume and the outputs" case_optimize_help
t "optimize bad arguments -> 2, nothing written" case_optimize_bad_args
t "optimize gains: feasible, design.yaml re-simulates, no overwrite, resume computes 0" case_optimize_end_to_end
t "optimize interrupted (SIGINT) -> 1, resume gives byte-identical results" case_optimize_interrupt_resume

t "sweep --help describes SWEEP, the outputs and mpirun" case_sweep_help
t "sweep bad arguments, axis values, keys and materials -> 2, nothing written" case_sweep_bad_args
t "sweep stiffness: 10 rows, rigid row = rigid.yaml, deterministic, no overwrite" case_sweep_end_to_end
t "sweep with a failing point: recorded with its error, the sweep goes on" case_sweep_failed_point
t "sweep spec: bad value or key -> 2 naming file:line:column; the yield in sweep.json" case_sweep_spec

echo "1..$N"
[ "$TODO_OPEN" = 0 ] || echo "# $TODO_OPEN known bug(s) marked TODO still fail (FLEXPM_TEST_STRICT=1 counts them)"
echo "cli: $PASSED passed, $FAILED failed, $SKIPPED skipped"
[ "$FAILED" = 0 ]
