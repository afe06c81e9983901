#!/usr/bin/python3
"""tasc doctor on this host: the JSON's verdicts are consistent with the exit status, and
the CAN row tells the truth as an independent probe (Python's own AF_CAN socket) sees it.

usage: doctor_test.py TASC
"""
import json
import socket
import subprocess
import sys

tasc = sys.argv[1]
codes = {"pass": 0, "warn": 1, "fail": 2}
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


p = subprocess.run([tasc, "doctor", "--json", "--latency-seconds", "0.1", "--priority", "0",
                    "--can", "tascnosuch0", "--dds-interface", "lo"],
                   capture_output=True, text=True, timeout=120)
print(p.stdout)
print(p.stderr, file=sys.stderr)
doc = json.loads(p.stdout)
ids = [c["id"] for c in doc["checks"]]
for want in ["kernel.preempt_rt", "rlimit.rtprio", "rlimit.memlock", "cap.sys_nice", "cpu.isolated",
             "cpu.governor", "cpu.smt", "can.tascnosuch0", "dds.interface", "latency"]:
    check(want in ids, f"a '{want}' row")
for c in doc["checks"]:
    check(c["verdict"] in codes, f"{c['id']}: verdict {c['verdict']}")
    check((c["fix"] == "") == (c["verdict"] == "pass"), f"{c['id']}: a fix exactly when not pass")
worst = max((codes[c["verdict"]] for c in doc["checks"]), default=0)
check(codes[doc["verdict"]] == worst, "the overall verdict is the worst row's")
check(p.returncode == worst, f"exit status {p.returncode} == worst verdict {worst}")

can = next(c for c in doc["checks"] if c["id"] == "can.tascnosuch0")
try:
    socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
    host_can = True
except OSError:
    host_can = False
print(f"host AF_CAN: {host_can}")
check(can["verdict"] == "fail", "a CAN interface that does not exist fails")
if host_can:
    check("no interface 'tascnosuch0'" in can["summary"], "names the missing interface")
else:
    check("no CAN support" in can["summary"], "says the kernel has no CAN")

lat = next(c for c in doc["checks"] if c["id"] == "latency")
check("over 100 periods" in lat["summary"], "the latency row counts 0.1 s at 1 kHz: " + lat["summary"])

print("doctor_test:", "FAILED" if failures else "ok")
sys.exit(1 if failures else 0)
