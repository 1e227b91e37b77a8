#!/usr/bin/env bash
# Quality gates (README, "Quality gates"), run by .ci/run after the tests:
#  1. builds the test suite and the fuzz targets with clang, AddressSanitizer
#     and UndefinedBehaviorSanitizer (-O1, Eigen's index checks on, warnings
#     are errors) into build-asan/, and runs the suite there (ctest -LE slow,
#     as the default run, and without the "sanitizer_slow" label: whole
#     optimization studies, tests/CMakeLists.txt); any sanitizer finding
#     aborts its test;
#  2. fuzzes every reader of user files (fuzz/*_fuzz.cpp) for
#     EGM_FUZZ_SECONDS (default 60) each, two at a time, from the seed corpus
#     fuzz/corpus/<target>/; a crash, a sanitizer report, a leak, an input
#     taking more than 10 s or an allocation past 1 GB fails it, and the
#     input is kept in build-asan/fuzz-findings/.
# Usage:
#   bash scripts/quality.sh                      # both, as in CI
#   EGM_FUZZ_SECONDS=3600 bash scripts/quality.sh fuzz   # fuzz only, longer
#   bash scripts/quality.sh tests                # sanitized tests only
set -euo pipefail
cd "$(dirname "$0")/.."
WHAT=${1:-all}
SECONDS_PER_TARGET=${EGM_FUZZ_SECONDS:-60}
B=build-asan

bash scripts/install_packages.sh clang libclang-rt-14-dev

t0=$(date +%s)
cmake -S . -B $B -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -gline-tables-only" \
  -DEGM_SANITIZE=address,undefined -DEGM_FUZZ=ON -DEGM_WERROR=ON -DEGM_BUILD_BENCH=OFF >/dev/null
cmake --build $B -j"$(nproc)"
echo "quality: sanitizer build $(($(date +%s) - t0)) s"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

if [ "$WHAT" = all ] || [ "$WHAT" = tests ]; then
  t0=$(date +%s)
  # A cache of FE influence matrices of its own: built (and then reloaded)
  # under the sanitizers, never shared with the Release build.
  EGMOPT_CACHE_DIR="$PWD/$B/egmopt-cache" \
    ctest --test-dir $B --output-on-failure -j"$(nproc)" -LE "slow|sanitizer_slow"
  echo "quality: sanitized tests $(($(date +%s) - t0)) s"
fi

if [ "$WHAT" = all ] || [ "$WHAT" = fuzz ]; then
  mkdir -p $B/fuzz-findings
  fuzz_one() {  # target: fuzz a working copy of its corpus (the seeds in the repo stay as they are)
    local name=$1 corpus=${1%_fuzz} dict=fuzz/toml.dict
    case $corpus in *table) dict=fuzz/csv.dict ;; esac
    mkdir -p $B/fuzz-corpus/$corpus
    $B/fuzz/$name -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -max_len=16384 -dict=$dict -print_final_stats=1 -artifact_prefix=$B/fuzz-findings/$name- \
      $B/fuzz-corpus/$corpus fuzz/corpus/$corpus >$B/fuzz-findings/$name.log 2>&1
  }
  targets=()
  for f in fuzz/*_fuzz.cpp; do n=$(basename "$f" .cpp); targets+=("$n"); done
  fail=0
  jobs_max=$(nproc)
  for ((i = 0; i < ${#targets[@]}; i += jobs_max)); do
    pids=()
    for ((k = i; k < i + jobs_max && k < ${#targets[@]}; ++k)); do
      fuzz_one "${targets[k]}" &
      pids+=("$!:${targets[k]}")
    done
    for pn in "${pids[@]}"; do
      name=${pn#*:}
      if wait "${pn%%:*}"; then
        runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' $B/fuzz-findings/$name.log | grep -o '[0-9]*$' || true)
        echo "quality: $name: ${SECONDS_PER_TARGET} s, ${runs:-?} inputs, no finding"
      else
        echo "quality: $name FAILED (log and input in $B/fuzz-findings/):"
        grep -E "ERROR|SUMMARY|egm fuzz|runtime error|Test unit written" $B/fuzz-findings/$name.log | head -20
        fail=1
      fi
    done
  done
  exit $fail
fi
