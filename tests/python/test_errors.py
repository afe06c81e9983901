"""Bad input becomes a Python exception whose message says what was wrong."""
import numpy as np
import pytest

import tasc


@pytest.fixture
def rosta():
    return tasc.Task("rosta")


def test_unknown_task():
    with pytest.raises(ValueError, match=r"unknown task 'nosuchtask' \(compiled tasks: rosta, tripod_laser"):
        tasc.Task("nosuchtask")
    with pytest.raises(ValueError, match="unknown task 'nosuchtask'"):
        tasc.Kernel("nosuchtask")
    with pytest.raises(ValueError, match="unknown task 'nosuchtask'"):
        tasc.run("nosuchtask", seconds=1)


def test_wrong_shapes(rosta):
    q, f, u = rosta.nominal_q, rosta.nominal_f, rosta.nominal_u
    with pytest.raises(ValueError, match=r"chi_q must have shape \(9,\) for task 'rosta', got shape \(8,\)"):
        rosta.evaluate(q[:8], f, u)
    with pytest.raises(ValueError, match=r"chi_f must have shape \(24,\) for task 'rosta', got shape \(4, 6\)"):
        rosta.evaluate(q, f.reshape(4, 6), u)
    with pytest.raises(ValueError, match=r"chi_u must have shape \(30,\)"):
        rosta.resolve_features(q, np.zeros(31))
    with pytest.raises(ValueError, match="chi_q: expected an array of 9 numbers"):
        rosta.evaluate("abc", f, u)
    with pytest.raises(ValueError, match=r"parameters must have shape"):
        rosta.parameters = np.zeros(rosta.sizes["p"] + 1)


def test_non_finite(rosta):
    q, f, u = rosta.nominal_q, rosta.nominal_f.copy(), rosta.nominal_u
    f[3] = np.nan
    with pytest.raises(ValueError, match=r"chi_f\[3\] is not finite"):
        rosta.evaluate(q, f, u)
    q2 = q.copy()
    q2[0] = np.inf
    with pytest.raises(ValueError, match=r"chi_q\[0\] is not finite"):
        rosta.controller(q2, rosta.nominal_f, u)
    with pytest.raises(ValueError, match="not finite"):
        rosta.set_parameter("cart.wheel_radius", float("nan"))


def test_parameters(rosta):
    with pytest.raises(ValueError, match="task 'rosta' has no tunable parameter named 'nope'"):
        rosta.set_parameter("nope", 1.0)
    with pytest.raises(ValueError, match="'tool_length' of task 'rosta' is constant"):
        rosta.set_parameter("tool_length", 0.4)
    with pytest.raises(ValueError, match=r"'cart.wheel_radius' = 0.000000 is outside \[0.010000, 1.000000\]"):
        rosta.set_parameter("cart.wheel_radius", 0.0)
    with pytest.raises(ValueError, match="task 'rosta' has no parameter named 'nope' \\(known: cart.wheel_radius"):
        rosta.parameter("nope")


def test_run_settings():
    with pytest.raises(ValueError, match="--estimate names 'bogus', which is no uncertainty group or coordinate"):
        tasc.run("rosta", seconds=1, estimate=["bogus"])
    with pytest.raises(ValueError, match=r"run: seconds: must be a finite number in \(0, 1e\+06\] s, got 0"):
        tasc.run("rosta", seconds=0)
    # The library's checks (loop::validate), named by setting and value, as for `tasc run`.
    with pytest.raises(ValueError, match=r"run: seconds: must be a finite number in \(0, 1e\+06\] s, got 1e\+09"):
        tasc.run("rosta", seconds=1e9)
    with pytest.raises(ValueError, match=r"run: gains a.force_z: must be a finite number in \[0, 10000\] 1/s, got -1"):
        tasc.run("rosta", seconds=1, gains={"a.force_z": -1.0})
    with pytest.raises(ValueError, match=r"run: seconds 3000 x log_rate 100 Hz = 300000 rows of the time series"):
        tasc.run("rosta", seconds=3000)
    with pytest.raises(ValueError, match="no output named 'x.y'"):
        tasc.run("rosta", seconds=1, gains={"x.y": 1.0})
    with pytest.raises(ValueError, match=r"run: sensor_timing b,c: rate must be a finite number in \(0, 100000\] Hz, got nan"):
        tasc.run("rosta", seconds=1, sensor_timing=[("b,c", float("nan"), 0.04)])
    with pytest.raises(ValueError, match=r"run: sensor_timing b: latency must be a finite number in \[0, 1\] s, got -0.01"):
        tasc.run("rosta", seconds=1, sensor_timing=[("b", 30, -0.01)])
    with pytest.raises(ValueError, match="run: sensor timing names 'zz', which matches no measurement"):
        tasc.run("rosta", seconds=1, sensor_timing=[("zz", 30, 0.04)])
    with pytest.raises(ValueError, match=r"run: limits.joint_velocity: must be a finite number in \(0, 100\] rad/s, got nan"):
        tasc.run("rosta", seconds=1, limits={"joint_velocity": float("nan")})
    with pytest.raises(ValueError, match="run: limits: unknown key 'joint_speed'"):
        tasc.run("rosta", seconds=1, limits={"joint_speed": 1.0})
    with pytest.raises(ValueError, match="task 'rosta' has no actuator named 'arm.q0'"):
        tasc.run("rosta", seconds=1, actuator_limits={"arm.q0": {"velocity": 1.0}})
    with pytest.raises(ValueError, match=r"run: limits.actuators.wheel.left.acceleration: must be a finite number"):
        tasc.run("rosta", seconds=1, actuator_limits={"wheel.left": {"acceleration": 1e300}})


def test_kernel_errors():
    k = tasc.Kernel("rosta")
    t = tasc.Task("rosta")
    with pytest.raises(RuntimeError, match=r"call start\(q, y_ref\) before step"):
        k.step(t.nominal_q, np.zeros(11), dt=1e-3)
    with pytest.raises(ValueError, match="estimate names 'nothing'"):
        tasc.Kernel("rosta", estimate=["nothing"])
    cell = tasc.SimulatedCell("rosta")
    q, z, valid = cell.read()
    k.start(q, cell.targets)
    with pytest.raises(ValueError, match=r"z must have shape \(11,\) for task 'rosta', got shape \(10,\)"):
        k.step(q, z[:10], valid, 1e-3)
    with pytest.raises(ValueError, match=r"valid must have shape \(11,\)"):
        k.step(q, z, valid[:3], 1e-3)
    with pytest.raises(ValueError, match="dt must be finite and > 0"):
        k.step(q, z, valid, 0.0)
    z[2] = np.nan
    with pytest.raises(ValueError, match=r"z\[2\] is not finite"):
        k.step(q, z, valid, 1e-3)
    with pytest.raises(ValueError, match="task 'rosta' has no output named 'b.w'"):
        k.set_gain("b.w", 1.0)
    with pytest.raises(ValueError, match="command must have shape"):
        cell.write(np.zeros(3), 1e-3)


def test_complex_arrays_are_rejected(rosta):
    """numpy would drop the imaginary part silently: a ValueError names the argument."""
    q, f, u = rosta.nominal_q, rosta.nominal_f, rosta.nominal_u
    with pytest.raises(ValueError, match=r"chi_q: expected an array of 9 numbers, got an array of dtype complex128 \(not real numbers\)"):
        rosta.evaluate(q.astype(complex), f, u)
    with pytest.raises(ValueError, match=r"chi_f: expected an array of 24 numbers, got an array of dtype complex128"):
        rosta.evaluate(q, [complex(1, 2)] * 24, u)
    with pytest.raises(ValueError, match=r"chi_u: expected an array of 30 numbers, got an array of dtype <U1"):
        rosta.resolve_features(q, ["a"] * 30)
    cell = tasc.SimulatedCell("rosta")
    qc, z, valid = cell.read()
    k = tasc.Kernel("rosta")
    k.start(qc, cell.targets)
    with pytest.raises(ValueError, match=r"z: expected an array of 11 numbers, got an array of dtype complex128"):
        k.step(qc, z + 1j, valid, 1e-3)


def test_kernel_period_fault_and_reset():
    """A step with dt far above the nominal period is a fault that leaves the kernel working."""
    cell = tasc.SimulatedCell("rosta")
    k = tasc.Kernel("rosta", period=1e-3)
    q, z, valid = cell.read()
    k.start(q, cell.targets)
    for _ in range(5):
        cmd, rep = k.step(q, z, valid, 1e-3)
        assert rep["faults"] == 0
    cmd, rep = k.step(q, z, valid, 1e300)
    assert rep["faults"] & tasc.FAULT_PERIOD
    assert not cmd.any()
    k.reset_faults()
    cmd, rep = k.step(q, z, valid, 1e-3)
    assert rep["latched"] == 0
    assert cmd.any()
    with pytest.raises(ValueError, match=r"period must be in \(0, 1\] s"):
        tasc.Kernel("rosta", period=0.0)


def test_kernel_ages_are_checked_naming_the_measurement():
    """age and fresh are per measurement; an age is finite seconds >= 0 (ValueError naming it)."""
    cell = tasc.SimulatedCell("rosta")
    k = tasc.Kernel("rosta")
    q, z, valid = cell.read()
    k.start(q, cell.targets)
    age = np.zeros(11)
    for bad, text in ((np.nan, r"age\[5\] is not finite \(nan\)"), (np.inf, r"age\[5\] is not finite \(inf\)"),
                      (-0.001, r"age\[5\] \(measurement c\.u\) is -0\.001: an age is finite seconds >= 0")):
        age[5] = bad
        with pytest.raises(ValueError, match=text):
            k.step(q, z, valid, 1e-3, age=age)
    with pytest.raises(ValueError, match=r"age must have shape \(11,\) for task 'rosta', got shape \(3,\)"):
        k.step(q, z, valid, 1e-3, age=np.zeros(3))
    with pytest.raises(ValueError, match=r"fresh must have shape \(11,\) for task 'rosta', got shape \(2,\)"):
        k.step(q, z, valid, 1e-3, fresh=[True, False])
    # Refused before the kernel ran: nothing latched.
    cmd, rep = k.step(q, z, valid, 1e-3, age=np.zeros(11), fresh=np.ones(11, dtype=bool))
    assert rep["latched"] == 0 and rep["stale"] == 0
