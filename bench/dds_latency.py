#!/usr/bin/python3
"""State end-to-end latency over DDS against ddsperf ping-pong, on this machine, in one run.

  bench/dds_latency.py --tasc BUILD/bindings/cli/tasc [--seconds S] [--rounds N] [--json FILE]

Each round has two phases under the same load, a 1 kHz `tasc run` in real time on loopback:
  tasc     `tasc run --dds` and `tasc monitor --latency` in another process: CLOCK_MONOTONIC
           just before dds_write in the publisher thread -> just after dds_take in the
           subscriber's data-available listener, every state (1000 per second)
  ddsperf  `tasc run` without DDS, and `ddsperf pong` + `ddsperf ping 1000Hz size 700` (about
           the serialized size of a rosta State_), same loopback configuration; one-way =
           round trip / 2, from ddsperf's per-second median and p99 (the median of those)
The goal (issue 6): tasc median <= 1.5 x ddsperf one-way median. A benchmark, not a test:
the exit code is 0 whether or not the goal is met.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time

LOOPBACK = ('<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
            '<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>'
            '<MaxAutoParticipantIndex>50</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers>'
            '</Discovery></Domain></CycloneDDS>')

ap = argparse.ArgumentParser()
ap.add_argument("--tasc", required=True)
ap.add_argument("--seconds", type=float, default=10)
ap.add_argument("--rounds", type=int, default=2)
ap.add_argument("--json")
ap.add_argument("--domain", type=int, default=200)
ap.add_argument("--out", default="/tmp/tasc-bench-dds")
a = ap.parse_args()
ns = "bench%d/tasc" % os.getpid()
net = ["--domain", str(a.domain), "--namespace", ns]


def loop(dds):
    cmd = [a.tasc, "run", "--no-plots", "--json", "--seconds", str(a.seconds + 3), "--out", a.out] + (
        ["--dds"] + net if dds else [])
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)


def tasc_phase():
    run = loop(True)
    n = int(a.seconds * 1000)
    m = subprocess.run([a.tasc, "monitor", "--latency", "--count", str(n), "--timeout", "10"] + net,
                       capture_output=True, text=True, timeout=a.seconds + 60)
    out, _ = run.communicate(timeout=120)
    if m.returncode != 0:
        sys.exit("tasc monitor failed: " + m.stderr)
    r = json.loads(m.stdout)
    r["loop_overruns"] = json.loads(out)["realtime"]["overruns"]
    return r


def ddsperf_phase():
    run = loop(False)
    time.sleep(0.5)
    env = dict(os.environ, CYCLONEDDS_URI=LOOPBACK)
    d = str(a.domain + 1)
    dur = str(int(a.seconds + 1))
    pong = subprocess.Popen(["ddsperf", "-i", d, "-D", str(int(a.seconds + 3)), "pong"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ping = subprocess.run(["ddsperf", "-i", d, "-D", dur, "ping", "1000Hz", "size", "700"], env=env,
                          capture_output=True, text=True, timeout=a.seconds + 30)
    pong.kill()
    pong.wait()
    run.communicate(timeout=120)
    med, p99 = [], []
    for line in ping.stdout.splitlines():
        m = re.search(r" 50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us", line)
        if m:
            med.append(float(m.group(1)) * 1e3)
            p99.append(float(m.group(2)) * 1e3)
    if len(med) < 2:
        sys.exit("ddsperf gave no round-trip statistics:\n" + ping.stdout + ping.stderr)
    med, p99 = med[1:], p99[1:]  # the first second includes discovery
    return {"seconds": len(med), "rtt_median_ns": statistics.median(med), "rtt_p99_ns": statistics.median(p99),
            "one_way_median_ns": statistics.median(med) / 2, "one_way_p99_ns": statistics.median(p99) / 2}


rounds = []
for k in range(a.rounds):
    t = tasc_phase()
    p = ddsperf_phase()
    rounds.append({"tasc": t, "ddsperf": p})
    print("round %d: tasc state latency median %.1f us p99 %.1f us (%d samples, %d loop overruns); "
          "ddsperf one-way median %.1f us p99 %.1f us" % (k + 1, t["median_ns"] / 1e3, t["p99_ns"] / 1e3,
                                                         t["samples"], t["loop_overruns"],
                                                         p["one_way_median_ns"] / 1e3, p["one_way_p99_ns"] / 1e3))
tm = statistics.median(r["tasc"]["median_ns"] for r in rounds)
tp = statistics.median(r["tasc"]["p99_ns"] for r in rounds)
dm = statistics.median(r["ddsperf"]["one_way_median_ns"] for r in rounds)
dp = statistics.median(r["ddsperf"]["one_way_p99_ns"] for r in rounds)
ratio = tm / dm
result = {"rounds": rounds, "tasc_median_ns": tm, "tasc_p99_ns": tp, "ddsperf_one_way_median_ns": dm,
          "ddsperf_one_way_p99_ns": dp, "median_ratio": ratio, "p99_ratio": tp / dp,
          "goal": {"median_ratio_max": 1.5, "pass": ratio <= 1.5}, "load_average": open("/proc/loadavg").read().split()[:3]}
print("tasc state latency median %.1f us, p99 %.1f us; ddsperf one-way median %.1f us, p99 %.1f us; "
      "median ratio %.2fx (goal <= 1.5x: %s), p99 ratio %.2fx; load average %s" % (
          tm / 1e3, tp / 1e3, dm / 1e3, dp / 1e3, ratio, "PASS" if ratio <= 1.5 else "MISS", tp / dp,
          " ".join(result["load_average"])))
if a.json:
    with open(a.json, "w") as f:
        json.dump(result, f, indent=2)
