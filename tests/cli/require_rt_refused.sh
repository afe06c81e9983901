#!/usr/bin/env bash
# require_rt_refused.sh TASC OUT: `tasc run --require-rt` without the rights to SCHED_FIFO and
# the memory lock (as root: dropped to uid/gid 65534 without capabilities by setpriv, with
# RLIMIT_RTPRIO and RLIMIT_MEMLOCK lowered by prlimit; as a user: the limits lowered) refuses
# to start: exit status 3, the message names what is missing and the fix, no cycle ran.
set -u
tasc=$1 out=$2
rm -rf "$out" && mkdir -p "$out" && chmod 777 "$out"
cmd=(prlimit --rtprio=0 --memlock=65536 -- "$tasc" run --require-rt --seconds 1 --no-plots --out "$out/run")
if [ "$(id -u)" -eq 0 ]; then
  cmd=(setpriv --reuid=65534 --regid=65534 --clear-groups --inh-caps=-all --bounding-set=-all "${cmd[@]}")
fi
"${cmd[@]}" >"$out/stdout.txt" 2>"$out/stderr.txt"
rc=$?
cat "$out/stdout.txt" "$out/stderr.txt"
echo "[exit status $rc]"
fail=0
[ $rc -eq 3 ] || { echo "FAIL: exit status $rc, expected 3 (did not start)"; fail=1; }
for want in '^tasc: run: --require-rt: not granted: SCHED_FIFO 80 \(Operation not permitted; allow it: RLIMIT_RTPRIO' 'RLIMIT_RTPRIO, e\.g\. LimitRTPRIO=99' \
  'the memory lock \(mlockall' 'RLIMIT_MEMLOCK unlimited, e\.g\. LimitMEMLOCK=infinity' '`tasc doctor` checks the set-up'; do
  grep -qE -- "$want" "$out/stderr.txt" || { echo "FAIL: stderr does not match: $want"; fail=1; }
done
if grep -q '^progress: ' "$out/stderr.txt" || [ -e "$out/run/run.csv" ]; then
  echo "FAIL: the loop ran"
  fail=1
fi
[ $fail -eq 0 ] && echo PASS
exit $fail
