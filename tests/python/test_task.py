"""Names, sizes, shapes and the Jacobians of the compiled tasks, checked against finite
differences computed here in Python."""
import numpy as np
import pytest

import tasc

TASKS = ["rosta", "tripod_laser"]


def point(t, seed):
    """A point near the nominal one with chi_f resolved from the loop constraints."""
    rng = np.random.default_rng(seed)
    q = t.nominal_q + 0.05 * rng.uniform(-1, 1, t.sizes["q"])
    u = t.nominal_u + 0.005 * rng.uniform(-1, 1, t.sizes["u"])
    f = t.resolve_features(q, u)
    return q, f, u


def test_tasks_listed():
    names = tasc.tasks()
    assert "rosta" in names and "tripod_laser" in names
    assert tasc.__version__


def test_rosta_names_and_sizes():
    t = tasc.Task("rosta")
    s = t.sizes
    assert (s["q"], s["f"], s["u"], s["y"], s["z"], s["l"], s["a"], s["loops"]) == (9, 24, 30, 11, 11, 24, 8, 4)
    assert len(t.robot_names) == 9 and t.robot_names[6:] == ["cart.x_r", "cart.y_r", "cart.psi_r"]
    assert len(t.feature_names) == 24 and len(t.uncertainty_names) == 30
    assert t.output_names[0] == "a.force_z" and t.output_names[7] == "d.range"
    assert len(t.measurement_names) == 11
    assert t.loop_names == ["a", "b", "c", "d"] or len(t.loop_names) == 4
    assert len(t.parameter_names) == s["p"] and "cart.wheel_radius" in t.parameter_names
    assert t.parameter_table["tool_length"]["tunable"] is False
    assert len(t.output_tolerances) == 11 and min(t.output_tolerances) > 0


@pytest.mark.parametrize("name", TASKS)
def test_shapes_are_fixed_c_contiguous_float64(name):
    t = tasc.Task(name)
    s = t.sizes
    q, f, u = point(t, 1)
    e = t.evaluate(q, f, u)
    expect = {"l": (s["l"],), "y": (s["y"],), "z": (s["z"],),
              "L_q": (s["l"], s["q"]), "L_f": (s["l"], s["f"]), "L_u": (s["l"], s["u"]),
              "F_q": (s["y"], s["q"]), "F_f": (s["y"], s["f"]),
              "H_q": (s["z"], s["q"]), "H_f": (s["z"], s["f"])}
    assert set(e) == set(expect)
    for key, shape in expect.items():
        a = e[key]
        assert a.shape == shape, key
        assert a.dtype == np.float64, key
        assert a.flags["C_CONTIGUOUS"], key
        assert np.all(np.isfinite(a)), key
    values_only = t.evaluate(q, f, u, jacobians=False)
    assert set(values_only) == {"l", "y", "z"}
    np.testing.assert_array_equal(values_only["y"], e["y"])
    # chi_f resolved: the loops close.
    assert np.max(np.abs(e["l"])) < 1e-9


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_jacobians_match_finite_differences(name, seed):
    t = tasc.Task(name)
    q, f, u = point(t, seed)
    e = t.evaluate(q, f, u)
    h = 1e-6

    def fd(which, var):
        x = {"q": q, "f": f, "u": u}
        base = x[var]
        cols = []
        for j in range(base.size):
            xp, xm = dict(x), dict(x)
            xp[var] = base.copy()
            xm[var] = base.copy()
            xp[var][j] += h
            xm[var][j] -= h
            cols.append((t.evaluate(xp["q"], xp["f"], xp["u"], jacobians=False)[which]
                         - t.evaluate(xm["q"], xm["f"], xm["u"], jacobians=False)[which]) / (2 * h))
        return np.stack(cols, axis=1)

    nonzero = 0
    for key, which, var in [("L_q", "l", "q"), ("L_f", "l", "f"), ("L_u", "l", "u"),
                            ("F_q", "y", "q"), ("F_f", "y", "f"), ("H_q", "z", "q"), ("H_f", "z", "f")]:
        numeric = fd(which, var)
        exact = e[key]
        scale = max(1.0, float(np.max(np.abs(exact))))
        err = float(np.max(np.abs(numeric - exact))) / scale
        assert err < 1e-6, f"{name} {key}: max error {err:.3e} against central differences"
        nonzero += int(np.any(exact != 0))
    assert nonzero >= 5, "most Jacobian blocks have non-zero entries"


def test_parameters_get_set():
    t = tasc.Task("rosta")
    p0 = t.parameters.copy()
    assert t.parameter("cart.wheel_radius") == pytest.approx(0.1)
    t.set_parameter("cart.wheel_radius", 0.12)
    assert t.parameter("cart.wheel_radius") == 0.12
    assert t.parameters[t.parameter_names.index("cart.wheel_radius")] == 0.12
    p = t.parameters
    p[:] = p0
    t.parameters = p
    np.testing.assert_array_equal(t.parameters, p0)
    assert t.parameter("tool_length") == pytest.approx(0.3)


def test_controller_A_B_and_one_solve():
    t = tasc.Task("rosta")
    q, f, u = point(t, 4)
    e = t.evaluate(q, f, u)
    c = t.controller(q, f, u)
    s = t.sizes
    assert c["A"].shape == (s["y"], s["q"]) and c["B"].shape == (s["y"], s["u"])
    assert c["S"].shape == (s["q"], s["a"]) and c["qa_dot"].shape == (s["a"],)
    # A = F_q - F_f L_f^-1 L_q and B = -F_f L_f^-1 L_u, from the Jacobians with numpy.
    Lf_inv = np.linalg.inv(e["L_f"])
    np.testing.assert_allclose(c["A"], e["F_q"] - e["F_f"] @ Lf_inv @ e["L_q"], atol=1e-9)
    np.testing.assert_allclose(c["B"], -e["F_f"] @ Lf_inv @ e["L_u"], atol=1e-9)
    np.testing.assert_array_equal(c["qa_dot"], np.zeros(s["a"]))  # zero desired rates
    # A consistent right-hand side is reproduced by the solve (no damping needed here).
    x0 = np.linspace(-0.1, 0.1, s["a"])
    rhs = c["A"] @ c["S"] @ x0
    c2 = t.controller(q, f, u, ydot=rhs)
    assert c2["damping"] == 0.0 and c2["rank"] == s["a"]
    np.testing.assert_allclose(c["A"] @ c["S"] @ c2["qa_dot"], rhs, atol=1e-9)
    # An output switched off by weight 0 has no say in the solution.
    w = np.ones(s["y"])
    w[8:] = 0
    c3 = t.controller(q, f, u, ydot=rhs, output_weight=w)
    other = rhs.copy()
    other[8:] += 5.0
    c4 = t.controller(q, f, u, ydot=other, output_weight=w)
    np.testing.assert_array_equal(c3["qa_dot"], c4["qa_dot"])
    c5 = t.controller(q, f, u, ydot=other)
    assert np.max(np.abs(c5["qa_dot"] - c3["qa_dot"])) > 1e-3
