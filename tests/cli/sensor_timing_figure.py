"""The camera figure from `tasc run` (docs/kernel.md, "The figure from `tasc run`").

Runs RoSta twice, the ideal camera (every cycle, no latency) and the camera at 30 Hz with
40 ms latency (`--sensor-timing b,c:30:0.04`), everything else `tasc run`'s defaults, and
judges the delayed run against the ideal one, from the JSON summary and the time series
(run.csv, one row per cycle):

* both converge (exit status 0, "converged" in the summary);
* time to converge (the summary's: the last time outside tolerance): every output of the
  delayed run within 1.5x of the ideal run's plus one frame period, t <= 1.5 t_ideal + 1/30 s;
* no oscillation: once an output's error has entered its tolerance band, it never leaves the
  band again (overshoot beyond tolerance 0), and its sign changes at most twice outside
  +-1 % of the tolerance (sign changes of rounding noise near 0 do not count);
* the camera was delayed: b.u is not valid before the first frame arrives (40 ms), and it
  changes at most once a frame.

The outputs are the measurements as the kernel got them (the CSV's y columns): the delayed
camera's readings lag the true outputs by 40 to 74 ms. Before the runs, the judge is run on
made-up series that must fail (an oscillation, an overshoot, a slow convergence).

usage: sensor_timing_figure.py TASC OUT_DIR
"""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

RATE, LATENCY = 30.0, 0.04
TIMING = f"b,c:{RATE:g}:{LATENCY:g}"
TIME_RATIO, FRAME = 1.5, 1.0 / RATE
DEAD_ZONE, MAX_SIGN_CHANGES = 0.01, 2  # of the tolerance; sign changes after entering the band


def oscillation(t, e, valid, tol):
    """(time it first entered its band or None, largest |e| - tol after that in tolerances,
    sign changes outside +-DEAD_ZONE tol after that)."""
    entered, overshoot, changes, side = None, 0.0, 0, 0
    for ti, ei, vi in zip(t, e, valid):
        if not vi:
            continue
        if entered is None and abs(ei) <= tol:
            entered = ti
        s = 1 if ei > DEAD_ZONE * tol else -1 if ei < -DEAD_ZONE * tol else 0
        if entered is not None:
            overshoot = max(overshoot, abs(ei) / tol - 1.0)
            if s and side and s != side:
                changes += 1
        if s:
            side = s
    return entered, overshoot, changes


def judge(name, t_ideal, t_delayed, osc):
    """What the delayed output `name` missed ([] if nothing)."""
    missed = []
    entered, overshoot, changes = osc
    if t_delayed is None or t_delayed < 0 or entered is None:
        return [f"{name} did not converge"]
    if t_delayed > TIME_RATIO * t_ideal + FRAME:
        missed.append(f"{name} converged at {t_delayed:.3f} s, above {TIME_RATIO:g} x {t_ideal:.3f} s + {FRAME:.3f} s")
    if overshoot > 0:
        missed.append(f"{name} left its tolerance band again by {overshoot:.3g} tolerances")
    if changes > MAX_SIGN_CHANGES:
        missed.append(f"{name} changed sign {changes} times after entering its band")
    return missed


def self_test():
    """The judge can fail: made-up series of a 1 kHz run, tolerance 1."""
    t = [k * 1e-3 for k in range(5000)]
    ones = [True] * len(t)
    smooth = [5 * math.exp(-2 * x) for x in t]  # enters at 0.80 s, no overshoot
    ringing = [0.9 * math.exp(-0.5 * x) * math.cos(2 * math.pi * 2 * x) for x in t]  # inside, rings
    overshoot = [5 * math.exp(-x) * math.cos(math.pi * x) for x in t]  # enters, leaves on the other side
    assert judge("smooth", 0.8, 0.8, oscillation(t, smooth, ones, 1.0)) == []
    assert any("changed sign" in m for m in judge("ringing", 0.0, 0.0, oscillation(t, ringing, ones, 1.0)))
    assert any("left its tolerance band" in m for m in judge("overshoot", 0.8, 0.8, oscillation(t, overshoot, ones, 1.0)))
    assert any("converged at" in m for m in judge("slow", 0.8, 1.5 * 0.8 + FRAME + 0.002, oscillation(t, smooth, ones, 1.0)))
    assert judge("never", 0.8, -1, oscillation(t, [2.0] * len(t), ones, 1.0)) == ["never did not converge"]


def run(tasc, out, *extra):
    cmd = [tasc, "run", "--fast", "--json", "--no-plots", "--progress", "0", "--log-rate", "1000",
           "--out", str(out), *extra]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    lines = [l for l in p.stdout.splitlines() if l.startswith("{")]
    if not lines:
        sys.exit(f"FAIL: {' '.join(cmd)} printed no JSON (exit {p.returncode}):\n{p.stdout}\n{p.stderr}")
    with open(Path(out) / "run.csv", newline="") as f:
        rows = list(csv.reader(f))
    columns = {c: i for i, c in enumerate(rows[0])}
    data = [[float(v) for v in r] for r in rows[1:]]
    return p.returncode, json.loads(lines[-1]), columns, data


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    tasc, out = sys.argv[1], Path(sys.argv[2])
    self_test()
    rc_i, ideal, col_i, data_i = run(tasc, out / "ideal")
    rc_d, delayed, col_d, data_d = run(tasc, out / "camera", "--sensor-timing", TIMING)
    failures = []
    for what, rc, summary in (("ideal", rc_i, ideal), (TIMING, rc_d, delayed)):
        if rc != 0 or not summary["converged"]:
            failures.append(f"the {what} run did not converge (exit {rc})")

    def series(columns, data, name):
        t = [r[columns["t"]] for r in data]
        e = [r[columns[name]] - r[columns[name + ".ref"]] for r in data]
        v = [r[columns[name + ".valid"]] != 0 for r in data]
        return t, e, v

    print(f"RoSta, `tasc run --fast` (1 kHz, 20 s), ideal camera vs --sensor-timing {TIMING}")
    print(f"  {'output':<11} | {'ideal s':>7} | {'delayed s':>9} | {'ratio':>5} | {'overshoot':>9} | {'sign changes':>12}")
    worst = (0.0, "")
    for o_i, o_d in zip(ideal["outputs"], delayed["outputs"]):
        name, tol = o_i["name"], o_i["tolerance"]
        t_i, t_d = o_i["time_to_converge"], o_d["time_to_converge"]
        osc_i = oscillation(*series(col_i, data_i, name), tol)
        osc_d = oscillation(*series(col_d, data_d, name), tol)
        ratio = t_d / t_i if t_i > 0 and t_d >= 0 else float("nan")
        if ratio > worst[0]:
            worst = (ratio, name)
        print(f"  {name:<11} | {t_i:7.3f} | {t_d:9.3f} | {ratio:5.3f} | {osc_i[1]:4.2f} {osc_d[1]:4.2f} | {osc_i[2]:5d} {osc_d[2]:6d}")
        if t_i < 0:
            failures.append(f"{name}: the ideal run did not converge")
            continue
        failures += judge(name, t_i, t_d, osc_d)
    print(f"  (overshoot and sign changes: ideal, delayed; worst ratio {worst[0]:.3f}, {worst[1]})")

    # The camera was delayed and sampled: not valid before its first frame arrives, then at
    # most one change a frame (the ideal camera's reading changes every cycle while it moves).
    t, bu, bu_valid = series(col_d, data_d, "b.u")
    early = [v for ti, v in zip(t, bu_valid) if ti < LATENCY - 1e-9]
    changes = sum(1 for a, b in zip(bu, bu[1:]) if a != b)
    _, bu_i, _ = series(col_i, data_i, "b.u")
    changes_i = sum(1 for a, b in zip(bu_i, bu_i[1:]) if a != b)
    print(f"  b.u changed {changes_i} times in the ideal run, {changes} in the delayed one "
          f"({len(early)} cycles before the first frame, not valid in {early.count(False)})")
    if any(early):
        failures.append("b.u was valid before the first frame arrived")
    if changes > RATE * delayed["seconds"] + 1 or changes_i <= RATE * ideal["seconds"] + 1:
        failures.append(f"b.u changed {changes} times (delayed), {changes_i} (ideal): not held between frames")

    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
