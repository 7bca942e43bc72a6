#!/usr/bin/env bash
# run.sh — build and run the libFuzzer targets of tests/fuzz/ (issue 7):
#   fuzz_config  YAML text -> fpm_config_load_string -> config or error
#   fuzz_set     --set overrides on top of configs/paper.yaml
#   fuzz_study   study (+ problem) files -> fpm_study_load
#   fuzz_results the readers of results directories: a CSV file, a
#                simulation's summary.json + trajectory.csv -> report, and
#                byte patches of a study.db -> history and --resume lookups
#
#   bash tests/fuzz/run.sh [SECONDS_PER_TARGET [TARGET...]]      (default 60, all)
#
# SECONDS_PER_TARGET 0 only replays the regressions and the seeds.
# Environment: FUZZ_BUILD  clang build dir of the library (default
#              SRC/build-fuzz; made if absent, reused and rebuilt if present)
#              FUZZ_WORK   corpora, logs and crash artifacts (default FUZZ_BUILD/fuzz-work)
#              FPM_FUZZ_VERBOSE=1  each input's outcome on stderr (fuzz_common.h)
#
# Needs clang with its runtimes (Debian 12: clang and libclang-rt-dev, which
# clang only recommends; llvm for llvm-symbolizer, for readable stacks).  Exits non-zero if a target
# crashes, leaks, times out (-timeout=10 per input), exceeds 2 GB, or breaks
# an invariant of fuzz_common.h; the input is kept as FUZZ_WORK/artifacts/*.
# Every file under regressions/TARGET/ is replayed first: each is an input
# that once crashed.  Config errors found by fuzzing go to tests/bad_inputs/
# instead (with their `# expect:` line), and as seeds they are replayed too.
#
# The library is not built by the project's meson.build for this (no option
# may be added there): the build dir is an ordinary clang configure of the
# project, with the fuzzer's coverage instrumentation added to c_args, and
# the targets are linked here by hand with the same link line as the flexpm
# executable (read from build.ninja, so new dependencies come along).
set -euo pipefail

SRC=$(cd "$(dirname "$0")/../.." && pwd)
HERE=$SRC/tests/fuzz
SECONDS_PER_TARGET=${1:-60}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(config set study results)
# Absolute, so that every path handed to libFuzzer and meson is.
B=$(realpath -m "${FUZZ_BUILD:-$SRC/build-fuzz}")
W=$(realpath -m "${FUZZ_WORK:-$B/fuzz-work}")
case $SECONDS_PER_TARGET in ''|*[!0-9]*) echo "run.sh: seconds must be a whole number" >&2; exit 2 ;; esac

log() { printf '[fuzz] %s\n' "$*"; }

# ---- (i) build --------------------------------------------------------------

command -v clang >/dev/null || { echo "run.sh: clang not found (apt-get install clang libclang-rt-dev)" >&2; exit 2; }
# clang without libclang-rt-dev compiles but cannot link a fuzzer: say so
# here rather than with a linker error later.
probe=$(mktemp -d)
printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' >"$probe/p.c"
if ! clang -fsanitize=fuzzer,address,undefined "$probe/p.c" -o "$probe/p" 2>"$probe/err"; then
  cat "$probe/err" >&2; rm -rf "$probe"
  echo "run.sh: clang cannot link -fsanitize=fuzzer (apt-get install libclang-rt-dev)" >&2; exit 2
fi
rm -rf "$probe"
t0=$(date +%s)
if [ ! -f "$B/build.ninja" ]; then
  # -fsanitize=fuzzer-no-link: coverage feedback from the library itself,
  # not only from the target's few lines.  -fno-sanitize-recover=all: UBSan
  # aborts, so that libFuzzer sees undefined behaviour as a crash.  No MPI:
  # the loaders do not use it, and Open MPI's leaks would drown LeakSanitizer.
  # (--wipe: a set-up that failed half-way leaves a dir meson refuses.)
  log "configuring $B (clang, ASan+UBSan, fuzzer coverage)"
  wipe=(); [ -d "$B/meson-private" ] && wipe=(--wipe)
  mkdir -p "$B"
  CC=clang meson setup "${wipe[@]}" "$B" "$SRC" -Dbuildtype=debugoptimized \
    -Db_sanitize=address,undefined -Db_lundef=false -Dmpi=disabled \
    -Dc_args="-fsanitize=fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    >"$B/fuzz-setup.log" 2>&1 || { cat "$B/fuzz-setup.log" >&2; exit 2; }
fi
log "building the libraries"
ninja -C "$B" -j2 flexpm-full >/dev/null   # flexpm-full needs every layer's library
# Each layer's interface is include/<layer>/flexpm/*.h.
INCS=()
for d in "$SRC"/include/*/; do INCS+=("-I${d%/}"); done

# The link arguments of the flexpm-full executable (every command, hence
# every layer; flexpm itself links only those of one run): its libraries
# and their dependencies in the order meson chose (MPI-first matters when
# MPI is on).
LINK_ARGS=$(awk '/^build flexpm-full: /{f=1; next} f && /^ LINK_ARGS = /{sub(/^ LINK_ARGS = /, ""); print; exit}' "$B/build.ninja")
[ -n "$LINK_ARGS" ] || { echo "run.sh: no link line for flexpm-full in $B/build.ninja" >&2; exit 2; }
mkdir -p "$B/fuzz"
for t in "${TARGETS[@]}"; do
  [ -f "$HERE/fuzz_$t.c" ] || { echo "run.sh: no target fuzz_$t.c" >&2; exit 2; }
  # Rebuilt every time: two seconds, and it can never be stale.
  # shellcheck disable=SC2086  # LINK_ARGS is a list of words by design
  (cd "$B" && clang -std=c11 -g -O1 -Wall -Wextra -Werror \
     -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer \
     "${INCS[@]}" -DFPM_FUZZ_SRC_DEFAULT="\"$SRC\"" \
     "$HERE/fuzz_$t.c" -o "fuzz/fuzz_$t" $LINK_ARGS)
done
t1=$(date +%s)
log "built ${TARGETS[*]} in $((t1 - t0)) s"

# ---- (ii) corpora ------------------------------------------------------------

# The seeds are the shipped files themselves (libFuzzer reads every corpus
# directory given and adds new inputs to the first one only), plus seeds
# derived from them here; nothing is copied into the source tree.
mkdir -p "$W/artifacts"
seed_dirs() {
  case $1 in
    config) echo "$SRC/configs $SRC/problems $SRC/tests/bad_inputs" ;;
    set|study|results) echo "$W/seeds/$1" ;;
  esac
}
# --set seeds: every shipped config flattened to `section.key=value` lines
# (the keys of a section are the lines indented by two spaces under it);
# only the config sections (fpm_sections of src/study/schema.c), so the
# studies, sweeps and the material library give no lines that are bound to
# fail.
rm -rf "$W/seeds"; mkdir -p "$W/seeds/set" "$W/seeds/study"
for f in "$SRC"/configs/*.yaml; do
  awk '/^[a-z_]+:[ \t]*(#.*)?$/ {
         sec = $1; sub(/:.*/, "", sec)
         if (sec !~ /^(manipulator|link|model|control|pzt|trajectory|simulation|metrics)$/) sec = ""
         next }
       /^[^ #]/ {sec = ""}
       sec != "" && /^  [a-z_0-9]+:/ {
         line = $0; sub(/^  /, "", line); sub(/[ \t]+#.*$/, "", line)
         k = line; sub(/:.*/, "", k); v = line; sub(/^[^:]*:[ \t]*/, "", v)
         if (v != "") print sec "." k "=" v }' "$f" >"$W/seeds/set/$(basename "$f" .yaml)"
  [ -s "$W/seeds/set/$(basename "$f" .yaml)" ] || rm -f "$W/seeds/set/$(basename "$f" .yaml)"
done
printf 'pzt.a1=0.2\npzt.a2=0.1\n' >"$W/seeds/set/cross_check"
printf 'link.material=steel\nlink.density=1\n' >"$W/seeds/set/material"
# Study seeds: the shipped studies as they are, each with its problem
# file inlined after a NUL (fuzz_study.c writes it to fuzz_problem.yaml),
# and each with --set lines of all three destinations after a second NUL.
for f in "$SRC"/configs/*.yaml; do
  grep -q '^study:' "$f" || continue
  n=$(basename "$f" .yaml)
  cp "$f" "$W/seeds/study/$n"
  p=$(awk '/^  problem:/{print $2; exit}' "$f")
  [ -n "$p" ] && [ -f "$SRC/configs/$p" ] || continue
  { sed -E 's#^(  problem:)[^#]*#\1 fuzz_problem.yaml   #' "$f"; printf '\0'; cat "$SRC/configs/$p"; } \
    >"$W/seeds/study/$n+problem"
  { cat "$f"; printf '\0\0'
    printf 'optimizer.max_evals=3\nstudy.name=renamed\ncontrol.kp=9000\noptimizer.algorithm=LN_COBYLA\n'
  } >"$W/seeds/study/$n+sets"
done

# Results seeds: a short simulation's trajectory.csv and summary.json (made
# by the flexpm just built), a patch for the template study.db, and CSV
# files with quoting.
mkdir -p "$W/seeds/results"
if "$B/flexpm" simulate "$SRC/configs/rigid.yaml" --set simulation.horizon=0.02 \
     --set simulation.output_dt=0.002 -o "$W/seedsim" --quiet >/dev/null 2>&1; then
  { cat "$W/seedsim/trajectory.csv"; printf '\0'; cat "$W/seedsim/summary.json"; printf '\0\x10\x41'; } \
    >"$W/seeds/results/simulation"
fi
printf 'point,"a ""b"", c",status\r\n1,2,ok\r\n2,"x\ny",failed' >"$W/seeds/results/quoted"
printf 'a,b\n1,2\n\0{}\0\x05\x00\x30\xff' >"$W/seeds/results/tiny"

# The dictionary should know every key of the config schema.
missing=$(grep -oE '^ *(NUM|ANGLE3?|INTEGER|BOOL|ENUM)\("[a-z]+", "[a-z_0-9]+"' "$SRC/src/config/schema.c" |
          sed -E 's/.*"([a-z]+)", "([a-z_0-9]+)"/\1.\2=/' | while read -r k; do
            grep -qF "\"$k\"" "$HERE/config.dict" || printf '%s ' "$k"; done)
[ -z "$missing" ] || log "warning: config.dict lacks $missing(add them)"

# ---- (iii) run ----------------------------------------------------------------

# The targets' scratch trees (fuzz_common.h) under W: a target that dies
# (crash, timeout) cannot remove its own, and there it goes with the build.
mkdir -p "$W/tmp"
export TMPDIR=$W/tmp
# A leak is a failure (detect_leaks); UBSan stops at the first report.
export ASAN_OPTIONS=${FUZZ_ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
sym=$(command -v llvm-symbolizer || command -v llvm-symbolizer-14 || true)
if [ -n "$sym" ]; then export ASAN_SYMBOLIZER_PATH=$sym; fi
FLAGS=(-timeout=10 -rss_limit_mb=2048 -max_len=16384 -dict="$HERE/config.dict" -print_final_stats=1)

status=0
declare -A EXECS SECS RESULT
for t in "${TARGETS[@]}"; do
  bin=$B/fuzz/fuzz_$t
  corpus=$W/corpus/$t
  mkdir -p "$corpus"
  # The regression inputs first, on their own, so that a fix that came
  # undone is reported as such (the seeds are run anyway, by libFuzzer's
  # start-up pass over the corpus).
  mapfile -t replay < <(find "$HERE/regressions/$t" -type f ! -name 'README*' 2>/dev/null | sort)
  if [ ${#replay[@]} -gt 0 ]; then
    if ! "$bin" "${FLAGS[@]}" -runs=1 "${replay[@]}" </dev/null >"$W/replay-$t.log" 2>&1; then
      log "$t: a regression input fails again:"; tail -n 40 "$W/replay-$t.log"
      RESULT[$t]="regression FAILED"; EXECS[$t]=0; SECS[$t]=0; status=1; continue
    fi
    log "$t: ${#replay[@]} regression input(s) replayed, ok"
  fi
  log "$t: fuzzing for $SECONDS_PER_TARGET s"
  # -max_total_time=0 would mean no limit: 0 runs the corpus once instead.
  if [ "$SECONDS_PER_TARGET" = 0 ]; then LIMIT=-runs=0; else LIMIT=-max_total_time=$SECONDS_PER_TARGET; fi
  s0=$(date +%s)
  # shellcheck disable=SC2046  # seed_dirs gives a list of directories
  if "$bin" "${FLAGS[@]}" "$LIMIT" \
       -artifact_prefix="$W/artifacts/$t-" "$corpus" $(seed_dirs "$t") \
       </dev/null >"$W/fuzz-$t.log" 2>&1; then
    RESULT[$t]=ok
  else
    RESULT[$t]="FAILED (log $W/fuzz-$t.log)"
    status=1
    log "$t: failure:"; grep -v '^#[0-9]' "$W/fuzz-$t.log" | tail -n 60
  fi
  SECS[$t]=$(( $(date +%s) - s0 ))
  EXECS[$t]=$(sed -n 's/^stat::number_of_executed_units: *//p' "$W/fuzz-$t.log" | tail -n 1)
  EXECS[$t]=${EXECS[$t]:-?}
done

echo
echo "fuzz summary (build $((t1 - t0)) s):"
printf '  %-8s %12s %6s  %s\n' target executions secs result
for t in "${TARGETS[@]}"; do
  printf '  %-8s %12s %6s  %s\n' "$t" "${EXECS[$t]}" "${SECS[$t]}" "${RESULT[$t]}"
done
exit $status
