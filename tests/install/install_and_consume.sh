#!/usr/bin/env bash
# install_and_consume.sh BUILD_DIR SOURCE_DIR WORK_DIR
# Installs the build into a fresh prefix, then uses only that prefix: the installed CLI,
# tasc-simcart and Python package, and an out-of-tree consumer project that compiles its
# own task with tasc_add_task() and runs it, plus the C example against tasc::c.
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
step() { echo "== $*"; }

step "install into $prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/tasc bin/tasc-simcart bin/tasc-taskc lib/cmake/tasc/tascConfig.cmake lib/cmake/tasc/TascTask.cmake \
         include/tasc/task_kernel.hpp include/tasc/tasc.h include/tasc/generated/rosta/rosta.hpp lib/libtasc_kernel.a \
         lib/python3/dist-packages/tasc/plotting.py share/tasc/templates/puma560.yaml; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed" >&2; exit 1; }
done
ls "$prefix"/lib/python3/dist-packages/tasc/_tasc*.so > /dev/null

step "the installed CLI and tasc-simcart"
"$prefix/bin/tasc" task list | grep -q '^rosta '
"$prefix/bin/tasc-simcart" --help > /dev/null
# Plots through the installed plotting.py (not the source tree's).
# (2 s is too short to converge: exit status 1 is expected, the plots are what counts.)
status=0
"$prefix/bin/tasc" run --fast --seconds 2 --rate 500 --out "$work/run" > "$work/run.log" || status=$?
tail -3 "$work/run.log"
[ $status -le 1 ] || { echo "FAIL: tasc run exit status $status" >&2; exit 1; }
grep -q "plots: $work/run/fig4_outputs.png" "$work/run.log"
[ -s "$work/run/fig4_outputs.png" ]

step "the installed cell files"
# can-cell.yaml names ../hal/rosta-sensors.yaml: the installed hardware file next to it.
"$prefix/bin/tasc" config check "$prefix/share/tasc/cells/can-cell.yaml" | tee "$work/cell.log"
grep -q "hal socketcan ($prefix/share/tasc/hal/rosta-sensors.yaml), 8 measurements bound" "$work/cell.log"
"$prefix/bin/tasc" config check "$prefix/share/tasc/cells/sim-cell.yaml" | grep -q ": ok (task rosta, 1000 Hz, hal sim"

step "the installed Python package"
PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 - "$prefix" <<'PY'
import sys, tasc
assert tasc.__file__.startswith(sys.argv[1]), tasc.__file__
t = tasc.Task("rosta")
assert t.evaluate(t.nominal_q, t.nominal_f, t.nominal_u)["L_f"].shape == (24, 24)
r = tasc.run("tripod_laser", seconds=6, rate=500)
print("python:", r)
assert r.converged
PY

step "an out-of-tree consumer"
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" -DTASC_EXAMPLE_C="$prefix/share/doc/tasc/examples/embed_kernel.c" \
      > "$work/consumer-configure.log"
cmake --build "$work/consumer" -j 2
grep -q "prefix/bin/tasc-taskc" "$work/consumer/build.ninja" || { echo "FAIL: the consumer did not use the installed tasc-taskc" >&2; exit 1; }
[ -s "$work/consumer/tasc_generated/press/press.hpp" ]
"$work/consumer/press_run"
"$work/consumer/embed_c" rosta 20 1000 | tail -1 | grep -q "^rosta: converged"
echo "install and consumer: OK"
