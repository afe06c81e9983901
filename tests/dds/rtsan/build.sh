#!/usr/bin/env bash
# build.sh SOURCE_DIR BUILD_DIR
#
# Configures and builds tests/dds/rtsan with clang++-19 and its RealtimeSanitizer runtime.
# Fails (never skips) when clang-19 or the runtime is missing.
set -u
if [ $# -ne 2 ]; then
  echo "usage: $0 SOURCE_DIR BUILD_DIR" >&2
  exit 2
fi
src=$1 out=$2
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
  cmake -S "$src/tests/dds/rtsan" -B "$out" "${generator[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
    -DCMAKE_C_COMPILER="$(command -v clang-19 || command -v cc)" \
    -DTASC_SOURCE_DIR="$src" -DTASC_RTSAN_RUNTIME="$runtime" || exit 1
fi
cmake --build "$out" -j 2 || exit 1
