"""The closed loop from Python: `tasc.run` converges and gives exactly what
`tasc run --fast --json` gives for the same settings; a kernel stepped cycle by cycle
with measurements supplied from Python converges; the plots of a run."""
import json
import os
import subprocess

import numpy as np
import pytest

import tasc


def cli_run(cli, tmp_path, *args):
    out = subprocess.run([cli, "run", "--fast", "--json", "--no-plots", "--out", str(tmp_path), *args],
                         capture_output=True, text=True, timeout=240)
    lines = [l for l in out.stdout.splitlines() if l.startswith("{")]
    assert lines, f"tasc run printed no JSON: {out.stdout}\n{out.stderr}"
    return out.returncode, json.loads(lines[-1])


def assert_same_summary(py, cli):
    assert py["task"] == cli["task"]
    assert py["converged"] == cli["converged"]
    assert py["cycles"] == cli["cycles"]
    assert py["faults"] == cli["faults"]
    assert [o["name"] for o in py["outputs"]] == [o["name"] for o in cli["outputs"]]
    for a, b in zip(py["outputs"], cli["outputs"]):
        assert a["converged"] == b["converged"], a["name"]
        # The CLI prints 9 significant digits.
        assert a["final"] == pytest.approx(b["final"], rel=1e-8, abs=1e-12), a["name"]
        assert a["reference"] == pytest.approx(b["reference"], rel=1e-8, abs=1e-12), a["name"]
    assert [e["name"] for e in py["estimated"]] == [e["name"] for e in cli["estimated"]]
    for a, b in zip(py["estimated"], cli["estimated"]):
        assert a["estimate"] == pytest.approx(b["estimate"], rel=1e-8, abs=1e-12), a["name"]


def test_run_converges_and_matches_the_cli(tasc_cli, tmp_path):
    r = tasc.run("rosta", seconds=20, rate=1000, disturbance=0.005, seed=1)
    assert r.converged, r.text
    assert r.cycles == 20001
    assert all(o["converged"] for o in r.outputs)
    assert r.data.dtype == np.float64 and r.data.flags["C_CONTIGUOUS"]
    assert r.data.shape == (2001, len(r.columns))
    t = r["t"]
    assert t[0] == 0 and t[-1] == pytest.approx(20.0)
    # b.u starts away from its reference and ends within tolerance of it.
    err = np.abs(r["b.u"] - r["b.u.ref"])
    assert err[0] > 10 * 0.001 and err[-1] < 0.001
    rc, cli = cli_run(tasc_cli, tmp_path, "--task", "rosta", "--seconds", "20", "--rate", "1000",
                      "--disturbance", "0.005", "--seed", "1")
    assert rc == 0
    assert_same_summary(r.summary, cli)
    # The time series is the same run.csv the CLI writes.
    csv = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
    assert list(csv.dtype.names) == [c.replace(".", "") for c in r.columns] or len(csv.dtype.names) == len(r.columns)
    np.testing.assert_allclose(np.array(csv.tolist()), r.data, rtol=1e-8, atol=1e-12)


def test_run_other_settings_match_the_cli(tasc_cli, tmp_path):
    r = tasc.run("tripod_laser", seconds=8, rate=500, disturbance=0.003, seed=7, estimate=["none"])
    assert r.estimated == []
    rc, cli = cli_run(tasc_cli, tmp_path, "--task", "tripod_laser", "--seconds", "8", "--rate", "500",
                      "--disturbance", "0.003", "--seed", "7", "--estimate", "none")
    assert rc == (0 if r.converged else 1)
    assert_same_summary(r.summary, cli)
    r2 = tasc.run("rosta", seconds=4, rate=500, seed=3, estimate=["tool", "workpiece.x"])
    assert len(r2.estimated) == 7
    rc, cli2 = cli_run(tasc_cli, tmp_path, "--task", "rosta", "--seconds", "4", "--rate", "500", "--seed", "3",
                       "--estimate", "tool", "--estimate", "workpiece.x")
    assert_same_summary(r2.summary, cli2)


def test_run_with_a_delayed_camera_matches_the_cli(tasc_cli, tmp_path):
    """sensor_timing is `--sensor-timing`: the same world, the same run."""
    r = tasc.run("rosta", seconds=4, log_rate=1000, sensor_timing=[("b,c", 30, 0.04)])
    rc, cli = cli_run(tasc_cli, tmp_path, "--seconds", "4", "--log-rate", "1000", "--sensor-timing", "b,c:30:0.04")
    assert rc == (0 if r.converged else 1)
    assert_same_summary(r.summary, cli)
    csv = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
    np.testing.assert_allclose(np.array(csv.tolist()), r.data, rtol=1e-8, atol=1e-12)
    # The camera is not seen before its first frame arrives (40 ms), then holds each frame:
    # b.u changes at most once in each 1/30 s, d.range (not timed) every cycle.
    t, bu = r["t"], r["b.u"]
    assert np.all(r["b.u.valid"][t < 0.04 - 1e-9] == 0)
    changes = np.count_nonzero(np.diff(bu[t >= 0.04 - 1e-9]) != 0)
    assert 0 < changes <= int(4 * 30) + 1
    assert np.count_nonzero(np.diff(r["d.range"]) != 0) > 1000
    # The names as a list are the same timing.
    r2 = tasc.run("rosta", seconds=4, log_rate=1000, sensor_timing=[(["b", "c"], 30, 0.04)])
    np.testing.assert_array_equal(r2.data, r.data)


def test_kernel_stepped_with_measurements_from_python():
    """tripod_laser: the process simulated here in numpy (ideal velocity drives, sensors
    from the task's own measurement equations in a disturbed world)."""
    t = tasc.Task("tripod_laser")
    rng = np.random.default_rng(5)
    u_true = t.nominal_u + 0.003 * rng.uniform(-1, 1, t.sizes["u"])
    cell = tasc.SimulatedCell("tripod_laser", disturbance=0.003, seed=5)
    targets = cell.targets
    q, _, _ = cell.read()
    k = tasc.Kernel("tripod_laser", estimate=["none"])
    k.start(q, targets)
    dt = 1e-3
    f = None
    first = None
    for n in range(15000):
        f = t.resolve_features(q, u_true, f)
        z = t.evaluate(q, f, u_true, jacobians=False)["z"]
        if first is None:
            first = np.abs(z - targets)
        cmd, rep = k.step(q, z, None, dt)
        assert rep["latched"] == 0, rep
        q = q + dt * cmd  # no cart: chi_q' = the joint velocities
    err = np.abs(z - targets)
    tol = np.array(t.output_tolerances)
    # The taught references come from the cell's world (another disturbance draw), so the
    # loop converges to whatever this world allows: the error falls by far.
    assert np.all(err[first > tol] < 0.2 * first[first > tol]), (first, err)
    assert np.max(np.abs(t.evaluate(q, f, u_true, jacobians=False)["l"])) < 1e-9


def test_kernel_with_ages_leaves_an_old_measurement_unused():
    """An age beyond the kernel's max measurement age (0.2 s): the reading is not used, the
    report's stale count says so; the old call (no ages) and age=None are unchanged."""
    cell = tasc.SimulatedCell("rosta")
    k = tasc.Kernel("rosta")
    names = tasc.Task("rosta").measurement_names
    cu, cv = names.index("c.u"), names.index("c.v")
    q, z, valid = cell.read()
    k.start(q, cell.targets)
    for _ in range(20):
        q, z, valid = cell.read()
        cmd, rep = k.step(q, z, valid, 1e-3)
        assert rep["stale"] == 0
        cell.write(cmd, 1e-3)
    assert valid[cu] and valid[cv]
    cmd, rep = k.step(q, z, valid, 1e-3, age=np.zeros(11))
    active = rep["active_outputs"]
    age = np.zeros(11)
    age[[cu, cv]] = 0.5
    for _ in range(300):  # before and after the kernel's history (256 cycles) is full
        q, z, valid = cell.read()
        cmd, rep = k.step(q, z, valid, 1e-3, age=age)
        assert rep["stale"] == 2 and rep["faults"] == 0, rep
        cell.write(cmd, 1e-3)
    assert rep["active_outputs"] == active - 2
    # Held (not new) samples: the controller uses them, the estimator does not.
    cmd, rep = k.step(q, z, valid, 1e-3, fresh=np.zeros(11, dtype=bool))
    assert rep["estimator_used"] == 0 and rep["active_outputs"] == active and rep["stale"] == 0


def test_run_reports_each_measurements_health():
    """The run's summary has each measurement's health: a blackout is its invalid interval."""
    r = tasc.run("rosta", seconds=4, blackouts=[("d", 1.0, 2.0)])
    m = {x["name"]: x for x in r.measurements}
    assert list(m) == tasc.Task("rosta").measurement_names
    d = m["d.range"]
    assert d["source"] == "world.d.range"
    assert d["invalid_cycles"] == 1000 and d["valid_cycles"] + d["invalid_cycles"] == r.cycles
    assert d["invalid"] == [[pytest.approx(1.0), pytest.approx(2.0)]]
    assert "measurement d.range (world.d.range): invalid 1.000-2.000 s;" in r.text
    assert r["stale"].shape == r["t"].shape and not r["stale"].any()


def test_kernel_drives_the_simulated_cell():
    cell = tasc.SimulatedCell("rosta", disturbance=0.005, seed=1)
    k = tasc.Kernel("rosta")
    t = tasc.Task("rosta")
    q, z, valid = cell.read()
    targets = cell.targets
    k.start(q, targets)
    dt = 1e-3
    for n in range(20001):
        q, z, valid = cell.read()
        cmd, rep = k.step(q, z, valid, dt)
        assert rep["latched"] == 0
        cell.write(cmd, dt)
    tol = np.array(t.output_tolerances)
    assert np.all(valid)
    assert np.all(np.abs(z - targets) <= tol), np.abs(z - targets) / tol
    assert cell.time == pytest.approx(20.001)
    # The cell is the world of `tasc run` for the same seed and the kernel is the same:
    # stepping it from Python gives what tasc.run gives.
    r = tasc.run("rosta", seconds=20, rate=1000, disturbance=0.005, seed=1)
    np.testing.assert_allclose(z, [o["final"] for o in r.outputs], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(k.uncertainty_estimate[k.estimated], [e["estimate"] for e in r.estimated],
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(cell.true_uncertainty[k.estimated], [e["true"] for e in r.estimated], rtol=1e-12)


def test_plots_from_python(tmp_path):
    r = tasc.run("rosta", seconds=2, rate=500)
    made = tasc.plotting.plot_result(r, str(tmp_path))
    assert [os.path.basename(m) for m in made] == ["fig4_outputs.png", "fig5_cart.png"]
    for m in made:
        assert os.path.getsize(m) > 10000


def test_run_command_limits():
    """The command limits by kind and per actuator hold in every row (a row per cycle)."""
    r = tasc.run("rosta", seconds=1, rate=500, log_rate=500, limits={"joint_velocity": 0.1},
                 actuator_limits={"arm.q2": {"velocity": 0.03}})
    q2 = np.abs(r["cmd.1"]).max()
    others = max(np.abs(r["cmd.%d" % j]).max() for j in (0, 2, 3, 4, 5))
    assert 0.0299 < q2 <= 0.03 * (1 + 1e-12)
    assert others <= 0.1 * (1 + 1e-12)
