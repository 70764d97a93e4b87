#!/usr/bin/env bash
# Runs the libFuzzer harnesses of a -DSDOFID_FUZZ=ON build (tests/fuzz/README.md).
#   tests/fuzz/run.sh BUILD_DIR SECONDS [HARNESS...]   (default: every harness)
# Each harness runs SECONDS from the committed seed corpus (tests/fuzz/corpus/<h>) and its
# reproducers (tests/fuzz/regressions/<h>), which it only reads; new inputs go to
# BUILD_DIR/fuzz-corpus/<h>, a finding to BUILD_DIR/fuzz-artifacts/<h>-crash-... The exit status
# is 1 when any harness found something (crash, sanitizer report, broken invariant, timeout,
# out of memory). Extra libFuzzer flags: FUZZ_FLAGS="-jobs=2 -workers=2" (say), and the
# environment is passed on (GLOG_minloglevel, ASAN_OPTIONS, ...). Each line of
# BUILD_DIR/fuzz-stats.txt: harness, executions, cov, ft, corpus size, result.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:?usage: run.sh BUILD_DIR SECONDS [HARNESS...]}"
seconds="${2:?usage: run.sh BUILD_DIR SECONDS [HARNESS...]}"
shift 2
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(csv frf uff lvm mat api file plot sound)

# An input that runs longer than this (seconds) is a finding: a hang. Free-decay fits of a
# few thousand samples take well under a second in this build.
timeout_s="${FUZZ_TIMEOUT:-30}"
export GLOG_minloglevel="${GLOG_minloglevel:-3}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

dict_for() {
  case "$1" in
    csv|frf|file|plot) echo "-dict=$here/dict/csv.dict" ;;
    uff) echo "-dict=$here/dict/uff.dict" ;;
    lvm) echo "-dict=$here/dict/lvm.dict" ;;
    sound) echo "-dict=$here/dict/sound.dict" ;;
    *) echo "" ;;
  esac
}

mkdir -p "$build/fuzz-artifacts"
stats="$build/fuzz-stats.txt"
: > "$stats"
status=0
for h in "${harnesses[@]}"; do
  exe="$build/tests/fuzz/fuzz_$h"
  if [ ! -x "$exe" ]; then echo "run.sh: no $exe (build the target fuzzers)" >&2; exit 2; fi
  work="$build/fuzz-corpus/$h"
  mkdir -p "$work"
  log="$build/fuzz-$h.log"
  seeds=()
  for d in "$here/corpus/$h" "$here/regressions/$h"; do [ -d "$d" ] && seeds+=("$d"); done
  # shellcheck disable=SC2046,SC2086
  nice -n "${FUZZ_NICE:-19}" "$exe" -max_total_time="$seconds" -timeout="$timeout_s" \
    -rss_limit_mb=2560 -print_final_stats=1 $(dict_for "$h") \
    -artifact_prefix="$build/fuzz-artifacts/$h-" ${FUZZ_FLAGS:-} \
    "$work" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | awk '{s+=$2} END {print s+0}')
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(echo "$last" | grep -o 'corp: [0-9]*' | awk '{print $2}')
  result=ok
  if [ $rc -ne 0 ]; then result="FINDING (exit $rc, see $log)"; status=1; fi
  printf '%-5s executions %-10s cov %-6s ft %-7s corpus %-6s %s\n' \
    "$h" "$runs" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result" | tee -a "$stats"
  if [ $rc -ne 0 ]; then
    grep -E 'ERROR|INVARIANT|runtime error|SUMMARY|Test unit written' "$log" | head -20 >&2
  fi
done
exit $status
