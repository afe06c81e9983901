#!/usr/bin/env bash
# Builds the hal fuzz target with clang++-19 (libFuzzer + ASan + UBSan) and runs it for a
# fixed time over a copy of the corpus kept in the repository. Fails loudly without clang.
# usage: run_fuzz.sh <source dir> <build dir> <seconds>
set -euo pipefail
src=$1 build=$2 seconds=$3
cxx=$(command -v clang++-19 || true)
if [ -z "$cxx" ]; then
  echo "FAIL: clang++-19 not found; install clang-19 and libclang-rt-19-dev (scripts/setup-debian)" >&2
  exit 1
fi
cmake -S "$src/tests/hal/fuzz/project" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTASC_SOURCE_DIR="$src" >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
ninja -C "$build" fuzz_hal
corpus="$build/corpus"
rm -rf "$corpus" && mkdir -p "$corpus" && cp "$src"/tests/hal/fuzz_corpus/* "$corpus"/
cd "$build"
./fuzz_hal -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "$corpus"
echo "fuzz: no crash in ${seconds} s over $(ls "$corpus" | wc -l) corpus entries"
