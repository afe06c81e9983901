"""tasc from Python: the compiled tasks, their Jacobians, the controller, the kernel and
the simulated closed loop of `tasc run`.

    import tasc
    tasc.tasks()                              # ['rosta', 'tripod_laser', ...]
    t = tasc.Task("rosta")
    e = t.evaluate(t.nominal_q, t.nominal_f, t.nominal_u)   # dict: l, y, z, L_q, ... H_f
    r = tasc.run("rosta", seconds=20)         # RunResult: r.converged, r["t"], r.summary
    tasc.plotting.plot_result(r, "out")       # the Fig. 4 / Fig. 5 plots of `tasc run`

Bad input raises ValueError (wrong shape, non-finite value, unknown name); a task that
cannot be solved at a point raises RuntimeError.
"""

import json as _json

import numpy as _np

from ._tasc import (  # noqa: F401  (re-exported)
    FAULT_IMPLAUSIBLE_MEASUREMENT,
    FAULT_NON_FINITE_COMMAND,
    FAULT_IMPLAUSIBLE_ROBOT_STATE,
    FAULT_NON_FINITE_INPUT,
    FAULT_PERIOD,
    FAULT_RESOLUTION,
    FAULT_SINGULAR_LOOP,
    Kernel,
    SimulatedCell,
    Task,
    __version__,
    _run,
    tasks,
)
from . import plotting  # noqa: F401

__all__ = ["tasks", "Task", "Kernel", "SimulatedCell", "run", "RunResult", "plotting"]


class RunResult:
    """The outcome of `run`: the summary of `tasc run --json` and the time series.

    r.columns      column names of the time series (as in run.csv)
    r.data         (rows, columns) float64 array
    r["name"]      one column as a 1-D array (r["t"], r["b.u"], r["q.x_r"], ...)
    r.summary      the summary dict, the same content as `tasc run --json`
    r.measurements each measurement's health over the loop's cycles (r.summary["measurements"]):
                   name, source, valid/invalid/stale cycles, max and median age (s), the
                   intervals it was invalid ([from, to], to None: still at the end)
    """

    def __init__(self, raw):
        self.columns = list(raw["columns"])
        self.data = _np.ascontiguousarray(raw["data"], dtype=_np.float64)
        self.summary = _json.loads(raw["json"])
        self.text = raw["text"]
        self.task = raw["task"]
        self.converged = bool(raw["converged"])
        self.cycles = int(raw["cycles"])
        self.faults = int(raw["faults"])
        self.outputs = list(raw["outputs"])
        self.estimated = list(raw["estimated"])
        self.measurements = list(self.summary["measurements"])

    def __getitem__(self, name):
        try:
            k = self.columns.index(name)
        except ValueError:
            raise KeyError(f"no column '{name}' in the time series (columns: {', '.join(self.columns)})") from None
        return _np.ascontiguousarray(self.data[:, k])

    def __repr__(self):
        state = "converged" if self.converged else "NOT converged"
        return f"<tasc.RunResult {self.task}: {state}, {self.cycles} cycles, {self.data.shape[0]} rows>"


def run(task="rosta", seconds=20.0, rate=1000.0, log_rate=100.0, disturbance=0.005, seed=1,
        estimate=("default",), noise=0.0, teach=None, gains=None, uncertainty=None,
        start_offset=None, blackouts=(), sensor_timing=(), limits=None, actuator_limits=None):
    """Runs the simulated closed loop with the settings of `tasc run --fast`.

    estimate: chi_u groups or coordinates ("default": the task's first group, "none").
    teach / gains / uncertainty: dicts NAME -> value (`--teach`, `--gain`, `--uncertainty`).
    blackouts: (names, from, to) tuples, names a list of measurements or prefixes.
    sensor_timing: (names, rate, latency) tuples (`--sensor-timing`): the measurements or
        prefixes, a list or a comma-separated string, read at `rate` Hz, each frame `latency`
        s after its capture, e.g. [("b,c", 30, 0.04)] for the camera's b.u b.v c.u c.v.
    limits: the command limits by kind, a dict with any of joint_velocity, joint_acceleration,
        wheel_velocity, wheel_acceleration (rad/s, rad/s^2; a cell file's `limits:`).
    actuator_limits: per actuator, {"arm.q1": {"velocity": 0.5}, "wheel.left": {"acceleration": 5}}.
    """
    if isinstance(estimate, str):
        estimate = [estimate]
    bl = []
    for b in blackouts:
        names, t0, t1 = b
        bl.append(([names] if isinstance(names, str) else list(names), float(t0), float(t1)))
    st = []
    for names, frame_rate, latency in sensor_timing:
        st.append((names.split(",") if isinstance(names, str) else list(names), float(frame_rate), float(latency)))
    raw = _run(task, float(seconds), float(rate), float(log_rate), float(disturbance), int(seed),
               list(estimate), float(noise), dict(teach or {}), dict(gains or {}), dict(uncertainty or {}),
               [float(v) for v in (start_offset or [])], bl, st,
               {k: float(v) for k, v in (limits or {}).items()},
               {n: {k: float(v) for k, v in a.items()} for n, a in (actuator_limits or {}).items()})
    return RunResult(raw)
