"""Exact time responses against independent references.

References: closed forms (scipy.special.erfcx, damped sinusoid), python-control
for integer orders, and mpmath at 25 digits for the paper's closed loops
(built from the paper's printed coefficients with ``mpref``, poles refined by
``mpmath.findroot``, residues plus the branch-cut integral by ``mpmath.quad``,
cross-checked by ``mpmath.invertlaplace`` Talbot at small t).
"""

from __future__ import annotations

from fractions import Fraction

import control
import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mpref import (
    EX1_DEN,
    EX1_NUM,
    EX2_DEN,
    EX2_NUM,
    mpf_list,
    polyval,
    positive_real_zeros,
    q_factor,
)
from scipy.special import erfcx

import fracapprox as fa
from fracapprox.exceptions import ImproperSystemError, UnstableSystemError

# --------------------------------------------------------------- closed forms


def test_half_order_step_matches_erfcx():
    # L^-1[1/(s (s^0.5 + 1))] = 1 - erfcx(sqrt t)  (erfcx(x) = exp(x^2) erfc(x))
    T = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})
    t = np.linspace(0, 40, 801)
    r = fa.step(T, t)
    ref = 1 - erfcx(np.sqrt(t))
    assert r.method == "contour"
    np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-13)
    assert np.all(np.abs(r.outputs - ref) <= r.error_estimate + 1e-16)
    t_, y_ = r  # unpacks
    assert t_ is r.t and y_ is r[1]
    np.testing.assert_array_equal(y_, r.outputs)


def test_lightly_damped_rational_through_contour():
    # 1/(s(s^2+0.35s+140)): closed form of a second-order step
    wn = np.sqrt(140.0)
    z = 0.35 / (2 * wn)
    wd = wn * np.sqrt(1 - z * z)
    t = np.linspace(0, 40, 2001)
    ref = (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t)))
    ref /= 140.0
    T = fa.FracTF([1.0], [1.0, 0.35, 140.0])
    for method in ("contour", "auto"):
        r = fa.step(T, t, method=method)
        np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-14)
    assert fa.step(T, t).method == "python-control"


def test_impulse_and_response_closed_forms():
    # impulse of 1/(s^0.5 + 1): 1/sqrt(pi t) - erfcx(sqrt t)
    T = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0}) * fa.FracTF(1.0, [1.0, 1.0])
    # T = 1/((s^0.5+1)(s+1)); step of 1/(s+1) part checked via response of F = T/s
    t = np.linspace(0.1, 10, 50)
    r1 = fa.response(fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0}) * fa.FracTF(1.0, [1.0, 0.0]),
                     t)  # a FracTF with the step's 1/s: poles at 0 are allowed in response()
    np.testing.assert_allclose(r1.outputs, 1 - erfcx(np.sqrt(t)), atol=1e-13, rtol=0)
    r2 = fa.response(lambda s: 1 / (s * (np.sqrt(s) + 1)), t)
    np.testing.assert_allclose(r2.outputs, 1 - erfcx(np.sqrt(t)), atol=1e-13, rtol=0)
    # impulse of 1/((s^0.5+1)(s+1)) = convolution; check against mpmath Talbot (no poles)
    mp.mp.dps = 30
    ref = [float(mp.invertlaplace(lambda s: 1 / ((mp.sqrt(s) + 1) * (s + 1)), tt,
                                  method="talbot")) for tt in (0.5, 3.0)]
    np.testing.assert_allclose(fa.impulse(T, [0.5, 3.0]).outputs, ref, atol=1e-13, rtol=0)


def test_double_pole_callable():
    # L^-1[1/((s+1)^2 s^0.5)]: check the double-pole machinery on a callable with a cut,
    # against mpmath's Talbot (no poles off the cut -> mpmath is accurate here)
    p = -0.3 + 4j
    def F(s):
        return 1 / ((s - p) ** 2 * (s - np.conj(p)) ** 2 * np.sqrt(s))
    t = np.array([0.5, 2.0, 8.0])
    r = fa.response(F, t, poles=[p, p, np.conj(p), np.conj(p)])
    mp.mp.dps = 30
    pm = mp.mpc(p.real, p.imag)
    ref = [float(mp.invertlaplace(lambda s: 1 / ((s - pm) ** 2 * (s - mp.conj(pm)) ** 2
                                              * mp.sqrt(s)), tt, method="talbot",
                                  degree=int(1.7 * 4 * tt + 60))) for tt in t]
    np.testing.assert_allclose(r.outputs, ref, atol=1e-13, rtol=0)


@pytest.mark.parametrize("den2", [[1.0, 2.0, 5.0], [1.0, 1.0]])
def test_double_poles_of_a_fractf(den2):
    # step of 1/((s^2+2s+5)^2 (s^0.5+1)) (double pair -1+-2j) and 1/((s+1)^2 (s^0.5+1))
    # (double pole on the branch cut) through the public API (poles from fa.stability, the
    # residue N/D' is infinite there); reference mpmath Talbot (enclosed at these |Im p| t)
    T = fa.FracTF(1.0, den2) ** 2 * fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})
    t = np.array([0.3, 2.0, 7.0])
    r = fa.step(T, t)
    mp.mp.dps = 30
    ref = [float(mp.invertlaplace(lambda s: 1 / (s * polyval(mpf_list(den2), s) ** 2
                                              * (mp.sqrt(s) + 1)), tt, method="talbot",
                                  degree=int(1.7 * 2 * tt + 60))) for tt in t]
    np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-13)
    assert np.all(np.abs(r.outputs - ref) <= r.error_estimate)


# ---------------------------------------------------- integer orders: routing


def test_integer_order_routed_to_python_control_and_agrees():
    G = control.tf([2.0, 1.0], [1.0, 0.4, 9.0, 1.0])
    t = np.linspace(0, 30, 1501)
    r = fa.step(G, t)
    ref = control.step_response(G, T=t).outputs
    assert r.method == "python-control"
    np.testing.assert_array_equal(r.outputs, ref)
    rc = fa.step(G, t, method="contour")
    np.testing.assert_allclose(rc.outputs, ref, rtol=0, atol=1e-11)
    ri = fa.impulse(G, t)
    np.testing.assert_allclose(ri.outputs, control.impulse_response(G, T=t).outputs, atol=1e-14)


def test_integer_order_nonuniform_times():
    G = control.tf([1.0], [1.0, 2.0, 5.0])
    t = np.array([0.0, 0.3, 1.1, 4.0])
    # closed form: step of 1/((s+1)^2+4)
    ref = 0.2 * (1 - np.exp(-t) * (np.cos(2 * t) + 0.5 * np.sin(2 * t)))
    np.testing.assert_allclose(fa.step(G, t).outputs, ref, atol=1e-13, rtol=0)


def test_integer_order_tiny_nonuniform_times_not_taken_as_uniform():
    # regression: np.allclose's atol = 1e-8 called [0, 1e-9, 5e-9, 6e-9] uniform and
    # python-control simulated it on a uniform grid (y(1e-9) reported as 2e-9)
    t = np.array([0.0, 1e-9, 5e-9, 6e-9])
    np.testing.assert_allclose(fa.step(control.tf([1.0], [1.0, 1.0]), t).outputs, -np.expm1(-t),
                               rtol=1e-12, atol=0)


@pytest.mark.parametrize("num, den", [
    ([2.0, 1.0], [1.0, 0.4, 9.0, 1.0]),
    ([140.0], [1.0, 0.35, 140.0]),  # lightly damped
    ([1.0, 0.0, 3.0], np.real(np.poly([-0.1 + 8j, -0.1 - 8j, -1 + 2j, -1 - 2j, -3, -0.2,
                                       -0.05 + 1j, -0.05 - 1j]))),  # order 8
])
def test_integer_order_arbitrary_times_match_control_grid(num, den):
    # regression: times not on a uniform grid from 0 took one python-control call per point
    # (34 s for 4000 points); now one batched matrix exponential. Reference: python-control on
    # a uniform grid, sampled at scattered (non-uniform, not starting at 0) grid points.
    G = control.tf(num, den)
    grid = np.linspace(0, 50, 5001)
    idx = np.array([3, 17, 18, 250, 1999, 4000, 5000])
    for fn, ref_fn in ((fa.step, control.step_response), (fa.impulse, control.impulse_response)):
        ref = ref_fn(G, T=grid).outputs[idx]
        r = fn(G, grid[idx])
        assert r.method == "python-control"
        np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-12 * max(1, np.max(np.abs(ref))))
    r = fa.closed_loop(G, 0.5).step(grid[idx])
    ref = control.step_response(control.feedback(0.5 * G), T=grid).outputs[idx]
    np.testing.assert_allclose(r.outputs["y"], ref, rtol=0, atol=1e-12)


@st.composite
def stable_loops(draw):
    n = draw(st.integers(1, 8))
    poles = []
    while len(poles) < n:
        if n - len(poles) >= 2 and draw(st.booleans()):
            wn = draw(st.floats(0.2, 30.0))
            zeta = draw(st.sampled_from([0.005, 0.02, 0.1, 0.5, 0.9]))
            re, im = -zeta * wn, wn * np.sqrt(1 - zeta**2)
            poles += [complex(re, im), complex(re, -im)]
        else:
            poles.append(complex(-draw(st.floats(0.05, 20.0)), 0))
    den = np.real(np.poly(poles))
    m = draw(st.integers(0, n - 1))
    # numerator coefficients 0 or of size >= 0.01 (subnormal ones break control's tf2ss itself)
    coef = st.one_of(st.just(0.0), st.floats(0.01, 3.0), st.floats(-3.0, -0.01))
    num = np.array([draw(coef) for _ in range(m)] + [den[-1]])
    return num, den


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")  # control's tf2ss of tiny b
@settings(max_examples=30, deadline=None)
@given(stable_loops())
def test_property_contour_matches_python_control(loop):
    num, den = loop
    G = control.tf(num, den)
    t = np.linspace(0, 20, 401)
    ref = control.step_response(G, T=t).outputs
    r = fa.step(G, t, method="contour")
    scale = max(1.0, float(np.max(np.abs(ref))))
    np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-10 * scale)


# ---------------------------------------------------------------- bad input


def test_bad_times_and_systems():
    T = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})
    for bad in ([0, np.nan], [-1.0, 1.0], [1.0, 0.5], [[0, 1]], []):
        with pytest.raises(ValueError, match="t:"):
            fa.step(T, bad)
    with pytest.raises(UnstableSystemError) as exc:
        fa.step(fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: -1.0}), [0, 1])
    assert exc.value.poles is not None and np.all(exc.value.poles.real >= 0)
    # allow_unstable gives the growing response: 1/(s^0.5 - 1) step = e^t erfc(-sqrt t) - 1
    t = np.array([0.5, 1.0, 2.0])
    r = fa.step(fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: -1.0}), t, allow_unstable=True)
    from scipy.special import erfc
    np.testing.assert_allclose(r.outputs, np.exp(t) * erfc(-np.sqrt(t)) - 1, rtol=1e-12)
    with pytest.raises(ImproperSystemError):
        fa.step(fa.FracTF({Fraction(3, 2): 1.0}, {Fraction(1, 2): 1.0, 0: 1.0}), [0, 1])
    with pytest.raises(ImproperSystemError):
        fa.impulse(T * fa.FracTF({Fraction(1, 2): 1.0}), [0, 1])
    with pytest.raises(ValueError, match="method"):
        fa.step(T, [0, 1], method="stehfest")
    with pytest.raises(ValueError, match="initial_value"):
        fa.response(lambda s: 1 / (s + 1), [0.0, 1.0])


def test_initial_values_exact():
    T = fa.FracTF({Fraction(1, 2): 2.0, 0: 1.0}, {Fraction(1, 2): 4.0, 0: 1.0})  # biproper
    assert fa.step(T, [0.0, 1.0]).outputs[0] == 0.5
    U = fa.FracTF({Fraction(1, 20): 1.0}, 1.0) * fa.FracTF(1.0, [1.0, 1.0]) * fa.s
    assert fa.step(U, [0.0, 1.0]).outputs[0] == np.inf  # ~ t^(-1/20) at 0+


# ------------------------------------------- paper loops against mpmath (slow)


def _mp_loop(num, den, v, kp, kd):
    N, D = mpf_list(num), mpf_list(den)
    zs = positive_real_zeros(N)

    def C(s):
        return mp.mpf(kp) + mp.mpf(kd) * s

    def char(s):
        q = mp.mpf(1)
        for z in zs:
            q *= q_factor(s, z, v)
        return q * polyval(D, s) + C(s) * polyval(N, s)

    def numer(s):
        return C(s) * polyval(N, s)

    return char, numer


def _mp_step(char, numer, poles0, ts):
    """1 + sum of residues + branch-cut integral (T(0) = 1: the plants have an integrator)."""
    poles = [mp.findroot(char, mp.mpc(complex(p)), verify=False) for p in poles0]
    res = [numer(p) / (p * mp.diff(char, p)) for p in poles]
    pts = {mp.mpf(0), mp.mpf(1), mp.mpf(10), mp.mpf(100), mp.mpf(1000), mp.inf}
    for p in poles:  # resolve the peaks of poles close to the cut
        if p.real < 0:
            for k in (-10, -1, 0, 1, 10):
                x = -p.real + k * abs(p.imag)
                if x > 0:
                    pts.add(x)
    pts = sorted(pts)
    out = []
    for t in ts:
        tt = mp.mpf(t)
        y = 1 + sum((r * mp.exp(p * tt)).real for r, p in zip(res, poles))

        def g(x, tt=tt):
            s = mp.mpc(-x, 0)
            return mp.exp(-x * tt) * (numer(s) / char(s) / s).imag

        out.append(float(y - mp.quad(g, pts) / mp.pi))
    return np.array(out)


@pytest.mark.slow
@pytest.mark.parametrize(
    "example, v, kp, kd, ts",
    [
        (1, 20, 0.1, 0.5, [0.5, 10.0, 40.0]),
        (2, 5, 5.0, 2.0, [0.5, 2.0, 6.0]),
    ],
)
def test_paper_loops_against_mpmath(example, v, kp, kd, ts):
    mp.mp.dps = 20
    G = fa.plants.example1() if example == 1 else fa.plants.example2()
    num, den = (EX1_NUM, EX1_DEN) if example == 1 else (EX2_NUM, EX2_DEN)
    _, P = fa.partial_cancel(G, v)
    T = fa.feedback(fa.pid(kp, kd=kd) * P)
    char, numer = _mp_loop(num, den, v, kp, kd)
    ref = _mp_step(char, numer, fa.stability(T).poles, ts)
    r = fa.step(T, np.array(ts))
    np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-10)
    assert np.all(np.abs(r.outputs - ref) <= r.error_estimate)
    # small t: mpmath Talbot, independent of the poles
    char_t = lambda s: numer(s) / char(s) / s  # noqa: E731
    t0 = 0.05 if example == 1 else 0.02
    ref0 = float(mp.invertlaplace(char_t, t0, method="talbot", degree=60))
    assert abs(fa.step(T, np.array([t0])).outputs[0] - ref0) <= 1e-10


def test_response_with_sinusoidal_input_poles_on_axis():
    # y = L^-1[1/((s^0.5+1)(s^2+1))]: poles of the input at +-j are allowed in response();
    # reference mpmath Talbot (the poles +-j are enclosed at these small |Im p| t)
    F = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0}) * fa.FracTF(1.0, [1.0, 0.0, 1.0])
    t = np.array([0.5, 3.0, 20.0])
    r = fa.response(F, t)
    mp.mp.dps = 30
    ref = [float(mp.invertlaplace(lambda s: 1 / ((mp.sqrt(s) + 1) * (s * s + 1)), tt,
                                  method="talbot", degree=int(1.7 * tt + 60))) for tt in t]
    np.testing.assert_allclose(r.outputs, ref, atol=1e-13, rtol=0)
    assert np.all(np.abs(r.outputs - ref) <= r.error_estimate)


def test_bad_callable_and_overflow_raise_instead_of_nan():
    # regressions: these returned nan (or a near-zero number for a scalar F) silently
    for m in ("auto", "dehoog", "talbot"):
        with pytest.raises(TypeError, match="F: expected a vectorised"):
            fa.response(lambda s: 1.0, [1.0], method=m)
        with pytest.raises(ValueError, match="F: not finite"):
            fa.response(lambda s: s * np.nan, [1.0], method=m)
    # Example 2 (degree 9 + fractional) overflows at the |s| ~ 1e40 reached for t = 1e-40
    _, P = fa.partial_cancel(fa.plants.example2(), 5)
    T = fa.feedback(fa.pid(5, kd=2) * P)
    with pytest.raises(ValueError, match="t = 0"):
        fa.step(T, [1e-40, 1.0])


def test_zero_fractional_system_has_zero_response():
    # regression: 0 * T with fractional exponents raised "the zero transfer function has no
    # relative degree" (the integer-order zero worked)
    Z = fa.FracTF(0.0, {Fraction(1, 2): 1.0, 0: 1.0})
    for fn in (fa.step, fa.impulse, fa.response):
        for m in ("auto", "dehoog", "talbot"):
            np.testing.assert_array_equal(fn(Z, [0.0, 0.5, 3.0], method=m).outputs, 0.0)


def test_python_control_error_estimate_covers_long_recursions():
    # regression: the estimate was 1000 eps max|y| whatever the grid; python-control's
    # recursion accumulates round-off: 6e-12 after 4e5 steps of this mode (estimate was 4e-13)
    wn, z = 100.0, 1e-5
    G = control.tf([wn**2], [1.0, 2 * z * wn, wn**2])
    t = np.linspace(0, 2000, 400001)
    r = fa.step(G, t)
    assert r.method == "python-control"
    mp.mp.dps = 30
    W, Z = mp.mpf(wn), mp.mpf("1e-5")
    WD = W * mp.sqrt(1 - Z * Z)
    idx = np.arange(t.size - 4000, t.size, 97)
    ref = np.array([float(1 - mp.exp(-Z * W * tt) * (mp.cos(WD * tt) + Z / mp.sqrt(1 - Z * Z)
                                                      * mp.sin(WD * tt)))
                    for tt in (mp.mpf(x) for x in t[idx])])
    err = np.abs(r.outputs[idx] - ref)
    assert np.all(err <= r.error_estimate[idx])
    assert np.max(err) < 1e-10


def test_negative_exponents_do_not_hide_a_pole_at_the_origin():
    # regression: s**-1 / (s + 1) = 1 / (s (s + 1)) has a pole at 0 (fa.stability says so), but
    # step() looked at the denominator only and returned the ramp without UnstableSystemError
    with pytest.raises(UnstableSystemError):
        fa.step(fa.FracTF({-1: 1.0}, [1.0, 1.0]), [0.0, 1.0])
    t = np.array([0.5, 1.0, 3.0])  # s**-1 / (s + 1) with allow_unstable: t - 1 + e^-t
    r = fa.step(fa.FracTF({-1: 1.0}, [1.0, 1.0]), t, allow_unstable=True)
    np.testing.assert_allclose(r.outputs, t - 1 + np.exp(-t), atol=1e-13)
    # s**(-1/2) / (1 + s**(-1/2)) = 1 / (s**(1/2) + 1): step 1 - erfcx(sqrt t)
    T = fa.FracTF({Fraction(-1, 2): 1.0}, {0: 1.0, Fraction(-1, 2): 1.0})
    np.testing.assert_allclose(fa.step(T, t).outputs, 1 - erfcx(np.sqrt(t)), atol=1e-13, rtol=0)


def test_error_estimate_covers_poles_left_to_the_contour_at_small_t():
    # regression: relative degree 2.6, y(0.1) = 3e-4; the poles -2.15 +- 0.39j are left to the
    # contour at small t and cost 2e-14 absolute, where the estimate (relative to the tiny
    # integrand) was 2e-16. Reference mpmath Talbot (no poles with large |Im p| t).
    den = {0: 0.78057, Fraction(7, 5): 1.99572, Fraction(8, 5): 2.58737, Fraction(13, 5): 1.86023}
    T = fa.FracTF(den[0], den)
    t = np.array([0.02, 0.1, 0.5])
    r = fa.step(T, t)
    mp.mp.dps = 30

    def F(s):
        d = mp.mpf(den[0]) + sum(mp.mpf(c) * mp.exp(mp.mpf(e.numerator) / e.denominator
                                                     * mp.log(s)) for e, c in den.items() if e)
        return mp.mpf(den[0]) / (s * d)

    ref = np.array([float(mp.invertlaplace(F, tt, method="talbot", degree=100)) for tt in t])
    np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-13)
    assert np.all(np.abs(r.outputs - ref) <= r.error_estimate)
