"""Dead time as a factor of FracTF: representation, arithmetic, frequency response, refusals,
open-loop responses (a pure shift) and margins (closed forms of K exp(-s tau)/s)."""

from __future__ import annotations

import math
from fractions import Fraction

import control
import numpy as np
import pytest

import fracapprox as fa

s = fa.s


def test_constructors_agree_and_report_the_delay():
    a = fa.FracTF(1, [1, 1], delay=0.5)
    b = fa.delay(0.5) / (s + 1)
    c = fa.frac(control.tf([1], [1, 1]), delay=0.5)
    w = np.array([0.1, 1.0, 7.0])
    for H in (a, b, c):
        assert H.delay == 0.5
        np.testing.assert_allclose(H(1j * w), np.exp(-0.5j * w) / (1j * w + 1), rtol=1e-15)
    assert fa.frac(control.tf([1], [1, 1])).delay == 0.0  # python-control carries none


def test_products_add_delays_and_sums_need_equal_ones():
    G = fa.delay(0.5) / (s + 1)
    C = fa.frac(1 + 1 / s, delay=0.25)
    assert (G * C).delay == 0.75
    assert (G**3).delay == 1.5
    assert (G + G).delay == 0.5
    assert (G / fa.delay(0.5)).delay == 0.0
    assert (0 + G).delay == 0.5
    with pytest.raises(ValueError, match="different dead times"):
        G + C
    with pytest.raises(ValueError, match="prediction"):
        1 / G
    with pytest.raises(ValueError, match="prediction"):
        G**-1
    with pytest.raises(ValueError, match="closed_loop"):
        fa.feedback(G)
    with pytest.raises(ValueError, match="feedback path"):
        fa.feedback(1 / (s + 1), fa.delay(0.1))


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), True, "1"])
def test_bad_delays_are_refused(bad):
    with pytest.raises((ValueError, TypeError), match="delay"):
        fa.delay(bad)


def test_printing_shows_the_exponential():
    G = fa.delay(1.5) / (s + 1)
    assert "exp(-1.5 s)" in str(G)
    assert repr(G) == "FracTF('1' / 's + 1', delay=1.5)"
    assert str(fa.delay(0.5)).strip() == "exp(-0.5 s)"
    # no delay: the printing of before
    assert repr(1 / (s + 1)) == "FracTF('1' / 's + 1')"


def test_to_control_refuses_and_names_pade():
    with pytest.raises(ValueError, match="pade"):
        (fa.delay(1.0) / (s + 1)).to_control()
    H = (fa.delay(1.0) / (s + 1)).without_delay().to_control()
    np.testing.assert_array_equal(H.den[0][0], [1.0, 1.0])


def test_phase_is_exact_on_a_sparse_grid():
    # 100 rad/s apart: an unwrap of the whole phase would lose the turns of exp(-j w tau)
    G = fa.delay(1.0) / (s + 1)
    w = np.array([0.0, 100.0, 200.0, 300.0])
    ph = G.frequency_response(w).phase
    np.testing.assert_allclose(ph, np.degrees(-np.arctan(w) - w), rtol=1e-14, atol=1e-12)
    frd = fa.frd(G, w[1:])
    np.testing.assert_allclose(np.asarray(frd.frdata).ravel(), G(1j * w[1:]), rtol=1e-15)


def test_zero_delay_is_the_delay_free_system():
    G = fa.FracTF(1, [1, 1], delay=0)
    assert repr(G) == repr(1 / (s + 1)) and not G.has_delay
    t = np.linspace(0, 5, 11)
    np.testing.assert_array_equal(fa.step(G, t).outputs, fa.step(1 / (s + 1), t).outputs)
    cl = fa.closed_loop(G, 1 + 1 / s)
    assert cl.delay_loop is None and cl.delay == 0
    np.testing.assert_array_equal(cl.step(t).outputs["y"],
                                  fa.closed_loop(1 / (s + 1), 1 + 1 / s).step(t).outputs["y"])


def test_open_loop_step_is_a_shift():
    t = np.linspace(0, 4, 41)
    r = fa.step(fa.delay(1.0) / (s + 1), t)
    ref = np.where(t >= 1, 1 - np.exp(-(t - 1)), 0.0)
    np.testing.assert_allclose(r.outputs, ref, atol=1e-14)
    H = fa.frac(1 / (s**Fraction(1, 2) + 1), delay=0.5)
    r2 = fa.step(H, t)
    r0 = fa.step(1 / (s**Fraction(1, 2) + 1), t[t >= 0.5] - 0.5)
    np.testing.assert_array_equal(r2.outputs[t >= 0.5], r0.outputs)
    assert np.all(r2.outputs[t < 0.5] == 0)
    ri = fa.impulse(fa.delay(1.0) / (s + 1), t)
    np.testing.assert_allclose(ri.outputs, np.where(t >= 1, np.exp(-(t - 1)), 0.0), atol=1e-14)


def test_forced_response_of_a_delayed_system_is_the_shifted_one():
    t = np.linspace(0, 5, 51)
    u = np.sin(t)
    r = fa.forced_response(fa.delay(1.0) / (s**Fraction(1, 2) + 1), t, u)
    r0 = fa.forced_response(1 / (s**Fraction(1, 2) + 1), t, u)
    np.testing.assert_allclose(r.outputs[10:], r0.outputs[:-10], atol=1e-13)
    assert np.all(r.outputs[:10] == 0)


@pytest.mark.parametrize("K,tau", [(1.0, 1.0), (0.5, 2.0), (0.2, 0.3), (3.0, 0.1)])
def test_margins_of_an_integrator_with_delay_closed_form(K, tau):
    m = fa.margins(fa.frac(K / s, delay=tau))
    assert m.w_gc == pytest.approx(K, rel=1e-13)
    assert m.pm_deg == pytest.approx(90 - math.degrees(K * tau), rel=1e-12, abs=1e-12)
    assert m.w_pc == pytest.approx(math.pi / (2 * tau), rel=1e-13)
    assert m.gm_db == pytest.approx(20 * math.log10(math.pi / (2 * tau * K)), rel=1e-12)
    assert m.dm == pytest.approx(math.pi / (2 * K) - tau, rel=1e-12)


def test_every_phase_crossover_is_found():
    # exp(-s)/s (s + 1)/(s + 1): phase -90 - w deg ... crossovers at w = pi/2 + 2 pi k
    m = fa.margins(fa.delay(1.0) / (s + 1) * (1 + 1 / s))
    w = np.array([c.omega for c in m.crossings if c.kind == "phase"])
    np.testing.assert_allclose(w, math.pi / 2 + 2 * math.pi * np.arange(w.size), rtol=1e-13)


def test_delay_margin_is_where_the_loop_loses_stability():
    G0, C = 1 / (s + 1) ** 2, 2 + 1 / s
    m = fa.margins(fa.frac(G0 * C, delay=0.2))
    assert m.dm > 0
    ok = fa.closed_loop(fa.frac(G0, delay=0.2 + 0.98 * m.dm), C).stability
    bad = fa.closed_loop(fa.frac(G0, delay=0.2 + 1.02 * m.dm), C).stability
    assert ok.stable and not bad.stable and bad.unstable_count == 2


def test_rational_only_tools_refuse_a_delay_instead_of_dropping_it(tmp_path):
    G = fa.delay(1.0) / (s + 1)
    with pytest.raises(ValueError, match="dead time"):
        fa.approximate(fa.frac(s**0.5, delay=1.0), order=3, band=(0.1, 10.0))
    with pytest.raises(ValueError, match="dead time"):
        fa.to_ss(G)
    # save keeps it (a "delay" field; tests/test_delay_compare.py), python-control's loop not
    from fracapprox.loopfit import approximated_loop

    with pytest.raises(ValueError, match="dead time"):
        approximated_loop(G, 1.0, control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))
    # the stability of a delayed FracTF is that of its rational part (exp(-tau s) is entire)
    np.testing.assert_array_equal(fa.stability(G).poles, fa.stability(1 / (s + 1)).poles)
