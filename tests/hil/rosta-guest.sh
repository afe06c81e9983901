#!/bin/sh
# Guest side of hil.rosta_over_can (busybox sh in the VM): tasc-simcart (the 8 CiA 402
# drives) in the background on vcan0 and the kernel process `tasc-static run --hal` as a
# second process: RoSta's closed loop over CAN. Checks that the task converged and that
# the positions really crossed the bus: simcart's final drive positions equal the kernel's
# last readings within 2 encoder counts of each drive.
# Usage: rosta-guest.sh CONFIG [tasc run options...]
config=${1:?usage: rosta-guest.sh CONFIG [tasc run options...]}
shift
sock=/tmp/tasc-simcart.sock

tasc-simcart-static --config "$config" --control "$sock" >/tmp/simcart.log 2>&1 &
sim=$!
i=0
while [ ! -S "$sock" ]; do
  kill -0 $sim 2>/dev/null || { cat /tmp/simcart.log; echo "FAIL: tasc-simcart exited early"; exit 1; }
  i=$((i + 1))
  [ $i -le 100 ] || { echo "FAIL: tasc-simcart control socket $sock did not appear within 10 s"; kill $sim; exit 1; }
  sleep 0.1
done
echo "hil: tasc-simcart running (pid $sim)"

tasc-static run --task rosta --hal "$config" --yes --no-plots --out /tmp/run "$@" >/tmp/run.txt 2>&1
rc=$?
cat /tmp/run.txt
echo "hil: tasc run exit status $rc"

if kill -0 $sim 2>/dev/null; then
  kill -TERM $sim
  wait $sim
  echo "hil: tasc-simcart stopped (status $?)"
else
  echo "FAIL: tasc-simcart died during the run"
  rc=1
fi
cat /tmp/simcart.log

# The kernel's last drive readings (rad, over the bus) against simcart's own positions.
kernel=$(sed -n 's/^hardware: socketcan .*, last drive positions (rad)://p' /tmp/run.txt)
[ -n "$kernel" ] || { echo "FAIL: no 'hardware: socketcan ... last drive positions' line from tasc run"; exit 1; }
sed -n 's/^tasc-simcart: final node \([0-9]*\) position \([-0-9.e+]*\) rad (\([0-9.e+]*\) counts\/rad)$/\2 \3/p' \
  /tmp/simcart.log >/tmp/simcart.pos
echo "$kernel" | tr ' ' '\n' | sed '/^$/d' >/tmp/kernel.pos
[ "$(wc -l </tmp/kernel.pos)" -eq "$(wc -l </tmp/simcart.pos)" ] && [ "$(wc -l </tmp/kernel.pos)" -gt 0 ] ||
  { echo "FAIL: $(wc -l </tmp/kernel.pos) kernel positions, $(wc -l </tmp/simcart.pos) simcart positions"; exit 1; }
paste /tmp/kernel.pos /tmp/simcart.pos | awk '
  { d = $1 - $2; if (d < 0) d = -d; c = d * $3; far = $2 < 0 ? -$2 : $2;
    printf "drive %d: kernel %.6f rad, simcart %.6f rad, %.2f counts apart\n", NR, $1, $2, c;
    if (c > 2) bad++; if (far > 1e-3) moved++ }
  END { if (bad) { print "FAIL positions over the bus: " bad " drive(s) more than 2 counts apart"; exit 1 }
        if (moved < 6) { print "FAIL positions over the bus: only " moved + 0 " drive(s) away from 0"; exit 1 }
        print "PASS positions over the bus: every drive within 2 counts of the kernel'"'"'s reading, " moved " moved" }' ||
  rc=1
grep -q '^rosta: converged' /tmp/run.txt && echo "PASS rosta converged over CAN" ||
  { echo "FAIL rosta did not converge over CAN"; rc=1; }
exit $rc
