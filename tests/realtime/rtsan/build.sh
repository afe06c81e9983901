#!/usr/bin/env bash
# build.sh SOURCE_DIR GENERATED_DIR BUILD_DIR
#
# Configures and builds tests/realtime/rtsan with clang++-19 and its RealtimeSanitizer
# runtime. Fails (never skips) when clang-19 or the runtime is missing.
set -u
if [ $# -ne 3 ]; then
  echo "usage: $0 SOURCE_DIR GENERATED_DIR BUILD_DIR" >&2
  exit 2
fi
src=$1 gen=$2 out=$3
cxx=$(command -v clang++-19) || {
  echo "FAIL: clang++-19 not found: the RealtimeSanitizer test needs the Debian packages clang-19 and" \
       "libclang-rt-19-dev (scripts/setup-debian installs them)" >&2
  exit 1
}
runtime=$("$cxx" -print-file-name=libclang_rt.rtsan-x86_64.a)
if [ ! -f "$runtime" ]; then
  echo "FAIL: the RealtimeSanitizer runtime libclang_rt.rtsan-x86_64.a is not installed for $cxx" \
       "(Debian package libclang-rt-19-dev; scripts/setup-debian installs it)" >&2
  exit 1
fi
echo "rtsan: $cxx, runtime $runtime"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$out/CMakeCache.txt" ]; then
  cmake -S "$src/tests/realtime/rtsan" -B "$out" "${generator[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
    -DTASC_SOURCE_DIR="$src" -DTASC_GENERATED_DIR="$gen" -DTASC_RTSAN_RUNTIME="$runtime" || exit 1
fi
cmake --build "$out" -j 2 || exit 1
