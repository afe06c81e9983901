#!/usr/bin/env bash
# run-vm.sh [OPTIONS] -- GUEST-COMMAND [ARGS...]
#
# Hardware-in-the-loop runner: boots Debian's own kernel under QEMU (TCG, no KVM needed)
# with a throw-away initramfs (static busybox, the CAN modules, the given static
# binaries), brings up vcan0, runs GUEST-COMMAND inside the VM and exits with its exit
# status. It FAILS LOUDLY: non-zero if anything is missing, the VM cannot start, the
# kernel panics, the result marker is missing or the timeout hits. It never skips.
#
# Options:
#   --bin PATH         copy PATH into the guest as /bin/<basename> (repeatable). ELF files
#                      must be statically linked; scripts (#!/bin/sh) are fine too.
#   --dyn-bin PATH     copy a dynamically linked ELF PATH into the guest as /bin/<basename>,
#                      with every shared library it loads (ldd on the host) and the program
#                      interpreter at their host paths (repeatable): e.g. a binary that needs
#                      Debian's Cyclone DDS, which has no static library.
#   --file SRC:DEST    copy SRC into the guest as DEST (absolute path, repeatable).
#   --timeout SECONDS  wall-clock limit for the VM (boot + command + poweroff), default 120.
#   --mem MB           guest memory, default 256.
#   --smp N            guest CPUs, default 2.
#   --modules LIST     extra kernel modules (comma separated, e.g. vxcan,can-bcm); their
#                      dependencies are added automatically. Always: can can-dev can-raw vcan.
#   --quiet            do not stream the guest console (it is still printed on failure).
#
# GUEST-COMMAND runs as root in /, argv exactly as given (use `sh -c '...'` or a --bin
# script for several processes). The guest prints "TASC-HIL-RESULT: <rc>" after it.
#
# Exit status: the guest command's status; 124 on timeout; 125 for every runner or VM
# failure (missing packages, download, VM did not start, panic, no result marker).
#
# Environment: TASC_HIL_CACHE (default ~/.cache/tasc-hil) holds the extracted kernel and
# CAN modules per Debian kernel package version; TASC_HIL_KEEP=1 keeps the work dir.
set -uo pipefail

prog=run-vm.sh
die() { echo "$prog: FAIL: $*" >&2; exit 125; }
note() { echo "$prog: $*" >&2; }

timeout_s=120
mem=256
smp=2
quiet=0
extra_modules=""
bins=()
dyn_bins=()
files=()
while [ $# -gt 0 ]; do
  case $1 in
    --bin) [ $# -ge 2 ] || die "--bin needs a path"; bins+=("$2"); shift 2 ;;
    --dyn-bin) [ $# -ge 2 ] || die "--dyn-bin needs a path"; dyn_bins+=("$2"); shift 2 ;;
    --file) [ $# -ge 2 ] || die "--file needs SRC:DEST"; files+=("$2"); shift 2 ;;
    --timeout) [ $# -ge 2 ] || die "--timeout needs seconds"; timeout_s=$2; shift 2 ;;
    --mem) [ $# -ge 2 ] || die "--mem needs MB"; mem=$2; shift 2 ;;
    --smp) [ $# -ge 2 ] || die "--smp needs a count"; smp=$2; shift 2 ;;
    --modules) [ $# -ge 2 ] || die "--modules needs a list"; extra_modules=$2; shift 2 ;;
    --quiet) quiet=1; shift ;;
    --) shift; break ;;
    -h|--help) sed -n '2,/^set -uo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (the guest command goes after --)" ;;
  esac
done
[ $# -ge 1 ] || die "missing '-- GUEST-COMMAND'"
[[ $timeout_s =~ ^[0-9]+$ ]] && [ "$timeout_s" -gt 0 ] || die "--timeout must be a positive integer"

# ----- inputs (checked before anything is installed or booted) ------------------------------
check_static() {
  local f=$1
  if [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = '177ELF' ]; then
    readelf -l "$f" 2>/dev/null | grep -q "Requesting program interpreter" &&
      die "$f is dynamically linked; the guest has no libc (link it with -static)"
  fi
  return 0
}
for b in ${bins[@]+"${bins[@]}"}; do
  [ -f "$b" ] || die "--bin $b: no such file"
  check_static "$b"
done
# The shared libraries of a --dyn-bin: every absolute path ldd resolves, and the interpreter.
dyn_libs() {
  local f=$1 out
  out=$(ldd "$f" 2>&1) || die "--dyn-bin $f: ldd failed: $out"
  grep -q "not found" <<<"$out" && die "--dyn-bin $f: a library is missing on the host: $(grep 'not found' <<<"$out" | head -1)"
  sed -n 's/^.*=> \(\/[^ ]*\) (0x.*$/\1/p; s/^[[:space:]]*\(\/[^ ]*\) (0x.*$/\1/p' <<<"$out" | sort -u
}
for b in ${dyn_bins[@]+"${dyn_bins[@]}"}; do
  [ -f "$b" ] || die "--dyn-bin $b: no such file"
  readelf -l "$b" 2>/dev/null | grep -q "Requesting program interpreter" ||
    die "--dyn-bin $b is not a dynamically linked ELF (use --bin)"
  command -v ldd >/dev/null || die "'ldd' not found (package libc-bin)"
done
for spec in ${files[@]+"${files[@]}"}; do
  src=${spec%%:*}; dest=${spec#*:}
  [ "$src" != "$spec" ] && [ "${dest#/}" != "$dest" ] || die "--file $spec: expected SRC:/absolute/DEST"
  [ -f "$src" ] || die "--file $spec: no such file $src"
  check_static "$src"
done

cache_root="${TASC_HIL_CACHE:-${HOME:-/root}/.cache/tasc-hil}"
mkdir -p "$cache_root" || die "cannot create cache dir $cache_root"
lock="$cache_root/.lock"

# ----- host packages -----------------------------------------------------------------------
need_pkgs=(qemu-system-x86 busybox-static xz-utils kmod)
missing=()
for p in "${need_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" -eq 0 ] || die "missing packages ${missing[*]} and not root; run: sudo apt-get install ${missing[*]}"
  note "installing ${missing[*]}"
  (
    flock 9
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"
  ) 9>"$lock" >&2 || die "apt-get install ${missing[*]} failed"
fi
for tool in qemu-system-x86_64 modinfo xz readelf flock timeout; do
  command -v "$tool" >/dev/null || die "'$tool' not found"
done
busybox=/bin/busybox
[ -x $busybox ] || die "$busybox missing (package busybox-static)"
readelf -l $busybox 2>/dev/null | grep -q "Requesting program interpreter" &&
  die "$busybox is dynamically linked; install busybox-static"

# ----- kernel + CAN modules, cached per Debian kernel package version -----------------------
# One apt-cache call (each costs ~2 s here): the metapackage's "Depends: linux-image-X (= V)".
kernel_pkg() {
  apt-cache show --no-all-versions linux-image-amd64 2>/dev/null |
    sed -n 's/^Depends: .*\(linux-image-[0-9][^ ,]*\) (= \([^)]*\)).*$/\1 \2/p' | head -1
}
read -r pkg ver <<<"$(kernel_pkg)"
if [ -z "${pkg:-}" ] && [ "$(id -u)" -eq 0 ]; then
  (flock 9; apt-get update -qq) 9>"$lock" >&2
  read -r pkg ver <<<"$(kernel_pkg)"
fi
if [ -n "${pkg:-}" ] && [ -z "${ver:-}" ]; then
  ver=$(apt-cache show --no-all-versions "$pkg" 2>/dev/null | sed -n 's/^Version: //p' | head -1)
fi
if [ -n "${pkg:-}" ] && [ -n "${ver:-}" ]; then
  kdir="$cache_root/${pkg}_${ver}"
else
  # apt knows no kernel package (no lists, no network): fall back to the newest cache entry.
  kdir=$(ls -d "$cache_root"/linux-image-*_* 2>/dev/null | sort -V | tail -1)
  [ -n "$kdir" ] && [ -f "$kdir/complete" ] ||
    die "cannot resolve the package linux-image-amd64 depends on (apt-cache depends linux-image-amd64) and nothing cached in $cache_root"
  note "apt cannot resolve linux-image-amd64; using cached $(basename "$kdir")"
fi

if [ ! -f "$kdir/complete" ]; then
  (
    flock 9
    [ -f "$kdir/complete" ] && exit 0
    set -e
    tmp=$(mktemp -d "$cache_root/.dl.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    note "downloading $pkg $ver (once; cached in $kdir)"
    (cd "$tmp" && apt-get download -q -o APT::Sandbox::User=root "$pkg=$ver") >&2
    deb=$(ls "$tmp"/*.deb)
    note "$(basename "$deb"): $(du -h "$deb" | cut -f1)"
    mkdir "$tmp/x"
    dpkg-deb --fsys-tarfile "$deb" |
      tar -x -C "$tmp/x" --wildcards --no-anchored 'boot/vmlinuz-*' '*/kernel/net/can/*' '*/kernel/drivers/net/can/*'
    rm -f "$deb"
    rm -rf "$kdir"; mkdir -p "$kdir/modules"
    cp "$tmp"/x/boot/vmlinuz-* "$kdir/vmlinuz"
    basename "$tmp"/x/boot/vmlinuz-* | sed 's/^vmlinuz-//' >"$kdir/release"
    # Flat directory of uncompressed modules (busybox insmod does not read .ko.xz/.zst).
    find "$tmp/x" -name '*.ko*' -print0 | while IFS= read -r -d '' m; do
      b=$(basename "$m")
      case $b in
        *.ko) cp "$m" "$kdir/modules/$b" ;;
        *.ko.xz) xz -dc "$m" >"$kdir/modules/${b%.xz}" ;;
        *.ko.zst) zstd -qdc "$m" >"$kdir/modules/${b%.zst}" ;;
        *.ko.gz) gzip -dc "$m" >"$kdir/modules/${b%.gz}" ;;
      esac
    done
    ls "$kdir/modules"/can.ko "$kdir/modules"/vcan.ko >/dev/null
    touch "$kdir/complete"
  ) 9>"$lock" || die "could not download/extract the kernel package $pkg $ver"
fi
release=$(cat "$kdir/release")

# Modules in dependency order (from each .ko's modinfo depends=).
mod_file() {
  local n=$1 c
  for c in "$n" "${n//_/-}" "${n//-/_}"; do
    [ -f "$kdir/modules/$c.ko" ] && { echo "$kdir/modules/$c.ko"; return 0; }
  done
  return 1
}
ordered=()
declare -A seen=()
add_mod() {
  local f d
  f=$(mod_file "$1") || die "kernel module '$1' not in $kdir/modules (only net/can and drivers/net/can are extracted)"
  [ -n "${seen[$f]:-}" ] && return 0
  seen[$f]=1
  for d in $(modinfo -F depends "$f" | tr ',' ' '); do add_mod "$d"; done
  ordered+=("$f")
}
IFS=',' read -r -a wanted <<<"can,can-dev,can-raw,vcan${extra_modules:+,$extra_modules}"
for m in "${wanted[@]}"; do [ -n "$m" ] && add_mod "$m"; done

# ----- initramfs ------------------------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/tasc-hil.XXXXXX") || die "mktemp failed"
cleanup() {
  if [ "${TASC_HIL_KEEP:-0}" = 1 ]; then note "work dir kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
trap 'exit 125' INT TERM
root="$work/root"
mkdir -p "$root"/{bin,sbin,dev,proc,sys,tmp,run,etc,hil/modules,usr/bin,usr/sbin}
cp $busybox "$root/bin/busybox"
for f in "${ordered[@]}"; do
  cp "$f" "$root/hil/modules/"
  echo "/hil/modules/$(basename "$f")" >>"$root/hil/modules.order"
done

for b in ${bins[@]+"${bins[@]}"}; do
  cp "$b" "$root/bin/$(basename "$b")" && chmod 755 "$root/bin/$(basename "$b")" || die "copying $b"
done
# Shared libraries keep their host paths (".." folded, symlinks not resolved) in a merged-/usr
# layout like Debian 12's (/lib and /lib64 are links into /usr), so the loader, its default
# directories and every RUNPATH find them as on the host.
if [ ${#dyn_bins[@]} -gt 0 ]; then
  mkdir -p "$root/usr/lib" "$root/usr/lib64" && ln -s usr/lib "$root/lib" && ln -s usr/lib64 "$root/lib64" ||
    die "creating the guest's /lib"
fi
for b in ${dyn_bins[@]+"${dyn_bins[@]}"}; do
  cp "$b" "$root/bin/$(basename "$b")" && chmod 755 "$root/bin/$(basename "$b")" || die "copying $b"
  for lib in $(dyn_libs "$b"); do
    lib=$(realpath -s "$lib")
    [ -e "$root$lib" ] && continue
    mkdir -p "$root$(dirname "$lib")" && cp -L "$lib" "$root$lib" || die "copying $lib (for $b)"
  done
done
for spec in ${files[@]+"${files[@]}"}; do
  src=${spec%%:*}; dest=${spec#*:}
  mkdir -p "$root$(dirname "$dest")" && cp -p "$src" "$root$dest" || die "copying $src"
done

# The guest command, argv quoted for sh.
q() { printf "'%s'" "$(printf '%s' "$1" | sed "s/'/'\\\\''/g")"; }
{
  echo "#!/bin/sh"
  printf 'exec'
  for a in "$@"; do printf ' %s' "$(q "$a")"; done
  echo
} >"$root/hil/cmd"
chmod 755 "$root/hil/cmd"

cat >"$root/init" <<'EOF'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin:/sbin:/usr/bin:/usr/sbin HOME=/root
fail() { echo "TASC-HIL-SETUP-FAILED: $*"; echo "TASC-HIL-RESULT: 125"; poweroff -f; sleep 10; }
mount -t proc proc /proc || fail "mount proc"
mount -t sysfs sysfs /sys || fail "mount sysfs"
mount -t devtmpfs devtmpfs /dev || fail "mount devtmpfs"
mount -t tmpfs tmpfs /tmp
mount -t tmpfs tmpfs /run
for m in $(cat /hil/modules.order); do insmod "$m" || fail "insmod $m"; done
ip link set lo up
ip link add dev vcan0 type vcan || fail "ip link add dev vcan0 type vcan"
ip link set up vcan0 || fail "ip link set up vcan0"
# From here on the kernel prints only emergencies (a panic) on the console: a warning of a
# vCPU starved by a loaded host (e.g. an RCU stall report) must not land inside the
# command's output or the result marker, which the host matches line by line.
dmesg -n 1
echo "TASC-HIL-READY: $(uname -r), $(grep -c ^processor /proc/cpuinfo) cpu, uptime $(cut -d' ' -f1 /proc/uptime) s"
cd /
/hil/cmd </dev/null
rc=$?
echo
echo "TASC-HIL-RESULT: $rc"
sync
poweroff -f
sleep 10
EOF
chmod 755 "$root/init"

initrd="$work/initrd.gz"
(cd "$root" && find . | LC_ALL=C sort | busybox cpio -o -H newc -R 0:0 2>/dev/null | gzip -1) >"$initrd" ||
  die "building the initramfs failed"

# ----- boot -----------------------------------------------------------------------------------
log="$work/console.log"
note "booting $release (qemu TCG, ${smp} cpu, ${mem} MB, timeout ${timeout_s} s, host load $(cut -d" " -f1-3 /proc/loadavg) on $(nproc) cores): $*"
t0=$(date +%s.%N)
qemu_args=(
  -accel tcg -cpu max -smp "$smp" -m "$mem"
  -kernel "$kdir/vmlinuz" -initrd "$initrd"
  -append "console=ttyS0 quiet panic=-1 oops=panic"
  -display none -monitor none -serial stdio -nodefaults -no-reboot
)
if [ $quiet = 1 ]; then
  timeout -k 5 "$timeout_s" qemu-system-x86_64 "${qemu_args[@]}" </dev/null >"$log" 2>&1
  qrc=$?
else
  timeout -k 5 "$timeout_s" qemu-system-x86_64 "${qemu_args[@]}" </dev/null 2>&1 |
    tr -d '\r' | tee "$log"
  qrc=${PIPESTATUS[0]}
fi
t1=$(date +%s.%N)
elapsed=$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", b-a}')
tr -d '\r' <"$log" >"$log.txt"

show_log() { [ $quiet = 1 ] && { echo "----- guest console -----"; cat "$log.txt"; echo "-------------------------"; } >&2; }
if [ $qrc -eq 124 ] || [ $qrc -eq 137 ]; then
  show_log
  echo "$prog: FAIL: timed out after $timeout_s s (qemu killed)" >&2
  exit 124
fi
if grep -q "Kernel panic" "$log.txt"; then
  show_log
  die "guest kernel panic (after ${elapsed} s)"
fi
[ $qrc -eq 0 ] || { show_log; die "qemu exited with status $qrc after ${elapsed} s"; }
if grep -q "^TASC-HIL-SETUP-FAILED" "$log.txt"; then
  show_log
  die "guest setup failed: $(sed -n 's/^TASC-HIL-SETUP-FAILED: //p' "$log.txt" | head -1)"
fi
result=$(sed -n 's/^.*TASC-HIL-RESULT: \([0-9]\{1,3\}\)$/\1/p' "$log.txt" | tail -1)
if [ -z "$result" ]; then
  show_log
  die "no 'TASC-HIL-RESULT' marker in the guest console (after ${elapsed} s): the guest command or init died"
fi
[ "$result" -eq 0 ] || show_log
note "guest exit status $result, VM wall time ${elapsed} s, host load $(cut -d" " -f1-3 /proc/loadavg)"
exit "$result"
