#!/usr/bin/env bash
# Builds the sanitize preset (clang, ASan + UBSan) and fuzzes every reader (docs/reliability.md).
#
#   scripts/fuzz.sh [--seconds N] [TARGET...]   fuzz each target N seconds (default 600)
#   scripts/fuzz.sh --ci                        the CI check: the unit tests of the readers'
#                                               modules under the sanitizers, then 4 s a target
#   scripts/fuzz.sh --seeds                     rewrite the seed corpora, tests/fuzz/corpus/
#
# Inputs a run finds interesting go to build/sanitize/fuzz/corpus/TARGET, never into the
# committed corpus. A crash, leak, timeout or sanitizer report stops with the input saved as
# build/sanitize/fuzz/crash/TARGET-*: fix it, then add that input to tests/fuzz/corpus/TARGET/
# as a regression seed.
set -euo pipefail
cd "$(dirname "$0")/.."

targets=(ply pfm kitti_calib kitti_poses kitti_times velodyne middlebury_calib npy npz label_png
         label_set manifest dataset_json synth_json scene_edits camera edit_ops semapseg
         recursive_model sot)
# The unit tests of the modules the readers live in, run under the sanitizers by --ci.
unit_tests=(semap_core_tests semap_io_tests semap_crf_tests semap_recursive_tests semap_octree_tests)

seconds=600
mode=fuzz
chosen=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --ci) mode=ci; seconds=4; shift ;;
    --seeds) mode=seeds; shift ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) chosen+=("$1"); shift ;;
  esac
done
[ ${#chosen[@]} -gt 0 ] && targets=("${chosen[@]}")

build=build/sanitize
cmake --preset sanitize >/dev/null
if [ "$mode" = seeds ]; then
  cmake --build "$build" -j"$(nproc)" --target make_seeds
  "$build/tests/fuzz/make_seeds" tests/fuzz/corpus
  echo "fuzz.sh: seeds written to tests/fuzz/corpus"
  exit 0
fi

build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
[ "$mode" = ci ] && build_targets+=("${unit_tests[@]}")
cmake --build "$build" -j"$(nproc)" --target "${build_targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "$mode" = ci ]; then
  for t in "${unit_tests[@]}"; do
    module=${t#semap_}
    module=${module%_tests}
    echo "fuzz.sh: $t under ASan + UBSan"
    "$build/engine/$module/$t" --gtest_brief=1
  done
fi

# CI mutates in the same order every time (what it finds, a local --ci run finds too); longer
# runs take a new random seed each.
seed=""
[ "$mode" = ci ] && seed="-seed=1"
mkdir -p "$build/fuzz/crash"
failed=()
printf '%-18s %10s %8s %8s %8s\n' target execs cov ft corpus
for t in "${targets[@]}"; do
  work="$build/fuzz/corpus/$t"
  mkdir -p "$work"
  log="$build/fuzz/$t.log"
  # Timeouts of 10 s and 2 GB of memory per input: a reader that hangs or balloons is a finding.
  if ! "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 $seed \
      -print_final_stats=1 -artifact_prefix="$build/fuzz/crash/$t-" "$work" "tests/fuzz/corpus/$t" \
      >"$log" 2>&1; then
    grep -E -A12 '^==[0-9]+==ERROR|runtime error|terminate called' "$log" | head -n 30 >&2
    echo "fuzz.sh: fuzz_$t found a problem; the input is in $build/fuzz/crash/ (log: $log)" >&2
    failed+=("$t")
    continue
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1)
  cov=$(sed -E 's/.* cov: ([0-9]+).*/\1/' <<<"$done_line")
  ft=$(sed -E 's/.* ft: ([0-9]+).*/\1/' <<<"$done_line")
  corpus=$(sed -E 's/.* corp: ([0-9]+).*/\1/' <<<"$done_line")
  printf '%-18s %10s %8s %8s %8s\n' "$t" "$execs" "$cov" "$ft" "$corpus"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings in ${failed[*]}" >&2
  exit 1
fi
