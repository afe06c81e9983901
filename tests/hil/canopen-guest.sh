#!/bin/sh
# Guest side of hil.canopen (runs inside the VM, busybox sh): tasc-simcart (8 simulated
# CiA 402 drives) in the background on vcan0, then the master-side client
# tasc-canopen-hil against it. Exit status: the client's, or non-zero if simcart died.
# Usage: canopen-guest.sh CONFIG [tasc-canopen-hil options...]
config=${1:?usage: canopen-guest.sh CONFIG [client options...]}
shift
sock=/tmp/tasc-simcart.sock

tasc-simcart-static --config "$config" --control "$sock" &
sim=$!
# simcart is up once its control socket exists (at most 10 s).
i=0
while [ ! -S "$sock" ]; do
  kill -0 $sim 2>/dev/null || { wait $sim; echo "FAIL: tasc-simcart exited early with status $?"; exit 1; }
  i=$((i + 1))
  [ $i -le 100 ] || { echo "FAIL: tasc-simcart control socket $sock did not appear within 10 s"; kill $sim; exit 1; }
  sleep 0.1
done
echo "hil: tasc-simcart running (pid $sim)"

tasc-canopen-hil-static --config "$config" --control "$sock" "$@"
rc=$?
echo "hil: tasc-canopen-hil exit status $rc"

if kill -0 $sim 2>/dev/null; then
  kill -TERM $sim
  wait $sim
  src=$?
  echo "hil: tasc-simcart stopped (status $src)"
else
  wait $sim
  src=$?
  echo "FAIL: tasc-simcart died during the test (status $src)"
  [ $rc -ne 0 ] || rc=1
fi
exit $rc
