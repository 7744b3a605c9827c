"""Invariance of the exact core under time scaling ``s -> s/k`` and under plant gain.

If ``T_k(s) = T(s/k)`` then ``y_k(t/k) = y(t)`` for the step response, ``h_k(t/k) = k h(t)``
for the impulse response, the poles are ``k p``, the Matignon verdict and margin are
unchanged and the margins keep GM and PM with their frequencies times ``k``. These are exact
mathematical identities, so the reference is the same code on the unscaled system; what is
tested is that no tolerance, grid or default inside the core is absolute (issue 11: with
``k = 1e-4`` an absolute cluster tolerance lumped distinct poles and the step of
``1/(s^1.5 + k^1.5)`` was off by 4e-6). ``k`` spans 1e-6 .. 1e6; the bound is ``1e-10``
of ``max |y|``. Also: the loop of ``c G`` with ``C / c`` is the loop of ``G`` with ``C``.
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fracapprox as fa

REL = 1e-10
log_k = st.floats(min_value=-6.0, max_value=6.0, allow_nan=False)


def scaled(T: fa.FracTF, k: float) -> fa.FracTF:
    """``T(s / k)``."""
    T = fa.frac(T)
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


def close(a, b, ref):
    a, b = np.asarray(a), np.asarray(b)
    bound = REL * np.max(np.abs(ref))
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    assert np.max(np.abs(a - b)) <= bound, (np.max(np.abs(a - b)), bound)


@st.composite
def loops(draw):
    """Random fractional loop ``G = K / ((tau s^a + 1)(s^2/w^2 + 2 z s/w + 1))``,
    ``C = kp + kd s^m`` (stable closed loops only)."""
    a = draw(st.sampled_from([Fraction(1, 2), Fraction(3, 4), Fraction(5, 4), Fraction(3, 2)]))
    m = draw(st.sampled_from([Fraction(1, 4), Fraction(1, 2), Fraction(1)]))
    tau = draw(st.floats(0.1, 3.0))
    w = draw(st.floats(0.5, 5.0))
    z = draw(st.floats(0.05, 0.7))
    K = draw(st.floats(0.2, 3.0))
    kp = draw(st.floats(0.1, 2.0))
    # any kd in [0, 1], and subnormal ones explicitly (kd = 2.2e-311 overflowed margins' corner
    # frequencies before they were computed in logarithms)
    kd = draw(st.one_of(st.floats(0.0, 1.0), st.sampled_from([2.2e-311, 5e-324, 1e-300])))
    G = fa.FracTF(K, {a: tau, 0: 1.0}) * fa.FracTF(1.0, [1 / w**2, 2 * z / w, 1.0])
    C = fa.FracTF({0: kp, m: kd} if kd > 0 else {0: kp}, 1.0)
    return G, C


def example_loops():
    G1 = fa.plants.example1()
    C1a, _ = fa.partial_cancel(G1, 20)
    G2 = fa.plants.example2()
    C1b, _ = fa.partial_cancel(G2, 5)
    return [
        (G1, fa.pid(0.1, kd=0.5) * C1a, np.array([0.05, 0.3, 1.0, 5.0, 20.0, 40.0])),
        (G2, fa.pid(5.0, kd=2.0) * C1b, np.array([0.01, 0.1, 0.5, 2.0, 6.0])),
    ]


EXAMPLES = example_loops()


def check_loop(G, C, t, k):
    L0 = fa.closed_loop(G, C)
    Lk = fa.closed_loop(scaled(G, k), scaled(C, k))
    s0, sk = fa.stability(L0.T), fa.stability(Lk.T)
    assert s0.stable and sk.stable
    assert abs(sk.margin - s0.margin) <= REL * s0.margin
    np.testing.assert_allclose(np.sort_complex(sk.poles / k), np.sort_complex(s0.poles),
                               rtol=1e-10, atol=0)
    r0, rk = L0.step(t), Lk.step(t / k)
    close(rk.outputs["y"], r0.outputs["y"], r0.outputs["y"])
    close(rk.outputs["u"], r0.outputs["u"], r0.outputs["u"])
    y0, yk = fa.step(L0.T, t), fa.step(Lk.T, t / k)
    close(yk.outputs, y0.outputs, y0.outputs)
    # the error estimate is scale-free too, up to the round-off noise of the Newton residuals
    # |D(p)| / |D'(p)| it contains (one factor 10 either way)
    ratio = yk.error_estimate / y0.error_estimate
    assert np.all((ratio > 0.1) & (ratio < 10)), ratio
    h0, hk = fa.impulse(L0.T, t), fa.impulse(Lk.T, t / k)
    close(hk.outputs / k, h0.outputs, h0.outputs)
    # gm, pm and their frequencies (sm is not compared here; its refinement was 95 % of the
    # time of this check on the paper's loops)
    m0 = fa.margins(G * C, modulus_margin=False)
    mk = fa.margins(scaled(G, k) * scaled(C, k), modulus_margin=False)
    for a, b in ((mk.gm_db, m0.gm_db), (mk.pm_deg, m0.pm_deg)):
        assert a == b or abs(a - b) <= 1e-9 * abs(b), (a, b)
    for a, b in ((mk.w_pc, m0.w_pc), (mk.w_gc, m0.w_gc)):
        assert (np.isnan(a) and np.isnan(b)) or abs(a / k - b) <= 1e-9 * abs(b), (a, b)


@settings(max_examples=8, deadline=None)
@given(loops(), log_k)
def test_random_fractional_loops_are_scale_invariant(loop, lk):
    G, C = loop
    assume(fa.stability(fa.closed_loop(G, C).T).stable)
    check_loop(G, C, np.geomspace(0.05, 30.0, 9), 10.0**lk)


@pytest.mark.parametrize("i", [0, 1], ids=["example1", "example2"])
@settings(max_examples=3, deadline=None)
@given(lk=log_k)
def test_paper_loops_are_scale_invariant(i, lk):
    G, C, t = EXAMPLES[i]
    check_loop(G, C, t, 10.0**lk)


@pytest.mark.parametrize("kd", [2.2e-311, 5e-324, 1e-300])
def test_margins_with_a_negligible_derivative_gain(kd):
    # issue 11: hypothesis drew kd = 2.2e-311 and margins overflowed (|c_k / c_k+1| of the
    # corner frequencies). The kd s^0.5 term acts only above ~1e600 rad/s, so the margins
    # are those of the loop without it (the reference: the same code at kd = 0, and
    # python-control's margin for the integer-order factor checked in test_margins)
    G = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0}) * fa.FracTF(1.0, [0.25, 0.3, 1.0])
    ref = fa.margins(G * fa.FracTF(0.5, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = fa.margins(G * fa.FracTF({0: 0.5, Fraction(1, 2): kd}, 1.0))
    assert m.gm_db == pytest.approx(ref.gm_db, rel=1e-12)
    assert m.w_pc == pytest.approx(ref.w_pc, rel=1e-12)
    assert m.pm_deg == ref.pm_deg and m.omega_range == ref.omega_range


@pytest.mark.parametrize("k", [1e-6, 1e-4, 1e-2, 1e4, 1e6])
def test_fractional_first_order_at_every_scale(k):
    # issue 11: 1/(s^1.5 + k^1.5) at k = 1e-4 gave 1.0153049 at t = 1e5 (true 1.0153005,
    # mpmath Talbot; the same reference the k = 1 system has, since y_k(t/k) = y(t))
    T = fa.FracTF(1.0, {Fraction(3, 2): 1.0, 0: k**1.5})
    r = fa.step(T, [10.0 / k])
    assert abs(r.outputs[0] * k**1.5 - 1.0153005150308994) <= 1e-12


@settings(max_examples=6, deadline=None)
@given(loops(), st.floats(min_value=-6.0, max_value=6.0))
def test_plant_gain_moved_into_the_controller(loop, lc):
    G, C = loop
    c = 10.0**lc
    L0 = fa.closed_loop(G, C)
    assume(fa.stability(L0.T).stable)
    Lc = fa.closed_loop(c * G, C * (1.0 / c))
    t = np.geomspace(0.05, 30.0, 7)
    r0, rc = L0.step(t), Lc.step(t)
    close(rc.outputs["y"], r0.outputs["y"], r0.outputs["y"])
    # u of the scaled controller is u / c
    close(rc.outputs["u"] * c, r0.outputs["u"], r0.outputs["u"])
    assert fa.stability(Lc.T).margin == pytest.approx(fa.stability(L0.T).margin, rel=REL)


# ------------------------------------------------ compare / choose_order, times and bands scaled
# method="lsq" (numpy least squares): the conic solvers behind "minimax"/"optimal" stop at
# their own tolerance, and eps-level differences of the scaled data move their answer by about
# 3e-10 of max|y| (measured on Example 1, order 8): below any fit error, above 1e-10.

_EX1 = EXAMPLES[0]
_T_CMP = np.linspace(0.0, 20.0, 401)


def _ex1_parts(k):
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    return scaled(G, k), scaled(fa.pid(0.1, kd=0.5), k), scaled(C1, k)


@settings(max_examples=2, deadline=None)
@given(lk=log_k)
def test_compare_and_choose_order_are_scale_invariant(lk):
    k = 10.0**lk
    G0, C20, C10 = _ex1_parts(1.0)
    Gk, C2k, C1k = _ex1_parts(k)
    band = (7.2e-3, 1e3)
    a0 = fa.approximate(C10, order=8, band=band, method="lsq")
    ak = fa.approximate(C1k, order=8, band=(band[0] * k, band[1] * k), method="lsq")
    np.testing.assert_allclose(np.sort_complex(ak.poles / k), np.sort_complex(a0.poles),
                               rtol=1e-9)
    c0 = fa.compare(G0, C20, C10, a0, _T_CMP)  # default u window, from the loop's crossover
    ck = fa.compare(Gk, C2k, C1k, ak, _T_CMP / k)
    assert ck.u_t_min * k == pytest.approx(c0.u_t_min, rel=1e-9)
    close(ck.y_approx, c0.y_approx, c0.y_exact)
    close(ck.y_exact, c0.y_exact, c0.y_exact)
    sel = _T_CMP >= c0.u_t_min
    close(ck.u_approx[sel], c0.u_approx[sel], c0.u_exact[sel])
    for key in ("y", "u"):
        assert abs(ck.max_abs_error[key] - c0.max_abs_error[key]) <= REL * np.max(
            np.abs(c0.u_exact[sel] if key == "u" else c0.y_exact))
    r0 = fa.choose_order(G0, C20, C10, _T_CMP, 5e-2, method="lsq", orders=(4, 6, 8),
                         objective="simulation")
    rk = fa.choose_order(Gk, C2k, C1k, _T_CMP / k, 5e-2, method="lsq", orders=(4, 6, 8),
                         objective="simulation")
    assert rk.order == r0.order and rk.met == r0.met
    np.testing.assert_allclose(np.array(rk.band) / k, r0.band, rtol=1e-9)
    for row0, rowk in zip(r0.table, rk.table):
        assert abs(row0["err_y"] - rowk["err_y"]) <= REL


# The default search (objective="bound": certified bounds of loop-weighted "optimal" fits, one
# python-control simulation): the order and the simulated error are scale-invariant to 1e-10 of
# max|y| (measured drift 2e-11); the certified bound only to its quadrature tolerance, and the
# fit's residues to the conic solver's (about 1e-8 relative: docs/accuracy.md).
@settings(max_examples=2, deadline=None)
@given(lk=log_k)
def test_default_choose_order_is_scale_invariant(lk):
    k = 10.0**lk
    t = np.linspace(0.0, 40.0, 801)
    r0 = fa.choose_order(*_ex1_parts(1.0), t, 1e-3)
    rk = fa.choose_order(*_ex1_parts(k), t / k, 1e-3)
    assert r0.met and rk.order == r0.order and rk.met == r0.met
    np.testing.assert_allclose(np.array(rk.band) / k, r0.band, rtol=1e-9)
    assert len(rk.table) == len(r0.table)
    for row0, rowk in zip(r0.table, rk.table):
        assert row0["order"] == rowk["order"]
        # only the order whose bounds meet tol is simulated (the others: NaN, with a note)
        assert np.isnan(row0["err_y"]) == np.isnan(rowk["err_y"])
        if not np.isnan(row0["err_y"]):
            assert abs(row0["err_y"] - rowk["err_y"]) <= REL  # max|y| of Example 1's step: ~1
            assert rowk["bound_y"] >= rowk["err_y"]
        assert rowk["bound_y"] == pytest.approx(row0["bound_y"], rel=1e-3)
        assert rowk["bound_u"] == pytest.approx(row0["bound_u"], rel=1e-3)
    assert not np.isnan(r0.table[-1]["err_y"])  # the chosen order was simulated


# ------------------------------------------------ integer-order loops: python-control's path
@st.composite
def integer_loops(draw):
    """Random integer-order loop: ``G = K / ((tau s + 1)(s^2/w^2 + 2 z s/w + 1))`` or the
    double integrator ``K / s^2``; ``C`` a PID with a filtered derivative (``u`` biproper,
    with a direct part) or an ideal PD (``u`` improper: an impulse at 0, smooth after)."""
    K = draw(st.floats(0.2, 3.0))
    if draw(st.booleans()):
        tau, w, z = draw(st.floats(0.1, 3.0)), draw(st.floats(0.5, 5.0)), draw(st.floats(0.05, 0.7))
        G = fa.FracTF(K, [tau, 1.0]) * fa.FracTF(1.0, [1 / w**2, 2 * z / w, 1.0])
    else:
        G = fa.FracTF(K, [1.0, 0.0, 0.0])
    kp, kd = draw(st.floats(0.2, 2.0)), draw(st.floats(0.5, 2.0))
    if draw(st.booleans()):
        # ki = 0 or a real integral gain: a subnormal ki (hypothesis drew 4.9e-324) puts a
        # pole at -5e-324, which the exact core cannot isolate from the origin (noted as a
        # limit of its own, not of the python-control path tested here)
        ki = draw(st.one_of(st.just(0.0), st.floats(0.05, 0.5)))
        C = fa.pid(kp, ki=ki, kd=kd, tau=draw(st.floats(0.01, 0.2)))
    else:
        C = fa.pid(kp, kd=kd)
    return G, C


@settings(max_examples=10, deadline=None)
@given(integer_loops(), log_k)
def test_random_integer_order_loops_are_scale_invariant(loop, lk):
    # python-control's path of an integer-order loop against the contour inversion of the
    # unscaled loop (an independent method, exact to ~1e-13): y and u at every time scale.
    # Before each system was put on its own time scale, G = 1/s^2 with a filtered PID at
    # k = 1e-6 gave u = -4.7e20 for 0 with an estimate of 3e43
    G, C = loop
    k = 10.0**lk
    L0 = fa.closed_loop(G, C)
    assume(fa.stability(L0.T).stable and fa.stability(L0.T).margin > 1e-3)
    t = np.geomspace(0.05, 30.0, 9)
    ref = L0.step(t, method="contour")
    rk = fa.closed_loop(scaled(G, k), scaled(C, k)).step(t / k)
    assert rk.method == "python-control"
    close(rk.outputs["y"], ref.outputs["y"], ref.outputs["y"])
    close(rk.outputs["u"], ref.outputs["u"], ref.outputs["u"])
    # the estimates bound the error against the reference (within its own estimate) and
    # do not grow with the time unit (3e43 before): they follow the conditioning of the
    # realisation python-control builds for the normalised system, whose remaining scale
    # k / sigma lies in [2^-1/2, 2^1/2] (sigma a power of two), so they are not equal at
    # every k (14x apart between k = 1 and 10 on one drawn loop); 1e3 either way is
    # far from the unnormalised path's growth with k
    r1 = L0.step(t)
    for est, got, want, e1, eref in (
            (rk.error_y, rk.outputs["y"], ref.outputs["y"], r1.error_y, ref.error_y),
            (rk.error_u, rk.outputs["u"], ref.outputs["u"], r1.error_u, ref.error_u)):
        assert np.all(np.abs(got - want) <= est + eref)
        assert np.all((est / e1 > 1e-3) & (est / e1 < 1e3)), est / e1
