#!/usr/bin/env bash
# Builds the task compiler's fuzz target with clang++-19 (libFuzzer + ASan + UBSan), runs it
# once over each big reproducer of issue 11 (generated here: megabyte files stay out of the
# repository), then fuzzes for a fixed time over a copy of tests/fuzz_taskc/corpus.
# usage: run_fuzz.sh <source dir> <build dir> <seconds>
set -euo pipefail
src=$1 build=$2 seconds=$3
cxx=$(command -v clang++-19 || true)
if [ -z "$cxx" ]; then
  echo "FAIL: clang++-19 not found; install clang-19 and libclang-rt-19-dev (scripts/setup-debian)" >&2
  exit 1
fi
cmake -S "$src/tests/fuzz_taskc/project" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTASC_SOURCE_DIR="$src" >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
ninja -C "$build" -j 2 fuzz_taskc

# The big reproducers: good/minimal.yaml with one output whose expression is generated.
big="$build/big"
rm -rf "$big" && mkdir -p "$big"
head=$(sed '/^outputs:/,$d' "$src/tests/task_files/good/minimal.yaml")
chars() { head -c "$2" /dev/zero | tr '\0' "$1"; }                      # chars C N
times() { local out=$1 n=$(($2 * ${#1})); while [ "${#out}" -lt "$n" ]; do out="$out$out"; done; echo "${out:0:$n}"; }  # S N
output() { printf '%s\noutputs:\n  - name: y\n    expr: "%s"\n' "$head" "$2" >"$big/$1.yaml"; }
output parens_20000 "$(chars '(' 20000)tool.x$(chars ')' 20000)"
output minus_100000 "$(chars '-' 100000)tool.x"
output sin_50000 "$(times 'sin(' 50000)tool.x$(chars ')' 50000)"
output sin_2000 "$(times 'sin(' 2000)tool.x$(chars ')' 2000)"
output power_60000 "2$(times '^2' 59999)"
output sum_20000 "tool.x$(times '+tool.x' 19999)"
output sum_1mb "tool.x$(times '+tool.x' 142857)"
output product_1mb "tool.x$(times '*tool.x' 142857)"
output sines_3000 "sin(tool.x)$(times '*sin(tool.x)' 2999)"
cd "$build"
./fuzz_taskc -timeout=300 -rss_limit_mb=4096 "$big"/*.yaml
corpus="$build/corpus"
rm -rf "$corpus" && mkdir -p "$corpus" && cp "$src"/tests/fuzz_taskc/corpus/* "$corpus"/
# A fixed seed: the same mutations every run (CI judges this binary, not the luck of a
# draw); a generous per-input timeout: a loaded 2-core machine runs ASan code slowly.
./fuzz_taskc -seed=1 -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 -print_final_stats=1 "$corpus"
echo "fuzz: no crash over $(ls "$big" | wc -l) big reproducers and ${seconds} s over $(ls "$corpus" | wc -l) corpus entries"
