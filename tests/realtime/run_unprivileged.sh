#!/usr/bin/env bash
# run_unprivileged.sh TASC
#
# `tasc run` without real-time rights: as root, drops to uid/gid 65534 with no capabilities
# (setpriv); as a normal user, runs as is. The run must succeed anyway, say exactly once on
# stderr what was not granted (SCHED_FIFO at least), and report it in its timing block; with
# --log-level error the warning is not printed.
set -u
tasc=$1
out=$(mktemp -d /tmp/tasc-rt-unpriv-XXXXXX)
chmod 777 "$out"
cmd=("$tasc" run --no-plots --out "$out")
if [ "$(id -u)" -eq 0 ]; then
  cmd=(setpriv --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all --bounding-set=-all "${cmd[@]}")
fi
"${cmd[@]}" --seconds 4 >"$out/stdout.txt" 2>"$out/stderr.txt"
status=$?
cat "$out/stdout.txt" "$out/stderr.txt"
warnings=$(grep -c "^tasc: warning: running without part of the real-time set-up" "$out/stderr.txt")
fifo_denied=$(grep -c "SCHED_FIFO 80: NOT granted" "$out/stderr.txt")
reported=$(grep -c "^real-time set-up: SCHED_FIFO 80: NOT granted" "$out/stdout.txt")
"${cmd[@]}" --seconds 0.5 --log-level error >/dev/null 2>"$out/stderr-error.txt"
quiet_status=$?
quiet=$(grep -c "running without part of the real-time set-up" "$out/stderr-error.txt")
rm -rf "$out"
echo "[exit status $status; $warnings warning line(s) on stderr]"
fail=0
if [ "$status" -ne 0 ]; then echo "FAIL: tasc run failed without the rights" >&2; fail=1; fi
if [ "$warnings" -ne 1 ]; then echo "FAIL: expected exactly one line saying what was not granted" >&2; fail=1; fi
if [ "$fifo_denied" -ne 1 ]; then echo "FAIL: the warning does not name SCHED_FIFO as not granted" >&2; fail=1; fi
if [ "$quiet_status" -gt 1 ] || [ "$quiet" -ne 0 ]; then  # 0.5 s: 1 = not converged, fine
  echo "FAIL: --log-level error: exit status $quiet_status, $quiet warning line(s)" >&2; fail=1
fi
if [ "$reported" -ne 1 ]; then echo "FAIL: the timing block does not report SCHED_FIFO as not granted" >&2; fail=1; fi
exit $fail
