#!/usr/bin/env bash
# Reproduces bench/RESULTS.md and the SVG plots under bench/:
#
#   bench/run_all.sh BUILD_DIR [--large] [--reps M] [--only-accuracy | --only-speed |
#                              --only-throughput]
#
# BUILD_DIR is a CMake build of this repository with SDOFID_BUILD_BENCH=ON (the default), e.g.
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && bench/run_all.sh build --large
# --large adds the 2*10^7-sample (440 MB) files to the speed run (needs about 1 GB in $TMPDIR).
# The accuracy run uses both cores for minutes; the speed run wants an otherwise idle machine.
# The throughput run (bench/throughput.py: CLI batch, identify_many, Dask) needs the build made
# with -DSDOFID_BUILD_PYTHON=ON and Debian's python3-dask python3-distributed python3-scipy.
# BUILD_JOBS (default 1) is the parallelism of the build step.
set -euo pipefail

command_line="bench/run_all.sh $*"
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/.." && pwd)"
[[ $# -ge 1 ]] || { echo "usage: $0 BUILD_DIR [--large] [--reps M] [--only-accuracy|--only-speed|--only-throughput]" >&2; exit 2; }
build="$(cd "$1" && pwd)"
shift
large=() reps=() do_acc=1 do_speed=1 do_tp=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --large) large=(--large) ;;
    --reps) reps=(--reps "$2"); shift ;;
    --only-accuracy) do_speed=0 do_tp=0 ;;
    --only-speed) do_acc=0 do_tp=0 ;;
    --only-throughput) do_acc=0 do_speed=0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

# The commit, and whether the tree differs from it, before the benchmarks rewrite their outputs.
commit="$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$repo" status --porcelain 2>/dev/null | grep -q . && echo ' (with uncommitted changes)' || true)"
targets=(sdof-id bench_accuracy bench_speed)
[[ $do_tp == 1 ]] && targets+=(sdofid_python)
cmake --build "$build" -j"${BUILD_JOBS:-1}" --target "${targets[@]}"
out="$build/bench/results"
mkdir -p "$out"

if [[ $do_acc == 1 ]]; then
  "$build/bench/bench_accuracy" "${reps[@]}" --threads 2 --markdown "$out/accuracy.md" \
    --csv "$here/accuracy.csv" --svg-dir "$here"
fi
if [[ $do_speed == 1 ]]; then
  "$build/bench/bench_speed" --sdof-id "$build/sdof-id" "${large[@]}" --markdown "$out/speed.md" \
    --svg-dir "$here"
fi
if [[ $do_tp == 1 ]]; then
  /usr/bin/python3 "$here/throughput.py" "$build" --markdown "$out/throughput.md"
fi

# Assemble RESULTS.md from the sections: each one rerun now is stamped with when, where and from
# which commit it ran; a section not rerun is kept, stamp and all, from the current RESULTS.md.
cpu="$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)"
mem="$(awk '/MemTotal/ {printf "%.0f GB", $2 / 1048576}' /proc/meminfo)"
compiler="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt" | head -1)"
compiler_version="$("${compiler:-c++}" --version 2>/dev/null | head -1)"
build_type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt" | head -1)"
now="$(date -u '+%Y-%m-%d %H:%M UTC')"
stamp="Run ${now} by \`${command_line}\` on ${cpu:-unknown CPU} ($(nproc) cores), commit ${commit}${dirty}."
# The section of the file from its HEADING line to the next "## " heading, without trailing
# blank lines; with a STAMP, that line goes under the heading.
section_of() {  # section_of FILE HEADING [STAMP]
  awk -v h="$2" -v stamp="${3:-}" '
    $0 == h {on = 1; print; if (stamp != "") {print ""; print "_" stamp "_"}; next}
    on && /^## / {exit}
    on && $0 == "" {blank++; next}
    on {for (; blank > 0; blank--) print ""; print}' "$1"
}
section() {  # section NAME HEADING RERUN
  if [[ $3 == 1 ]]; then
    section_of "$out/$1.md" "$2" "$stamp"
  elif [[ -f "$here/RESULTS.md" ]]; then
    section_of "$here/RESULTS.md" "$2"
  fi
}
{
  echo "# sdofid benchmarks"
  echo
  echo "Written by \`bench/run_all.sh\` (bench/accuracy.cpp, bench/speed.cpp, bench/throughput.py); do not edit by hand."
  echo
  echo "- Last command: \`${command_line}\`, ${now}; each section below says when it was run."
  echo "- Machine (last command): ${cpu:-unknown CPU}, $(nproc) cores, ${mem}, $(uname -sr)"
  echo "- Build (last command): ${compiler_version:-unknown compiler}, CMAKE_BUILD_TYPE=${build_type}, commit ${commit}${dirty}"
  echo "- Raw accuracy numbers: bench/accuracy.csv. Plots: bench/accuracy_*.svg, bench/speed_time_per_sample.svg."
  echo
  section accuracy "## Accuracy" "$do_acc"
  echo
  section speed "## Speed and memory" "$do_speed"
  echo
  section throughput "## Batch throughput (Python, Dask)" "$do_tp"
  echo
  section refactoring "## Refactoring checks (old and new side by side)" 0  # bench/speed_ab.py, by hand
} > "$out/RESULTS.md"
mv "$out/RESULTS.md" "$here/RESULTS.md"
echo "wrote $here/RESULTS.md"
