#!/usr/bin/env bash
# Builds genu's fuzz targets (clang's libFuzzer, with AddressSanitizer and UBSan) in build-fuzz/
# and runs each for SECONDS seconds on its seed corpus (fuzz/corpus/<target>/); the inputs it
# finds go to build-fuzz/corpus/<target>/, a crashing input to build-fuzz/artifacts/. Exits
# non-zero when a target crashes, leaks memory past its limit or hangs (docs/reliability.md).
#   fuzz/run.sh                  every target, 20 s each (what CI runs)
#   fuzz/run.sh 600 fuzz_stl     one target for 10 minutes
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true

cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DGENU_FUZZ=ON -DGENU_BUILD_TESTS=OFF \
  -DGENU_BUILD_BENCHMARKS=OFF -DGENU_MPI=OFF >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target fuzz_targets

targets=("$@")
if ((${#targets[@]} == 0)); then
  for dir in fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi

failed=()
mkdir -p build-fuzz/artifacts build-fuzz/logs
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t"
  log="build-fuzz/logs/$t.log"
  echo "fuzz: $t for $seconds s"
  # Leaks are not what this looks for (HDF5 keeps a file whose close failed); crashes, UB,
  # allocations past rss_limit_mb and inputs slower than timeout seconds are.
  rc=0
  ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "build-fuzz/fuzz/$t" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2560 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t-" \
    "build-fuzz/corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  corpus=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  echo "fuzz: $t: ${runs:-?} executions, corpus ${corpus:-?} inputs, exit $rc"
  if [ "$rc" -ne 0 ]; then
    grep -E "ERROR|SUMMARY|Test unit written" "$log" | head -5 || true
    failed+=("$t")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: crashes in ${failed[*]} (logs in build-fuzz/logs/, inputs in build-fuzz/artifacts/)"
  exit 1
fi
echo "fuzz: no crash in ${#targets[@]} targets"
