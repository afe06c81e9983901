#!/usr/bin/python3
"""End-to-end DDS tests: `tasc run --dds` in one process, `tasc monitor` / `tasc set` in others.

usage: dds_cli_test.py TASC DOMAIN WORKDIR CASE
Every case runs on loopback (the built-in configuration), on its own domain id and under a
namespace unique to this process, so parallel runs never meet.
"""
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dds_test_util import check, fail  # noqa: E402

TASC, DOMAIN, WORK, CASE = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
NS = "test%d/tasc" % os.getpid()
NET = ["--domain", DOMAIN, "--namespace", NS]
os.makedirs(WORK, exist_ok=True)


def start_run(out, *args):
    cmd = [TASC, "run", "--dds", "--no-plots", "--json", "--out", out] + NET + list(args)
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish_run(p, timeout=60):
    out, err = p.communicate(timeout=timeout)
    if not out.strip():
        fail("tasc run printed no summary; stderr: " + err)
    return json.loads(out), err


def tasc(*args, timeout=30):
    return subprocess.run([TASC] + list(args), capture_output=True, text=True, timeout=timeout)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    return head, [[float(x) for x in r] for r in rows[1:]]


def close(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


def diagnostics():
    r = tasc("monitor", "--diagnostics", "--timeout", "5", *NET)
    if r.returncode != 0:
        fail("monitor --diagnostics: " + r.stderr)
    return json.loads(r.stdout.splitlines()[0])["diagnostics"]


def wait_running(seconds=10):
    """Until the run publishes state (monitor gets one sample)."""
    r = tasc("monitor", "--count", "1", "--json", "--timeout", str(seconds), *NET)
    if r.returncode != 0:
        fail("no state from the run: " + r.stderr)


def wait_state(pred, seconds=30):
    """Once pred(state) holds for 300 consecutive states (settled, not passing through), the
    newest; polls with a generous bound, not a fixed sleep."""
    until = time.monotonic() + seconds
    while True:
        r = tasc("monitor", "--count", "300", "--json", "--timeout", "5", *NET)
        lines = [l for l in r.stdout.splitlines() if l.startswith('{"state"')]
        if len(lines) == 300 and all(pred(json.loads(l)["state"]) for l in lines):
            return json.loads(lines[-1])["state"]
        if time.monotonic() > until:
            fail("the state did not reach the condition within %d s: %s" % (seconds, lines[-1:] or r.stderr))
        time.sleep(0.2)


def set_cmd(*args):
    r = tasc("set", "--json", "--timeout", "10", *NET, *args)
    if r.returncode not in (0, 3):
        fail("tasc set %s: exit %d: %s %s" % (args, r.returncode, r.stdout, r.stderr))
    return r.returncode, json.loads(r.stdout)


# ----- the cases ---------------------------------------------------------------------------------
def state_matches_csv():
    out = os.path.join(WORK, "run")
    run = start_run(out, "--seconds", "4", "--log-rate", "1000")
    mon = subprocess.run([TASC, "monitor", "--count", "1500", "--json", "--timeout", "10"] + NET,
                         capture_output=True, text=True, timeout=60)
    summary, _ = finish_run(run)
    check(mon.returncode == 0, "monitor got 1500 states (%s)" % mon.stderr.strip())
    states = [json.loads(l)["state"] for l in mon.stdout.splitlines() if l.startswith('{"state"')]
    check(len(states) == 1500, "1500 state lines")
    cycles = [s["cycle"] for s in states]
    check(all(b > a for a, b in zip(cycles, cycles[1:])), "cycle numbers strictly increasing")
    periods = [s["period"] for s in states]
    check(all(b > a for a, b in zip(periods, periods[1:])), "periods strictly increasing")
    head, rows = read_csv(os.path.join(out, "run.csv"))
    col = {n: i for i, n in enumerate(head)}
    by_period = {round(r[0] * 1000): r for r in rows}
    outputs = [n for n in head if n + ".ref" in col]
    robot = [n for n in head if n.startswith("q.")]
    cmds = [n for n in head if n.startswith("cmd.")]
    uhat = [n for n in head if n.startswith("uhat.")]
    matched = 0
    for s in states:
        r = by_period.get(s["period"])
        if r is None:
            continue
        matched += 1
        if not close(s["t"], r[0]):
            fail("period %d: t %r vs CSV %r" % (s["period"], s["t"], r[0]))
        for i, n in enumerate(outputs):
            if not (close(s["y"][i], r[col[n]]) and close(s["y_d"][i], r[col[n + ".ref"]])
                    and float(s["valid"][i]) == r[col[n + ".valid"]]):
                fail("period %d output %s: dds %r/%r/%r vs CSV %r/%r/%r" % (
                    s["period"], n, s["y"][i], s["y_d"][i], s["valid"][i], r[col[n]], r[col[n + ".ref"]],
                    r[col[n + ".valid"]]))
        for names, key in ((robot, "q"), (cmds, "command"), (uhat, "u_hat")):
            check_vals = [r[col[n]] for n in names]
            if len(s[key]) != len(names) or not all(close(a, b) for a, b in zip(s[key], check_vals)):
                fail("period %d: %s %r vs CSV %r" % (s["period"], key, s[key], check_vals))
        if s["kernel_faults"] != int(r[col["faults"]]):
            fail("period %d: faults differ" % s["period"])
    check(matched >= 1400, "%d of 1500 states found in the CSV by period, all equal to its row" % matched)
    check(len(states[0]["f_hat"]) == 24, "f_hat has the 24 feature coordinates")
    check(summary["converged"], "the run converged")


def measurements_in_state():
    """Every measurement's value, validity and age in the state, its health in the diagnostics,
    and the monitor's table: a blackout of the laser from 1 s to 2 s."""
    out = os.path.join(WORK, "run")
    run = start_run(out, "--seconds", "3", "--log-rate", "1000", "--blackout", "d:1:2",
                    "--dds-diagnostics-period", "0.1")
    wait_running()
    d = diagnostics()
    text = tasc("monitor", "--count", "200", "--refresh", "0", "--timeout", "10", *NET)
    mon = subprocess.run([TASC, "monitor", "--count", "1500", "--json", "--timeout", "10"] + NET,
                         capture_output=True, text=True, timeout=60)
    summary, _ = finish_run(run)
    names = d["measurements"]
    check(len(names) == 11 and names[7] == "d.range", "diagnostics name the 11 measurements: %r" % names)
    health = d["measurement_health"]
    check([h["name"] for h in health] == names and all(h["source"] == "world." + h["name"] for h in health),
          "each measurement's health names its source (the built-in world)")
    check(all(h["states"] >= 0 and (h["states"] == 0 or 0 <= h["valid_fraction"] <= 1) for h in health),
          "valid fractions since the previous diagnostics: %r" % [h["valid_fraction"] for h in health])
    states = [json.loads(l)["state"] for l in mon.stdout.splitlines() if l.startswith('{"state"')]
    check(mon.returncode == 0 and len(states) == 1500, "monitor got 1500 states (%s)" % mon.stderr.strip())
    head, rows = read_csv(os.path.join(out, "run.csv"))
    col = {n: i for i, n in enumerate(head)}
    by_period = {round(r[0] * 1000): r for r in rows}
    blind = seen = matched = 0
    for s in states:
        if len(s["z"]) != 11 or len(s["z_valid"]) != 11 or len(s["z_age"]) != 11:
            fail("period %d: %d measurements in the state" % (s["period"], len(s["z"])))
        # rosta measures each output by the measurement of the same name, in the same order
        for i in range(11):
            if s["z_valid"][i] != s["valid"][i] or not close(s["z"][i], s["y"][i]):
                fail("period %d measurement %s: z %r/%r vs output %r/%r" % (
                    s["period"], names[i], s["z"][i], s["z_valid"][i], s["y"][i], s["valid"][i]))
            if s["z_age"][i] != 0:
                fail("period %d measurement %s: age %r (the built-in world has no latency)" % (
                    s["period"], names[i], s["z_age"][i]))
        if 1.0 <= s["t"] < 2.0:
            blind += 1
            if s["z_valid"][7] or s["z"][7] != 0:
                fail("period %d: d.range valid in the blackout" % s["period"])
        elif s["t"] >= 2.0:
            seen += 1
            if not s["z_valid"][7]:
                fail("period %d: d.range invalid after the blackout" % s["period"])
        r = by_period.get(s["period"])
        if r is not None:
            matched += 1
            if s["stale"] != int(r[col["stale"]]):
                fail("period %d: stale %d vs CSV %r" % (s["period"], s["stale"], r[col["stale"]]))
    check(blind > 0 or seen > 0, "states in (%d) and after (%d) the blackout" % (blind, seen))
    check(matched >= 1400, "%d states found in the CSV by period, the stale count equal" % matched)
    # The interval runs from the first cycle that ran in the blackout to the first after it (a
    # loaded machine skips periods: not necessarily the cycles at 1.000 and 2.000 s).
    m = summary["measurements"][7]
    check(m["name"] == "d.range" and len(m["invalid"]) == 1 and 1.0 <= m["invalid"][0][0] < 2.0
          and m["invalid"][0][1] is not None and 2.0 <= m["invalid"][0][1] <= 3.0,
          "the run's summary has the blackout's interval: %r" % m["invalid"])
    check(text.returncode == 0 and "age ms" in text.stdout and "d.range" in text.stdout,
          "the monitor's display has the measurements' table")


def late_diagnostics():
    out = os.path.join(WORK, "run")
    # Diagnostics every 60 s: a subscriber that joins after the first sample gets it only
    # through transient-local durability.
    run = start_run(out, "--seconds", "5", "--dds-diagnostics-period", "60")
    wait_running()
    time.sleep(1.0)
    t0 = time.monotonic()
    d = diagnostics()
    took = time.monotonic() - t0
    finish_run(run)
    check(d["task"] == "rosta" and len(d["outputs"]) == 11 and len(d["robot"]) == 9,
          "diagnostics name the task, its 11 outputs and 9 robot coordinates")
    check(d["received_after_s"] < 2.0, "the late subscriber got the diagnostics %.3f s after it joined "
          "(the publisher sends every 60 s)" % d["received_after_s"])
    version = tasc("--version").stdout.strip()
    check(d["version"] == version and version.startswith("tasc "),
          "the diagnostics carry the run's version %r (tasc --version: %r)" % (d["version"], version))
    check(d["commands_enabled"] is False, "commands are off by default")
    check(len(d["gains"]) == 11 and len(d["targets"]) == 11 and all(w == 1 for w in d["weights"]),
          "the latest settings are in the diagnostics")
    print("monitor process took %.3f s" % took)
    r = tasc("set", "--timeout", "2", "--gain", "a.force_z=1", *NET)
    check(r.returncode == 1 and "no run reads" in r.stderr, "without --dds-commands nobody reads commands")


def commands_reference():
    out = os.path.join(WORK, "run")
    # 60 s at most: the test stops the run once a.force_z is within tolerance of -8, however
    # long its own steps took.
    run = start_run(out, "--seconds", "60", "--dds-commands")
    wait_running()
    rc, reply = set_cmd("--reference", "a.force_z=-8")
    check(rc == 0 and reply["accepted"] and reply["applied_cycle"] > 0, "reference change accepted: %r" % reply)
    d = diagnostics()
    check(d["targets"][0] == -8, "diagnostics show the new target")
    wait_state(lambda s: abs(s["y"][0] + 8) <= 0.1 * d["tolerances"][0])
    rc, reply = set_cmd("--mode", "stop")
    check(rc == 0 and reply["accepted"], "mode stop accepted")
    summary, err = finish_run(run)
    o = summary["outputs"][0]
    check(o["name"] == "a.force_z" and o["reference"] == -8, "the run's reference is the commanded one")
    check(abs(o["final"] + 8) <= o["tolerance"], "a.force_z moved to the new reference: %r" % o["final"])
    head, rows = read_csv(os.path.join(out, "run.csv"))
    ref = head.index("a.force_z.ref")
    check(rows[0][ref] == -10 and rows[-1][ref] == -8, "the CSV reference column steps from -10 to -8")
    check("2 accepted, 0 rejected" in err, "the run counted two accepted commands")
    explained(summary)


def explained(summary):
    """A run whose references were changed by command converges, or its summary says why not."""
    missed = [o["name"] for o in summary["outputs"] if not o["converged"]]
    if summary["converged"]:
        check(not missed, "the run re-converged")
        return
    stops = [n for n in summary.get("notes", []) if n.startswith("stopped by ")]
    check(len(stops) == 1 and stops[0].startswith("stopped by command (mode stop) at t = "),
          "the summary notes the stop by command (mode stop): %r" % stops)
    notes = [n for n in summary.get("notes", []) if not n.startswith("stopped by ")]
    check(len(notes) == 1 and notes[0].startswith("references changed by command: a.force_z -10 -> -8 at t "),
          "the summary names the commanded change: %r" % notes)
    check(all(n in notes[0] for n in missed), "the note names every output that missed (%s)" % ", ".join(missed))
    check("the targets now conflict" in notes[0] or "still on their way" in notes[0],
          "the note says why: %s" % notes[0])


def readme_example():
    """README: `tasc set --reference a.force_z=-8` during `tasc run --dds --dds-commands`."""
    out = os.path.join(WORK, "run")
    cmd = [TASC, "run", "--dds", "--dds-commands", "--no-plots", "--out", out] + NET  # the README's 20 s
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_running()
    r = tasc("set", "--reference", "a.force_z=-8", "--timeout", "10", *NET)
    check(r.returncode == 0 and r.stdout.startswith("accepted: applied at cycle"), "set: %s" % r.stdout.strip())
    text, err = run.communicate(timeout=60)
    lines = text.splitlines()
    verdict = [i for i, l in enumerate(lines) if l.startswith("rosta: ")]
    check(len(verdict) == 1, "one verdict line: %r" % text)
    if "NOT converged" in lines[verdict[0]]:
        note = lines[verdict[0] + 1] if verdict[0] + 1 < len(lines) else ""
        print(lines[verdict[0]])
        print(note)
        check(note.strip().startswith("references changed by command: a.force_z -10 -> -8 at t "),
              "the line after NOT converged explains it")
        check("did not converge" in note and ("the targets now conflict" in note or "still on their way" in note),
              "and says why")
        missed = [l.split()[0] for l in lines if l.split() and l.split()[-1] == "no"]
        check(missed and all(n in note for n in missed), "naming every output that missed: %s" % missed)
    else:
        check("converged after" in lines[verdict[0]], "the run re-converged")


def commands_constraint_off_on():
    out = os.path.join(WORK, "run")
    run = start_run(out, "--seconds", "60", "--dds-commands")  # at most: ended by mode stop
    wait_running()
    rc, reply = set_cmd("--weight", "a.force_z=0", "--reference", "a.force_z=-7")
    check(rc == 0 and reply["accepted"], "constraint off with a new reference: accepted")
    time.sleep(2.0)  # what must NOT happen in it: a.force_z following the reference
    r = tasc("monitor", "--count", "1", "--json", "--timeout", "5", *NET)
    s = json.loads(r.stdout.splitlines()[-1])["state"]
    check(s["y_d"][0] == -7 and abs(s["y"][0] + 7) > 1.0,
          "with its constraint off a.force_z does not follow its reference (y %.3f, y_d -7)" % s["y"][0])
    d = diagnostics()
    check(d["weights"][0] == 0, "diagnostics show the constraint off")
    rc, reply = set_cmd("--weight", "a.force_z=1")
    check(rc == 0 and reply["accepted"], "constraint on again: accepted")
    wait_state(lambda s: abs(s["y"][0] + 7) <= 0.1 * d["tolerances"][0])
    rc, reply = set_cmd("--mode", "stop")
    check(rc == 0 and reply["accepted"], "mode stop accepted")
    summary, _ = finish_run(run)
    o = summary["outputs"][0]
    check(abs(o["final"] + 7) <= o["tolerance"], "switched on, a.force_z reaches -7: %r" % o["final"])


def commands_rejected():
    out = os.path.join(WORK, "run")
    run = start_run(out, "--seconds", "6", "--dds-commands")
    wait_running()
    before = diagnostics()
    cases = [
        (("--gain", "a.force_z=1", "--gain", "a.force_z=2"), "malformed: gain 'a.force_z' is given twice"),
        (("--raw-mode", "9"), "malformed: mode 9"),
        (("--raw-mode", "0"), "malformed: the command changes nothing"),
        (("--reference", "b.u=0.01", "--gain", "b.u=nan"), "non-finite: gain 'b.u' = nan"),
        (("--reference", "a.force_z=inf"), "non-finite: reference 'a.force_z' = inf"),
        (("--reference", "b.u=0.01", "--reference", "a.force_z=100"), "out of limits: reference 'a.force_z' = 100"),
        (("--gain", "a.force_z=1e6"), "out of limits: gain 'a.force_z' = 1000000"),
        (("--weight", "a.force_z=-1"), "out of limits: weight 'a.force_z' = -1"),
        (("--reference", "b.u=0.01", "--weight", "no.such=0"), "unknown name: weight 'no.such'"),
        (("--parameter", "nosuch=1"), "unknown name: parameter 'nosuch'"),
    ]
    for args, reason in cases:
        rc, reply = set_cmd(*args)
        check(rc == 3 and not reply["accepted"] and reply["reason"].startswith(reason),
              "%s -> rejected '%s'" % (" ".join(args), reply["reason"]))
    after = diagnostics()
    for key in ("targets", "gains", "weights", "target_rates", "parameter_values"):
        check(before[key] == after[key], "rejected commands changed no %s" % key)
    check(after["mode"] == 1, "mode still run")
    summary, err = finish_run(run)
    head, rows = read_csv(os.path.join(out, "run.csv"))
    for n in ("a.force_z.ref", "b.u.ref"):
        i = head.index(n)
        check(len(set(r[i] for r in rows[1:])) == 1, "the CSV's %s never changed" % n)
    check("0 accepted, %d rejected" % len(cases) in err, "the run counted %d rejections" % len(cases))


def commands_mode_rate_parameter():
    out = os.path.join(WORK, "run")
    run = start_run(out, "--seconds", "60", "--dds-commands")  # an upper bound: mode stop ends it
    wait_running()
    rc, reply = set_cmd("--mode", "hold")
    check(rc == 0 and reply["accepted"], "mode hold accepted")
    time.sleep(0.3)
    r = tasc("monitor", "--count", "5", "--json", "--timeout", "5", *NET)
    states = [json.loads(l)["state"] for l in r.stdout.splitlines() if l.startswith('{"state"')]
    check(all(s["mode"] == 2 and all(c == 0 for c in s["command"]) for s in states),
          "hold: the drives get zero velocity")
    d = diagnostics()
    check(d["mode"] == 2 and all(x["state"] == "zero (hold)" for x in d["drives"]), "diagnostics: drives held")
    # 0.05 N/s: the ramp from -10 to -8 takes 40 s, longer than the run, however slowly this
    # test's own steps go; judged on the slope between two states, not on the time elapsed.
    rc, reply = set_cmd("--mode", "run", "--reference-rate", "a.force_z=0.05", "--reference", "a.force_z=-8")
    check(rc == 0 and reply["accepted"], "run again, with a reference rate limit and a new reference")
    r = tasc("monitor", "--count", "50", "--json", "--timeout", "5", *NET)
    states = [json.loads(l)["state"] for l in r.stdout.splitlines() if l.startswith('{"state"')]
    a, b = states[0], states[-1]
    slope = (b["y_d"][0] - a["y_d"][0]) / (b["t"] - a["t"])
    check(all(s["mode"] == 1 and -10 < s["y_d"][0] < -8 for s in states) and abs(slope - 0.05) < 0.005,
          "the reference ramps at 0.05 N/s instead of stepping (y_d %.4f, slope %.4f N/s)" % (b["y_d"][0], slope))
    d = diagnostics()
    check(d["target_rates"][0] == 0.05 and d["targets"][0] == -8, "diagnostics: rate limit and target")
    name, value = d["parameters"][0], d["parameter_values"][0]
    rc, reply = set_cmd("--parameter", "%s=%r" % (name, value))
    check(rc == 0 and reply["accepted"], "tunable parameter %s accepted" % name)
    rc, reply = set_cmd("--mode", "stop")
    check(rc == 0 and reply["accepted"], "mode stop accepted")
    t0 = time.monotonic()
    summary, _ = finish_run(run)
    check(time.monotonic() - t0 < 30 and summary["realtime"]["cycles"] < 59000,
          "stop ended the run early (%d cycles of 60000, %.1f s after the reply)"
          % (summary["realtime"]["cycles"], time.monotonic() - t0))


def no_delay_from_dds():
    """A stopped subscriber or none at all must not delay the loop."""
    seconds = "3"
    def plain(tag):
        p = subprocess.run([TASC, "run", "--no-plots", "--json", "--seconds", seconds, "--out",
                            os.path.join(WORK, tag)], capture_output=True, text=True, timeout=60)
        return json.loads(p.stdout)
    results = {"plain": [], "stopped": [], "none": []}
    for rep in range(3):  # interleaved, so that a burst of host load hits one repetition
        results["plain"].append(plain("plain%d" % rep))
        # DDS with a subscriber that is SIGSTOPped while matched.
        run = start_run(os.path.join(WORK, "stopped%d" % rep), "--seconds", seconds)
        mon = subprocess.Popen([TASC, "monitor", "--json", "--timeout", "0"] + NET,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(0.5)
        mon.send_signal(signal.SIGSTOP)
        t0 = time.monotonic()
        s, err = finish_run(run)
        wall = time.monotonic() - t0
        mon.send_signal(signal.SIGCONT)
        mon.kill()
        mon.wait()
        check(wall < float(seconds) + 5, "the run with a stopped subscriber ended in time (%.1f s)" % wall)
        results["stopped"].append(s)
        run = start_run(os.path.join(WORK, "none%d" % rep), "--seconds", seconds)
        s, _ = finish_run(run)
        results["none"].append(s)
    def per_run(kind, key):
        if key == "ring_dropped":
            return [r["realtime"]["ring"]["dropped"] for r in results[kind]]
        return [r["realtime"][key] for r in results[kind]]
    def median(values):
        return sorted(values)[len(values) // 2]
    for kind in ("plain", "stopped", "none"):
        print("%-8s overruns %s, missed %s, ring dropped %s, wake-up p99 %s" % (
            kind, per_run(kind, "overruns"), per_run(kind, "missed_periods"), per_run(kind, "ring_dropped"),
            [r["realtime"]["latency_ns"]["p99"] for r in results[kind]]))
    # Judged on the median repetition: DDS that delayed the loop would do so in every run,
    # a burst of load from the rest of the machine hits one. Slack: 1 % of the cycles.
    slack = max(10, int(0.01 * median(per_run("plain", "cycles"))))
    base = median(per_run("plain", "overruns"))
    for kind in ("stopped", "none"):
        got = median(per_run(kind, "overruns"))
        check(got <= 2 * base + slack,
              "%s subscriber: median %d overruns per run vs %d without DDS (allowed 2x + %d for the machine's load)"
              % (kind, got, base, slack))
        check(sum(per_run(kind, "ring_dropped")) == 0, "%s subscriber: the logging thread never fell behind" % kind)


CASES = {f.__name__: f for f in (state_matches_csv, measurements_in_state, late_diagnostics, commands_reference,
                                  readme_example,
                                  commands_constraint_off_on, commands_rejected, commands_mode_rate_parameter,
                                  no_delay_from_dds)}
if CASE not in CASES:
    fail("unknown case " + CASE)
CASES[CASE]()
print("PASS " + CASE)
