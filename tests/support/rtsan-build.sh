#!/usr/bin/env bash
# rtsan-build.sh PROJECT_DIR BUILD_DIR [CMAKE_ARGS...]
#
# Configures and builds a RealtimeSanitizer sub-project (tests/realtime/rtsan,
# tests/dds/rtsan) with clang++-19 / clang-19 and passes it the runtime
# libclang_rt.rtsan-x86_64.a as TASC_RTSAN_RUNTIME, plus CMAKE_ARGS (e.g.
# -DTASC_SOURCE_DIR=...). Fails (never skips) when clang-19 or the runtime is missing.
set -u
if [ $# -lt 2 ]; then
  echo "usage: $0 PROJECT_DIR BUILD_DIR [CMAKE_ARGS...]" >&2
  exit 2
fi
project=$1 out=$2
shift 2
cxx=$(command -v clang++-19) || {
  echo "FAIL: clang++-19 not found: the RealtimeSanitizer tests need the Debian packages clang-19 and" \
       "libclang-rt-19-dev (scripts/setup-debian installs them)" >&2
  exit 1
}
runtime=$("$cxx" -print-file-name=libclang_rt.rtsan-x86_64.a)
if [ ! -f "$runtime" ]; then
  echo "FAIL: the RealtimeSanitizer runtime libclang_rt.rtsan-x86_64.a is not installed for $cxx" \
       "(Debian package libclang-rt-19-dev; scripts/setup-debian installs it)" >&2
  exit 1
fi
echo "rtsan: $cxx, runtime $runtime, project $project"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$out/CMakeCache.txt" ]; then
  cmake -S "$project" -B "$out" "${generator[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
    -DCMAKE_C_COMPILER="$(command -v clang-19 || command -v cc)" -DTASC_RTSAN_RUNTIME="$runtime" "$@" || exit 1
fi
cmake --build "$out" -j 2 || exit 1
