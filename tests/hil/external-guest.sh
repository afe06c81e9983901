#!/bin/sh
# Guest side of hil.rosta_external (busybox sh in the VM; `tasc` dynamically linked, its
# libraries and Cyclone DDS copied in by run-vm.sh --dyn-bin): RoSta closed with EVERY
# measurement from outside the kernel process. `tasc simcart` plays the 8 CiA 402 drives, the
# F/T sensor (node 20) and the laser (node 21) as CANopen nodes on vcan0, computed from the
# drives' positions and the true world, and the vision process publishing the camera features
# over DDS on the guest's loopback (30 Hz, 40 ms latency); `tasc run --hal` is the kernel.
#
#   1. convergence: the task converges, every measurement bound to its external sensor, frames
#      of the vision process arrived;
#   2. a fault per sensor kind in the loop, each reaction within its deadline (loop time of the
#      kernel's summary against simcart's injection time, both CLOCK_MONOTONIC of the guest):
#      laser heartbeat lost (on_loss: invalid) -> d.range invalid within heartbeat_consumer +
#      slack, valid again after; camera stamps stale -> b.u invalid within max_age + slack,
#      valid again; F/T value out of range -> a.force_z invalid within one period + slack;
#      laser frozen -> d.range invalid within freeze_ms + slack; F/T heartbeat lost (on_loss:
#      fault) -> quick stop to every drive within heartbeat_consumer + slack (simcart --record);
#   3. the F/T heartbeat lost during the start move: the start move stops, quick stop in time.
# Usage: external-guest.sh CONFIG SLACK_MS [tasc run options...]
config=${1:?usage: external-guest.sh CONFIG SLACK_MS [tasc run options...]}
slack=${2:?usage: external-guest.sh CONFIG SLACK_MS [tasc run options...]}
shift 2
sock=/tmp/tasc-simcart.sock
period=20  # ms, the SYNC period of the configuration (50 Hz)
rc=0
fail() { echo "FAIL $*"; rc=1; }

# simcart LOG [options...]: tasc simcart in the background, until its control socket is there.
simcart() {
  log=$1
  shift
  rm -f "$sock"
  tasc simcart --config "$config" --task rosta --control "$sock" --noise 0.05 "$@" >"$log" 2>&1 &
  sim=$!
  i=0
  while [ ! -S "$sock" ]; do
    kill -0 $sim 2>/dev/null || { cat "$log"; echo "FAIL: tasc simcart exited early"; exit 1; }
    i=$((i + 1))
    [ $i -le 200 ] || { cat "$log"; echo "FAIL: no control socket $sock within 20 s"; kill $sim; exit 1; }
    sleep 0.1
  done
}
# stop_simcart LOG: SIGTERM, its exit status in $sim_rc, its log printed.
stop_simcart() {
  if kill -0 $sim 2>/dev/null; then
    kill -TERM $sim
    wait $sim
    sim_rc=$?
  else
    wait $sim
    sim_rc=$?
    fail "tasc simcart died during the run (status $sim_rc)"
  fi
  cat "$1"
}

# ----- 1. convergence ---------------------------------------------------------------------------
echo "hil: run 1, convergence with every measurement external"
simcart /tmp/sim1.log
tasc run --task rosta --hal "$config" --yes --no-plots --out /tmp/run1 "$@" --seconds 10 >/tmp/run1.txt 2>&1
run_rc=$?
stop_simcart /tmp/sim1.log
cat /tmp/run1.txt
echo "hil: run 1: tasc run status $run_rc, tasc simcart status $sim_rc"
grep -q '^rosta: converged' /tmp/run1.txt && echo "PASS rosta converged with every measurement external" ||
  fail "rosta did not converge with every measurement external"
for b in 'a.force_z <- ft.fz' 'a.torque_y <- ft.ty' 'b.u <- camera.b_u' 'c.v <- camera.c_v' 'd.range <- laser.range'; do
  grep -q "^measurements: .*$b" /tmp/run1.txt && echo "PASS bound: $b" || fail "not bound: $b"
done
frames=$(sed -n "s/^tasc-simcart: vision 'camera' published \([0-9]*\) frames.*/\1/p" /tmp/sim1.log)
# 30 Hz over the 10 s loop and the bring-up: at least 250 frames.
[ -n "$frames" ] && [ "$frames" -ge 250 ] && echo "PASS the vision process published $frames frames" ||
  fail "the vision process published '${frames}' frames (at least 250)"

# ----- 2. a fault per sensor kind in the loop ---------------------------------------------------
echo "hil: run 2, a fault per sensor kind in the loop"
simcart /tmp/sim2.log --record --stop-deadline-ms $((period + slack)) \
  --inject 'heartbeat-stop 21@loop+6' --inject 'clear 21@loop+8' \
  --inject 'vision-stale camera 1000@loop+9' --inject 'vision-clear camera@loop+10.5' \
  --inject 'value 20 fz 1000@loop+12' --inject 'clear 20@loop+13' \
  --inject 'freeze 21@loop+14' --inject 'clear 21@loop+15.5' \
  --inject 'heartbeat-stop 20@loop+17'
tasc run --task rosta --hal "$config" --yes --no-plots --out /tmp/run2 "$@" --seconds 25 >/tmp/run2.txt 2>&1
run_rc=$?
stop_simcart /tmp/sim2.log
cat /tmp/run2.txt
echo "hil: run 2: tasc run status $run_rc, tasc simcart status $sim_rc"
[ "$sim_rc" -eq 0 ] && echo "PASS simcart's bus checks (stop sequence after the F/T heartbeat loss)" ||
  fail "simcart's bus checks (status $sim_rc)"
grep -q "hardware fault: .*sensor 'ft': CANopen sensor node 20: heartbeat lost" /tmp/run2.txt && echo "PASS the run stopped on the F/T sensor's loss" ||
  fail "no hardware fault naming the F/T sensor 'ft' in the run's output"
# The kernel's loop t = 0 and simcart's injections, both on the guest's CLOCK_MONOTONIC.
loop_at=$(sed -n 's/^hardware: socketcan .*, loop t = 0 at CLOCK_MONOTONIC \([0-9.]*\) s.*/\1/p' /tmp/run2.txt)
[ -n "$loop_at" ] || fail "no 'loop t = 0 at CLOCK_MONOTONIC' in the kernel's summary"
# react COMMAND MEASUREMENT DEADLINE_MS [back]: the measurement's first invalid interval that
# begins after the injection begins within the deadline (and ends: back).
react() {
  at=$(sed -n "s/^tasc-simcart: inject '$1' at [0-9.]* s (CLOCK_MONOTONIC \([0-9.]*\) s): ok/\1/p" /tmp/sim2.log | head -1)
  line=$(grep "^measurement $2 " /tmp/run2.txt)
  [ -n "$at" ] || { fail "'$1' was not injected"; return; }
  [ -n "$line" ] || { fail "$2 was never invalid (no 'measurement $2' line)"; return; }
  echo "$line" | awk -v at="$at" -v loop="$loop_at" -v d="$3" -v back="$4" -v what="$1 -> $2 invalid" '
    { s = $0; sub(/^[^:]*: invalid /, "", s); sub(/;.*/, "", s); n = split(s, iv, ", ")
      t = at - loop  # the injection in loop time
      for (k = 1; k <= n && !found; ++k) {
        split(iv[k], ft, "-"); from = ft[1] + 0; to = ft[2]; sub(/ s$/, "", to)
        if (from < t - 0.05) continue
        found = 1; ms = (from - t) * 1000
        printf "%s %s: after %.0f ms (deadline %d ms), interval %s-%s\n", (ms <= d ? "PASS" : "FAIL"), what, ms, d, ft[1], to
        if (ms > d) bad = 1
        if (back != "" && to == "end") { printf "FAIL %s: never valid again\n", what; bad = 1 } } }
    END { if (!found) { printf "FAIL %s: no invalid interval after the injection at loop time %.3f s\n", what, at - loop; bad = 1 }
          exit bad }' || rc=1
}
react 'heartbeat-stop 21' d.range $((250 + period + slack)) back
react 'vision-stale camera 1000' b.u $((200 + period + slack)) back
react 'value 20 fz 1000' a.force_z $((period + slack)) back
react 'freeze 21' d.range $((500 + period + slack)) back

# ----- 3. a sensor fault during the start move --------------------------------------------------
echo "hil: run 3, the F/T heartbeat lost during the start move"
simcart /tmp/sim3.log --record --stop-deadline-ms $((period + slack)) --inject 'heartbeat-stop 20@move+0.3'
tasc run --task rosta --hal "$config" --yes --no-plots --out /tmp/run3 "$@" --seconds 10 >/tmp/run3.txt 2>&1
run_rc=$?
stop_simcart /tmp/sim3.log
cat /tmp/run3.txt
echo "hil: run 3: tasc run status $run_rc, tasc simcart status $sim_rc"
[ "$run_rc" -ne 0 ] && grep -q "start pose.*sensor 'ft': CANopen sensor node 20: heartbeat lost" /tmp/run3.txt && echo "PASS the start move stopped on the F/T loss" ||
  fail "the start move did not stop on the F/T sensor's loss (status $run_rc)"
[ "$sim_rc" -eq 0 ] && echo "PASS simcart's bus checks (stop sequence in the start move)" ||
  fail "simcart's bus checks in the start move (status $sim_rc)"
exit $rc
