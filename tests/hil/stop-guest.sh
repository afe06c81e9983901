#!/bin/sh
# Guest side of hil.canopen_fault_exit (busybox sh in the VM): the stop sequence of
# `tasc-static run --hal` over vcan0 against tasc-simcart, which records the bus and checks
# it (issue 11). Three runs, each with a fresh simcart:
#   1. EMCY 0x2310 from node 3, 1 s into the start move;
#   2. node 4's heartbeat stops 1 s into the start move;
#   3. EMCY 0x3210 from node 5, 1 s into the real-time loop.
# For each: quick stop to every drive within STOP_DEADLINE_MS of the fault (for the
# heartbeat, after the master's consumer time), then disable voltage to every drive, then
# the NMT command of canopen.on_exit_nmt, nothing after it, and no EMCY 0x8130 (heartbeat
# lost) from any drive in the 2.5 s after tasc exits (the drives watch the master for 1 s).
# Every run checks the master heartbeat's period (median within 3 %); run 3 also the largest
# SYNC gap in the 2 s before the loop's first command (the handover from the start move)
# against MAX_SYNC_GAP_MS.
# Usage: stop-guest.sh CONFIG STOP_DEADLINE_MS MAX_SYNC_GAP_MS [tasc run options...]
config=${1:?usage: stop-guest.sh CONFIG STOP_DEADLINE_MS MAX_SYNC_GAP_MS [tasc run options...]}
deadline=${2:?stop deadline (ms)}
gap=${3:?largest SYNC gap (ms)}
shift 3
sock=/tmp/tasc-simcart.sock
rc=0

# scenario NAME INJECTION EXPECTED-ERROR [simcart options...]
scenario() {
  name=$1 inject=$2 expect=$3
  shift 3
  echo "hil: ----- $name: --inject '$inject' -----"
  rm -f "$sock"
  tasc-simcart-static --config "$config" --control "$sock" --record --stop-deadline-ms "$deadline" \
    --inject "$inject" "$@" >/tmp/simcart.log 2>&1 &
  sim=$!
  i=0
  while [ ! -S "$sock" ]; do
    kill -0 $sim 2>/dev/null || { cat /tmp/simcart.log; echo "FAIL $name: tasc-simcart exited early"; rc=1; return; }
    i=$((i + 1))
    [ $i -le 100 ] || { echo "FAIL $name: no control socket within 10 s"; kill $sim; rc=1; return; }
    sleep 0.1
  done
  # shellcheck disable=SC2086
  tasc-static run --task rosta --hal "$config" --yes --no-plots --out /tmp/run $run_opts >/tmp/run.txt 2>&1
  trc=$?
  cat /tmp/run.txt
  echo "hil: tasc run exit status $trc"
  if grep -q -- "$expect" /tmp/run.txt; then
    echo "PASS $name: tasc run reported '$expect'"
  else
    echo "FAIL $name: tasc run did not report '$expect'"
    rc=1
  fi
  sleep 2.5  # the drives consume the master heartbeat for 1 s: a drive left armed raises 0x8130 by now
  kill -TERM $sim
  wait $sim
  src=$?
  cat /tmp/simcart.log
  echo "hil: tasc-simcart checks exit status $src"
  [ $src -eq 0 ] || rc=1
}

run_opts="$*"  # plain words (no quoting needed for tasc run's options here)
scenario "start move EMCY" "fault 3 0x2310@move+1" "moving to the start pose: move: canopen: emergency, node 3, code 0x2310"
scenario "start move heartbeat" "heartbeat-stop 4@move+1" "moving to the start pose: move: canopen: heartbeat lost, node 4"
scenario "loop EMCY" "fault 5 0x3210@loop+1" "emergency, node 5, code 0x3210" --max-sync-gap-ms "$gap"
echo "hil: stop-guest status $rc"
exit $rc
