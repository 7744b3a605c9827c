"""step_info against closed forms and control.step_info (python-control's keys, percent)."""

from __future__ import annotations

import control
import numpy as np
import pytest

import fracapprox as fa


def test_second_order_against_formulas_and_control():
    zeta, wn = 0.3, 2.0
    G = control.tf([wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0, 30, 30001)
    r = fa.step(G, t)
    info = fa.step_info(r)
    # closed form: overshoot exp(-pi zeta / sqrt(1 - zeta^2)), peak time pi / wd
    os_ref = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    np.testing.assert_allclose(info["Overshoot"], 100 * os_ref, rtol=1e-6)  # percent
    np.testing.assert_allclose(info["PeakTime"], np.pi / (wn * np.sqrt(1 - zeta**2)), atol=2e-3)
    np.testing.assert_allclose(info["Peak"], 1 + os_ref, rtol=1e-6)
    assert info["Undershoot"] == 0.0
    ci = control.step_info(G, T=t)  # percent
    np.testing.assert_allclose(info["Overshoot"], ci["Overshoot"], rtol=1e-4)
    np.testing.assert_allclose(info["RiseTime"], ci["RiseTime"], atol=2e-3)
    np.testing.assert_allclose(info["SettlingTime"], ci["SettlingTime"], atol=2e-3)


def test_nmp_undershoot():
    # (1 - s)/(s+1)^2: y = 1 - e^-t - 2 t e^-t, minimum at t = 0.5: 1 - 2 e^-0.5
    G = control.tf([-1, 1], [1, 2, 1])
    t = np.linspace(0, 20, 20001)
    info = fa.step_info(fa.step(G, t))
    np.testing.assert_allclose(info["Undershoot"], 100 * (2 * np.exp(-0.5) - 1), rtol=1e-6)


def test_peak_effort_window_and_errors():
    t = np.linspace(0, 1, 101)
    u = np.r_[np.inf, 1 / t[1:] ** 0.05]
    peak, when = fa.peak_effort(t, u)
    assert when == pytest.approx(0.01) and peak == pytest.approx(0.01 ** -0.05)
    with pytest.raises(ValueError, match="settling"):
        fa.step_info(t, t, settling=2.0)
    with pytest.raises(ValueError, match="final_value"):
        fa.step_info(t, t, final_value=0.0)
    with pytest.raises(TypeError):
        fa.step_info(3.0)


def test_accepts_closed_loop_response():
    G = control.tf([1.0], [1.0, 1.0, 0.0])
    r = fa.closed_loop(G, control.tf([2.0, 1.0], [0.1, 1.0])).step(np.linspace(0, 15, 1501))
    # the response carries its exact final value T(0) = 1 (integrator in G): the same as
    # the samples with final_value=1
    assert r.final_value == 1.0
    assert fa.step_info(r) == fa.step_info(r.t, r.outputs["y"], final_value=1.0)
    assert fa.peak_effort(r) == fa.peak_effort(r.t, r.outputs["u"])


def test_non_numeric_input_named():
    # regression: complex or text input gave numpy's bare "float() argument must be ..."
    with pytest.raises(TypeError, match="resp: t and y must be real"):
        fa.step_info([0.0, 1.0, 2.0], [0.0, 1j, 1.0])
    with pytest.raises(TypeError, match="resp"):
        fa.step_info("ab")


def test_nan_in_a_response_is_an_error_not_a_silent_zero():
    # a NaN sample (failed solve) used to be dropped: undershoot 0, overshoot 0, no complaint
    t = np.linspace(0, 1, 5)
    with pytest.raises(ValueError, match="NaN"):
        fa.step_info(t, np.array([0, np.nan, 1, 1, 1.0]), final_value=1.0)
    with pytest.raises(ValueError, match="NaN"):
        fa.peak_effort(t, np.array([np.inf, np.nan, 1, 1, 1.0]))
    # an infinite initial value (u(0+) of an ideal PD with the canceller) is still ignored
    assert fa.peak_effort(t, np.array([np.inf, 2, 1, 1, 1.0]), t_min=0.0)[0] == 2.0


def test_step_info_of_an_exact_step_response_uses_its_exact_final_value():
    # Example 1's loop on [0, 40] s has not settled to its final value 1 at t = 40 s (its
    # fractional tail): the last sample gave an overshoot of 5.76 % and a settling time of
    # 25.7 s. The response now carries T(0) = 1 (the loop's integral action) and step_info
    # uses it: python-control's own step_info with final_output=1 is the reference.
    import control

    G = fa.plants.example1()
    L = fa.closed_loop(G, fa.pid(0.1, kd=0.5) * fa.partial_cancel(G, 20)[0])
    t = np.linspace(0.0, 40.0, 4001)
    r = L.step(t)
    assert r.final_value == 1.0 and fa.step(L.T, t).final_value == 1.0
    got = fa.step_info(r)
    ref = control.step_info(r.outputs["y"], timepts=r.t, final_output=1.0)
    for key in ("Overshoot", "SettlingTime", "RiseTime", "Undershoot", "SteadyStateValue"):
        assert got[key] == pytest.approx(ref[key], rel=1e-12), key
    assert got["Overshoot"] > 6.8 and got["SettlingTime"] > 30.0
    # samples alone (no final value known) keep python-control's last-sample rule
    assert fa.step_info(r.t, r.outputs["y"])["SteadyStateValue"] == r.outputs["y"][-1]
