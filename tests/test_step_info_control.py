"""fa.step_info with python-control's keys and units, on systems, responses and samples."""

from fractions import Fraction

import control as ct
import numpy as np
import pytest

import fracapprox as fa

KEYS = ("RiseTime", "SettlingTime", "SettlingMin", "SettlingMax", "Overshoot", "Undershoot",
        "Peak", "PeakTime", "SteadyStateValue")
TIMES = ("RiseTime", "SettlingTime", "PeakTime")


def test_system_matches_control_on_a_fine_grid():
    G = ct.tf([1], [1, 0.6, 1])
    got = fa.step_info(G)
    # reference: python-control on a 300,001-point grid, final value the DC gain (1)
    t = np.linspace(0, 30, 300_001)
    ref = ct.step_info(ct.step_response(G, t).outputs, timepts=t, final_output=1.0)
    assert abs(ref["RiseTime"] - 1.321) < 1e-3  # the coarse default grid gives 1.163
    for k in KEYS:
        rtol = 1e-2 if k in TIMES else 1e-3
        assert got[k] == pytest.approx(ref[k], rel=rtol, abs=1e-9), k
    assert got["SteadyStateValue"] == 1.0


@pytest.mark.parametrize("kind", ["pair", "positional", "fa", "control"])
def test_same_samples_equal_control_step_info(kind):
    G = ct.tf([2, 1], [1, 0.8, 1.5])
    t = np.linspace(0, 25, 2501)
    r = ct.step_response(G, t)
    y = np.asarray(r.outputs)
    arg = {"pair": ((t, y),), "positional": (t, y), "fa": (fa.step(G, t),),
           "control": (r,)}[kind]
    got = fa.step_info(*arg)
    # samples: python-control's last-sample final value; fracapprox's own step response
    # carries its exact final value, G(0) = 1 / 1.5, and step_info uses it
    ref = ct.step_info(y, timepts=t, **({"final_output": 1 / 1.5} if kind == "fa" else {}))
    for k in KEYS:
        assert got[k] == pytest.approx(ref[k], rel=1e-9, abs=1e-12), k


@pytest.mark.parametrize("make", ["system", "loop", "response", "closed-loop response",
                                  "pair", "control response"])
def test_only_python_control_keys(make):
    """One set of keys, python-control's names and units: no lower-case duplicates (0.1 had
    'Undershoot': 0.835 in percent beside 'undershoot': 0.00835, a fraction)."""
    G, C = ct.tf([1], [1, 1]), ct.tf([2, 1], [1, 0])
    t = np.linspace(0, 10, 1001)
    loop = fa.closed_loop(G, C)
    arg = {"system": loop.T, "loop": loop, "response": fa.step(loop.T, t),
           "closed-loop response": loop.step(t),
           "pair": (t, ct.step_response(ct.feedback(G * C), t).outputs),
           "control response": ct.step_response(ct.feedback(G * C), t)}[make]
    info = fa.step_info(arg)
    assert set(info) == set(KEYS)
    assert set(info) == set(ct.step_info(ct.feedback(G * C), T=t))


def test_fractf_final_value_is_dc_gain():
    s = fa.s
    T = 2 / (s ** Fraction(1, 2) + 1)
    info = fa.step_info(T, t_end=200.0)
    # DC gain 2: the window is too short to reach it (algebraic tail) but the final value is exact
    assert info["SteadyStateValue"] == 2.0
    assert info["Undershoot"] == 0.0


def test_example1_undershoot_in_percent():
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    loop = fa.closed_loop(G, fa.pid(0.1, kd=0.5) * C1)
    t = np.linspace(0, 40, 4001)
    r = loop.step(t)
    info = fa.step_info(r, final_value=1.0)
    assert info["Undershoot"] == pytest.approx(-100 * r.outputs["y"].min(), rel=1e-12)
    assert 0.5 < info["Undershoot"] < 1.5  # percent: about 0.85 %, not 0.0085


def test_statespace_and_bad_systems():
    G = ct.tf([1], [1, 0.6, 1])
    a, b = fa.step_info(ct.ss(G)), fa.step_info(G)
    assert a["RiseTime"] == pytest.approx(b["RiseTime"], rel=1e-3)
    with pytest.raises(ValueError, match="continuous-time"):
        fa.step_info(ct.tf([1], [1, 0.5], 0.1))
    with pytest.raises(ValueError, match="SISO"):
        fa.step_info(ct.rss(2, 2, 1))
    with pytest.raises(ValueError, match="DC gain"):
        fa.step_info(ct.tf([1], [1, 0]))
    with pytest.raises(ValueError, match="t_end"):
        fa.step_info((np.arange(3.0), np.ones(3)), t_end=5.0)


def test_response_that_never_rises_gets_nan_rise_time():
    # a slow first-order response, cut at t = 1 (about 63 %): python-control's step_info
    # raises IndexError (the 90 % level is never reached); ours reports nan there
    t = np.linspace(0, 1, 101)
    y = 1 - np.exp(-t)
    info = fa.step_info(t, y, final_value=1.0)
    assert np.isnan(info["RiseTime"]) and set(info) == set(KEYS)
    assert np.isnan(info["SettlingTime"]) and info["Overshoot"] == 0.0
    assert info["Peak"] == pytest.approx(y[-1]) and info["PeakTime"] == 1.0
    assert info["Undershoot"] == 0.0 and info["SteadyStateValue"] == 1.0
