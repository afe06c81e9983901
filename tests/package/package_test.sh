#!/usr/bin/env bash
# package_test.sh STEP BUILD_DIR SOURCE_DIR WORK_DIR
#
# The Debian package (cmake/TascPackage.cmake), without installing it on this machine: the
# .deb is unpacked into a scratch root (dpkg -x) and run from there.
#   deb    cpack -G DEB in the build dir, its control fields (the runtime dependencies
#          dpkg-shlibdeps found), its files; unpacks it into WORK_DIR/root
#   tree   from the unpacked tree: tasc --version, tasc doctor, tasc run --fast --seconds 2
#          with plots by the installed plotting.py (the source tree's hidden from it), the
#          installed templates compile the shipped task, the Python module
#   unit   the installed tasc@.service: systemd-analyze verify, and its ExecStart command
#          line run from the tree on the shipped sim-cell.yaml
set -euo pipefail
step=$1 build=$2 src=$3 work=$4
root=$work/root
say() { echo "== $*"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# Runs "$@" with the source tree's bindings/python hidden (an empty tmpfs over it, in a
# private mount namespace): what the installed tasc plots with must then be the installed
# plotting.py. Without the rights for a mount namespace it runs as is, and says so loudly.
hide_source_python() {
  if [ "$(id -u)" -eq 0 ] && unshare -m --propagation private true 2>/dev/null; then
    unshare -m --propagation private bash -c 'mount -t tmpfs tasc-hidden "$0/bindings/python" && exec "${@}"' \
      "$src" "$@"
  else
    echo "### NOT CHECKED: the source tree's plotting.py could not be hidden (needs root and unshare -m);"
    echo "### the plots below may come from the source tree."
    "$@"
  fi
}

case $step in
deb)
  rm -rf "$work"
  mkdir -p "$work"
  say "cpack -G DEB (build dir $build)"
  cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/cpack" > "$work/cpack.log" 2>&1 ||
    { tail -30 "$work/cpack.log"; fail "cpack -G DEB failed (log: $work/cpack.log)"; }
  debs=("$work"/cpack/tasc_*.deb)
  [ ${#debs[@]} -eq 1 ] && [ -s "${debs[0]}" ] || fail "expected one tasc_*.deb in $work/cpack, got: ${debs[*]}"
  deb=${debs[0]}
  version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
  [ "$(basename "$deb")" = "tasc_${version}_$(dpkg --print-architecture).deb" ] || fail "package file name $(basename "$deb")"
  ls -l "$deb"
  dpkg-deb --info "$deb" | tee "$work/info.txt"
  depends=$(dpkg-deb --field "$deb" Depends)
  names=$(sed 's/ *([^)]*)//g; s/, */\n/g' <<<"$depends")  # one package name a line
  for lib in libc6 libstdc++6 libyaml-cpp0.7 libddsc0debian libsystemd0; do
    grep -qxF "$lib" <<<"$names" || fail "Depends does not name $lib: $depends"
  done
  recommends=$(dpkg-deb --field "$deb" Recommends)
  for p in python3-numpy python3-matplotlib; do
    grep -q "$p" <<<"$recommends" || fail "Recommends does not name $p: $recommends"
  done
  [ "$(dpkg-deb --field "$deb" Package)" = tasc ] && [ "$(dpkg-deb --field "$deb" Version)" = "$version" ] ||
    fail "Package/Version fields"
  dpkg-deb --contents "$deb" > "$work/contents.txt"
  for f in usr/bin/tasc usr/bin/tasc-simcart usr/bin/tasc-taskc usr/lib/systemd/system/tasc@.service \
           usr/share/tasc/templates/puma560.yaml usr/share/tasc/hal/socketcan.yaml \
           usr/lib/python3/dist-packages/tasc/plotting.py usr/share/doc/tasc/deploy.md \
           usr/lib/cmake/tasc/tascConfig.cmake; do
    grep -q " \./$f$" "$work/contents.txt" || fail "the package has no /$f"
  done
  ! grep -q " \./etc/" "$work/contents.txt" || fail "the package must not ship /etc (a cell's file is the operator's)"
  say "unpack into $root"
  dpkg -x "$deb" "$root"
  echo "package: OK"
  ;;

tree)
  tasc=$root/usr/bin/tasc
  [ -x "$tasc" ] || fail "no $tasc: the package.deb step did not run"
  say "tasc --version (installed: the build's version)"
  got=$("$tasc" --version) want=$("$build/bindings/cli/tasc" --version)
  echo "$got"
  [ "$got" = "$want" ] || fail "installed '$got', build '$want'"

  say "tasc doctor (exit status 0, 1 or 2: this machine's verdict; the table must be there)"
  status=0
  "$tasc" doctor --latency-seconds 0.2 --can tascnosuch0 > "$work/doctor.txt" 2>&1 || status=$?
  cat "$work/doctor.txt"
  [ "$status" -le 2 ] || fail "tasc doctor exit status $status"
  for row in kernel.preempt_rt rlimit.rtprio rlimit.memlock cpu.isolated can.tascnosuch0 latency; do
    grep -Eq "^(pass|warn|fail) +$row " "$work/doctor.txt" || fail "tasc doctor printed no '$row' row"
  done
  grep -Eq "^doctor: (pass|warn|fail)$" "$work/doctor.txt" || fail "tasc doctor printed no verdict"

  say "tasc run --fast --seconds 2, plotted by the installed plotting.py"
  status=0
  hide_source_python "$tasc" run --fast --seconds 2 --out "$work/run" > "$work/run.log" 2>&1 || status=$?
  cat "$work/run.log"
  # 2 s does not converge: exit status 1 is expected; the plots are what counts.
  [ "$status" -le 1 ] || fail "tasc run exit status $status"
  grep -q "^$want$" "$work/run.log" || fail "the run summary does not say the version '$want'"
  grep -q "plots: $work/run/fig4_outputs.png" "$work/run.log" || fail "no plots from the installed plotting.py"
  [ -s "$work/run/fig4_outputs.png" ] && [ -s "$work/run/fig5_cart.png" ] || fail "the plot files are missing"

  say "the installed templates: the shipped RoSta task compiles against them"
  mkdir -p "$work/tasks/rosta"
  ln -sfn "$root/usr/share/tasc/templates" "$work/tasks/templates"
  cp "$src/tasks/rosta/rosta.yaml" "$work/tasks/rosta/"
  "$root/usr/bin/tasc-taskc" "$work/tasks/rosta/rosta.yaml" --check

  say "the installed Python module"
  PYTHONPATH="$root/usr/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import sys, tasc; assert tasc.__file__.startswith(sys.argv[1]), tasc.__file__; tasc.Task('rosta'); print('python:', tasc.__file__)" \
    "$root"
  echo "installed tree: OK"
  ;;

unit)
  unit=$root/usr/lib/systemd/system/tasc@.service
  [ -f "$unit" ] || fail "no $unit: the package.deb step did not run"
  say "systemd-analyze verify (the installed unit, its /usr/bin/tasc the unpacked one; no systemd needs to run)"
  command -v systemd-analyze > /dev/null || fail "systemd-analyze not found (Debian package systemd)"
  # (--root would want a whole system in the scratch root: sysinit.target and the like.)
  mkdir -p "$work/units"
  sed "s|^ExecStart=/usr/bin/tasc |ExecStart=$root/usr/bin/tasc |" "$unit" > "$work/units/tasc@.service"
  cp "$work/units/tasc@.service" "$work/units/tasc@sim-cell.service"
  for u in "$work/units/tasc@.service" "$work/units/tasc@sim-cell.service"; do
    out=$(systemd-analyze verify --man=no "$u" 2>&1) || fail "systemd-analyze verify $u: $out"
    [ -z "$out" ] || fail "systemd-analyze verify $u complains: $out"
  done
  grep -q '^Restart=no$' "$unit" || fail "the unit must not restart on its own"
  for key in LimitRTPRIO=99 LimitMEMLOCK=infinity KillSignal=SIGTERM; do
    grep -q "^$key$" "$unit" || fail "the unit has no $key"
  done

  say "the unit's ExecStart, from the unpacked tree, on the shipped sim-cell.yaml"
  exec_start=$(sed -n 's/^ExecStart=//p' "$unit")
  echo "ExecStart=$exec_start"
  [ "$exec_start" = "/usr/bin/tasc run --config /etc/tasc/%i.yaml --yes" ] || fail "ExecStart is '$exec_start'"
  cell=$(find "$root/usr/share/tasc" -name sim-cell.yaml | head -1)
  [ -n "$cell" ] || fail "the package ships no sim-cell.yaml (the example cell configurations: docs/cell-config.md)"
  cmd=${exec_start//%i/sim-cell}
  cmd=${cmd//\/etc\/tasc\/sim-cell.yaml/$cell}
  cmd=${cmd/#\/usr\/bin\/tasc/$root/usr/bin/tasc}
  # As the unit runs it, only shorter (the file's seconds) and into this test's folder.
  read -r -a argv <<<"$cmd"
  echo "running: ${argv[*]} --seconds 2 --no-plots --out $work/unit-run"
  status=0
  (cd "$work" && "${argv[@]}" --seconds 2 --no-plots --out "$work/unit-run") > "$work/unit.log" 2>&1 || status=$?
  cat "$work/unit.log"
  [ "$status" -le 1 ] || fail "the unit's command line: exit status $status"
  [ -s "$work/unit-run/run.csv" ] || fail "the unit's command line wrote no time series"
  echo "unit: OK"
  ;;
*)
  fail "unknown step '$step' (deb, tree, unit)"
  ;;
esac
