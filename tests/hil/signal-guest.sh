#!/bin/sh
# Guest side of hil.stop_on_signal (busybox sh in the VM): `tasc-static run --hal` over vcan0
# against tasc-simcart, stopped by SIGTERM (docs/cli.md "Stopping"). Two runs:
#   1. without --yes, stdin not a terminal: the start move is refused before anything moves
#      (exit status 3, the message tells to pass --yes);
#   2. with --yes: simcart --record marks 'sigterm' 1 s into the real-time loop (its clock),
#      the script sends SIGTERM to tasc right after it sees the mark; tasc ramps the commands
#      to zero within --stop-ramp, runs the stop sequence and exits with status 4 (stopped by
#      request, stop sequence completed), its note naming SIGTERM. simcart checks the bus:
#      the targets ramped to zero (never growing, at zero no sooner than RAMP_MIN_MS after the
#      mark), then quick stop to every drive within STOP_DEADLINE_MS of the mark, disable
#      voltage, the NMT command, nothing after it, no EMCY 0x8130 in the 2.5 s after tasc exits.
# Usage: signal-guest.sh CONFIG STOP_RAMP_S RAMP_MIN_MS STOP_DEADLINE_MS [tasc run options...]
config=${1:?usage: signal-guest.sh CONFIG STOP_RAMP_S RAMP_MIN_MS STOP_DEADLINE_MS [tasc run options...]}
ramp=${2:?ramp (s)}
ramp_min=${3:?shortest ramp on the bus (ms)}
deadline=${4:?stop deadline (ms)}
shift 4
sock=/tmp/tasc-simcart.sock
rc=0

start_simcart() {
  rm -f "$sock"
  tasc-simcart-static --config "$config" --control "$sock" "$@" >/tmp/simcart.log 2>&1 &
  sim=$!
  i=0
  while [ ! -S "$sock" ]; do
    kill -0 $sim 2>/dev/null || { cat /tmp/simcart.log; echo "FAIL: tasc-simcart exited early"; exit 1; }
    i=$((i + 1))
    [ $i -le 100 ] || { echo "FAIL: no control socket within 10 s"; kill $sim; exit 1; }
    sleep 0.1
  done
}

echo "hil: ----- the start move without --yes, stdin not a terminal -----"
start_simcart
tasc-static run --task rosta --hal "$config" --no-plots --out /tmp/run0 "$@" </dev/null >/tmp/run0.txt 2>&1
trc=$?
cat /tmp/run0.txt
echo "hil: tasc run exit status $trc"
[ $trc -eq 3 ] && echo "PASS not confirmed: exit status 3" || { echo "FAIL not confirmed: exit status $trc, expected 3"; rc=1; }
for want in "stdin is not a terminal to confirm it: pass --yes" "run: the start move was not confirmed" "  total: 6 of 8 drives move"; do
  grep -q -- "$want" /tmp/run0.txt && echo "PASS not confirmed: '$want'" || { echo "FAIL not confirmed: no '$want'"; rc=1; }
done
kill -TERM $sim
wait $sim

echo "hil: ----- SIGTERM 1 s into the loop -----"
start_simcart --record --stop-deadline-ms "$deadline" --stop-ramp-ms "$ramp_min" --inject "mark sigterm@loop+1"
tasc-static run --task rosta --hal "$config" --yes --stop-ramp "$ramp" --no-plots --out /tmp/run "$@" >/tmp/run.txt 2>&1 &
tasc=$!
i=0
until grep -q "inject 'mark sigterm'" /tmp/simcart.log; do
  kill -0 $tasc 2>/dev/null || break
  i=$((i + 1))
  [ $i -le 6000 ] || break  # 120 s
  sleep 0.02
done
kill -TERM $tasc
wait $tasc
trc=$?
cat /tmp/run.txt
echo "hil: tasc run exit status $trc"
[ $trc -eq 4 ] && echo "PASS SIGTERM: exit status 4" || { echo "FAIL SIGTERM: exit status $trc, expected 4"; rc=1; }
grep -q "^  stopped by signal (SIGTERM) at t = [0-9.]* s: ramp to zero in " /tmp/run.txt &&
  echo "PASS SIGTERM: the note" || { echo "FAIL SIGTERM: no note 'stopped by signal (SIGTERM)'"; rc=1; }
sleep 2.5  # the drives consume the master heartbeat for 1 s: a drive left armed raises 0x8130 by now
kill -TERM $sim
wait $sim
src=$?
cat /tmp/simcart.log
echo "hil: tasc-simcart checks exit status $src"
[ $src -eq 0 ] || rc=1
echo "hil: signal-guest status $rc"
exit $rc
