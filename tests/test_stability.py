"""Exact stability (Matignon) and principal-sheet poles.

References: the paper's printed statements (Example 2 without the canceller is
unstable), closed forms for s^a + c, python-control's poles for integer
orders, and mpmath.polyroots at 40 digits on the polynomial in w = s^q.
"""

from __future__ import annotations

import math
import warnings
from fractions import Fraction

import control
import mpmath as mp
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.exact._matignon import Stability

EX1 = [(15, (0.1, 0.5)), (20, (0.1, 0.5)), (25, (0.1, 0.5)), (2, (0.05, 0.05))]
EX2 = [4, 5, 6, (3, 2, 4)]


def ex1_loop(v, gains):
    _, P = fa.partial_cancel(fa.plants.example1(), v)
    return fa.feedback(fa.pid(gains[0], kd=gains[1]) * P)


def ex2_loop(v):
    _, P = fa.partial_cancel(fa.plants.example2(), v)
    return fa.feedback(fa.pid(5, kd=2) * P)


def mp_principal_poles(T: fa.FracTF, dps: int = 40) -> np.ndarray:
    """Independent oracle: mpmath.polyroots of the polynomial in w = s^(1/N)."""
    D = T.den
    N = math.lcm(*(e.denominator for e in D.exponents))
    deg = int(D.degree * N)
    coefs = [mp.mpf(0)] * (deg + 1)
    for c, e in D.terms():
        coefs[int(e * N)] = mp.mpf(c)
    with mp.workdps(dps):
        roots = mp.polyroots(coefs, maxsteps=500, extraprec=400, asc=True)
        return np.array([complex(w**N) for w in roots if abs(mp.arg(w)) <= mp.pi / N])


def match(a: np.ndarray, b: np.ndarray) -> float:
    assert len(a) == len(b), (a, b)
    return max(float(np.min(np.abs(b - p)) / abs(p)) for p in a)


@pytest.mark.parametrize("v,gains", EX1)
def test_example1_loops_with_canceller_are_stable(v, gains):
    r = fa.stability(ex1_loop(v, gains))
    assert isinstance(r, Stability)
    assert r.stable and r.margin > 1
    assert r.q == Fraction(1, v) and r.method == "matignon"
    assert np.all(r.poles.real < 0)


@pytest.mark.parametrize("v", EX2)
def test_example2_loops_with_canceller_are_stable(v):
    r = fa.stability(ex2_loop(v))
    assert r.stable and fa.is_stable(ex2_loop(v))


def test_example2_without_canceller_is_unstable_with_papers_poles():
    r = fa.stability(ex2_loop(1))
    assert not r.stable and r.margin < 1
    rhp = r.unstable_poles
    assert len(rhp) == 4
    for target in (46.9 + 217.4j, 14.6 + 24.1j):
        for p in (target, target.conjugate()):
            assert np.min(np.abs(rhp - p)) < 0.06
    ref = control.poles(ex2_loop(1).to_control())
    assert match(r.poles, ref) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize(
    "loop",
    [lambda: ex1_loop(20, (0.1, 0.5)), lambda: ex2_loop(5), lambda: ex1_loop(2, (0.05, 0.05))],
)
def test_poles_agree_with_mpmath(loop):
    T = loop()
    r = fa.stability(T)
    assert match(r.poles, mp_principal_poles(T)) < 1e-12
    assert r.residual < 1e-13


def test_dissimilar_degrees_pole_agreement_between_methods():
    T = ex2_loop((3, 2, 4))
    a = fa.stability(T)
    b = fa.stability(T, method="argument-principle")
    assert a.q == Fraction(1, 12) and a.degree == 108
    assert b.method == "argument-principle"
    assert match(a.poles, b.poles) < 1e-10
    assert a.stable == b.stable


@pytest.mark.parametrize(
    "num,den",
    [
        ([1], [1, 2, 3]),
        ([1, 1], [1, 0.35, 140]),           # lightly damped
        ([2, 1], [1, 3, 3, 1]),             # triple pole
        ([1], [1, -1, 4]),                  # unstable pair
        ([1, 0.2], [1, 0.1, 50, 0.5, 100]),
    ],
)
def test_integer_order_poles_match_python_control(num, den):
    G = control.tf(num, den)
    r = fa.stability(fa.frac(G))
    ref = control.poles(G)
    tol = 1e-5 if den == [1, 3, 3, 1] else 1e-12  # a triple root is only ~eps^(1/3) accurate
    assert match(r.poles, ref) < tol
    assert r.stable == bool(np.all(ref.real < 0))


@pytest.mark.parametrize("a", ["1/2", "9/10", "3/2", "403/400", "5/2", "7/3"])
@pytest.mark.parametrize("method", ["matignon", "argument-principle"])
def test_closed_form_poles_and_margin_of_s_power_a_plus_c(a, method):
    # D = s^a + c: principal zeros c^(1/a) exp(+-i pi (2k+1)/a) with |(2k+1) pi / a| < pi;
    # Matignon margin min|arg w|/(q pi/2) = 2/a; stable iff a < 2.
    a = Fraction(a)
    c = 3.0
    T = fa.FracTF(1, {a: 1.0, 0: c})
    r = fa.stability(T, method=method)
    ks = [k for k in range(-5, 5) if abs((2 * k + 1) / a) < 1]
    ref = np.array(
        [c ** (1 / float(a)) * np.exp(1j * math.pi * (2 * k + 1) / float(a)) for k in ks]
    )
    if ref.size:
        assert match(r.poles, ref) < 1e-12
    else:
        assert r.poles.size == 0
    assert r.stable == (a < 2)
    if method == "matignon":
        assert r.margin == pytest.approx(2 / float(a), rel=1e-12)


def test_auto_switches_to_argument_principle_above_max_degree():
    # degree 403 in w; two zeros close to the negative real axis
    T = fa.FracTF(1, {Fraction(403, 400): 1.0, Fraction(1, 400): 1e-3, 0: 2.0})
    r = fa.stability(T)
    assert r.method == "argument-principle"
    m = fa.stability(T, max_degree=500)
    assert m.method == "matignon" and m.degree == 403
    assert match(r.poles, m.poles) < 1e-10


def test_pole_at_origin_is_reported_and_unstable():
    r = fa.stability(fa.plants.example1())  # the plant itself has an integrator
    assert not r.stable and r.margin == 0
    assert np.any(r.poles == 0)
    paper = np.array([0, -0.2, -0.1772 + 11.8109j, -0.1772 - 11.8109j])
    assert match(r.poles[r.poles != 0], paper[1:]) < 5e-4


def test_margin_is_matignon_ratio():
    r = fa.stability(ex1_loop(20, (0.1, 0.5)))
    # every principal pole p gives |arg p| / (pi/2) >= margin, with equality for the worst one
    ratios = np.abs(np.angle(r.poles)) / (math.pi / 2)
    assert r.margin == pytest.approx(float(ratios.min()), rel=1e-9)


@pytest.mark.parametrize(
    "kwargs,match_",
    [({"method": "roots"}, "method"), ({"max_degree": 0}, "max_degree")],
)
def test_bad_arguments(kwargs, match_):
    with pytest.raises(ValueError, match=match_):
        fa.stability(ex2_loop(5), **kwargs)


@pytest.mark.parametrize(
    "T",
    [fa.FracTF({-1: 1.0}, 1.0),            # 1/s written with a negative numerator exponent
     fa.s ** Fraction(-1, 2),               # 1/s^(1/2): step response 2 sqrt(t/pi), unbounded
     fa.FracTF({Fraction(-1, 3): 2.0, 0: 1.0}, [1, 1])],  # (1 + 2 s^(-1/3))/(s + 1)
)
def test_negative_numerator_exponent_is_a_pole_at_the_origin(T):
    # regression: the pole at s = 0 hidden in a negative numerator exponent was ignored and
    # these were reported stable
    r = fa.stability(T)
    assert not r.stable and r.margin == 0 and np.any(r.poles == 0)


def test_negative_exponents_cleared_from_both_sides():
    # 1/(1 + 1/s) = s/(s + 1) (python-control: one pole at -1) and
    # s^-1/(1 + s^-1) = 1/(s + 1): stable, no pole at the origin
    for T in (fa.FracTF(1.0, {-1: 1.0, 0: 1.0}), fa.FracTF({-1: 1.0}, {-1: 1.0, 0: 1.0})):
        r = fa.stability(T)
        assert r.stable
        np.testing.assert_allclose(r.poles, control.poles(control.tf([1, 0], [1, 1])),
                                   rtol=1e-14)


def test_max_degree_accepts_numpy_integers():
    assert fa.stability(ex2_loop(5), max_degree=np.int64(10)).method == "argument-principle"
    with pytest.raises(ValueError, match="max_degree"):
        fa.stability(ex2_loop(5), max_degree=True)


def mp_newton_principal_poles(T: fa.FracTF, dps: int = 30) -> np.ndarray:
    """Independent oracle, cheaper than polyroots for degrees ~100: every root of the
    polynomial in w = s^(1/N) from numpy's unscaled companion matrix (np.polynomial, not
    the scaled one of fracapprox), each refined by Newton's method in mpmath at ``dps``
    digits; the refined roots must stay distinct (none lost to a neighbour)."""
    D = T.den
    N = math.lcm(*(e.denominator for e in D.exponents))
    deg = int(D.degree * N)
    asc = np.zeros(deg + 1)
    for c, e in D.terms():
        asc[int(e * N)] = c
    w0 = np.polynomial.Polynomial(asc / np.max(np.abs(asc))).roots()
    with mp.workdps(dps):
        cm = [mp.mpf(float(c)) for c in asc]
        ws = []
        for w in w0:
            w = mp.mpc(complex(w))
            for _ in range(40):
                f, fp = mp.polyval(cm, w, derivative=True, asc=True)
                step = f / fp
                w -= step
                if abs(step) < mp.mpf(10) ** (3 - dps) * abs(w):
                    break
            ws.append(w)
        distinct = min((abs(a - b) / abs(a) for i, a in enumerate(ws) for b in ws[i + 1:]),
                       default=1.0)
        assert distinct > 1e-8, "two Newton runs converged to the same root"
        return np.array([complex(w**N) for w in ws if abs(mp.arg(w)) <= mp.pi / N])


@pytest.mark.parametrize(
    "loop",
    [lambda v=v, g=g: ex1_loop(v, g) for v, g in EX1 + [(1, (0.1, 0.5)), (1, (0.05, 0.05))]]
    + [lambda v=v: ex2_loop(v) for v in EX2 + [1]],
)
def test_every_paper_loop_poles_agree_with_mpmath_newton(loop):
    # all paper loops (Example 1: v = 15, 20, 25, 2 and v = 1; Example 2: v = 4, 5, 6,
    # (3, 2, 4) and v = 1): same principal poles, both ways round, to 1e-12
    T = loop()
    r = fa.stability(T)
    ref = mp_newton_principal_poles(T)
    assert match(r.poles, ref) < 1e-12 and match(ref, r.poles) < 1e-12
    assert r.stable == bool(np.all(ref.real < 0))


@pytest.mark.parametrize(
    "den",
    [{0: -1.7111726585356295, 2: -0.38399949737023115},   # -(0.384 s^2 + 1.71): +-2.11j
     {0: 18.55785462530063, 2: 1.1892531633542947},
     {0: 1.0, 1: 1.0, 2: 1.0, 3: 1.0},                      # (s + 1)(s^2 + 1)
     {0: 1.0, 2: 2.0, 4: 1.0}],                             # (s^2 + 1)^2
)
def test_poles_on_the_imaginary_axis_are_not_stable(den):
    # regression: the verdict followed the sign of the rounding error of Re p (-2.5e-32 gave
    # "stable" for the first one); closed form: these have poles exactly on the axis
    r = fa.stability(fa.FracTF(1.0, den))
    assert not r.stable and r.unstable_poles.size >= 2
    np.testing.assert_allclose(r.unstable_poles.real, 0, atol=1e-11)


@pytest.mark.parametrize(
    "den",
    [{0: -1e-6, Fraction(1, 7): 1.0, 1: 1.0},    # RHP pole ~1e-42: outside the old [e^-50, e^50]
     {0: 1e-200, 1: 1.0, 2: 1e200},              # poles 1e-200 exp(+-2 pi i / 3)
     {0: 1e200, 1: 1.0, 2: 1e-200},              # poles 1e200 exp(+-2 pi i / 3)
     {0: 0.010558365169183048, 1: 69.633029945315,
      Fraction(11, 5): -0.029878184407751262, Fraction(14, 5): -4.073997772616587}],
)
def test_argument_principle_wide_scales_and_close_pairs(den):
    # regressions of the argument principle: a zero with |s| < 2e-22 was outside its annulus
    # (reported stable), extreme coefficients overflowed exp (warnings, lost zeros), and a
    # close pair -1.5e-4 +- 1.7e-12j was merged by an absolute tolerance
    T = fa.FracTF(1.0, den)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = fa.stability(T, method="argument-principle")
    if abs(math.log10(abs(den[0]))) < 100:
        ref = mp_newton_principal_poles(T, dps=60)
    else:  # c (t^2 + t + 1) with t = s / rho, rho = sqrt(c0 / c2): closed form
        rho = math.sqrt(den[0]) / math.sqrt(den[2])
        ref = rho * np.exp(2j * math.pi / 3 * np.array([1, -1]))
    assert match(r.poles, ref) < 1e-9 and match(ref, r.poles) < 1e-9
    assert r.stable == bool(np.all(ref.real < 0))


def _random_commensurate_dens(n: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        N = int(rng.integers(1, 9))
        ks = sorted(set(rng.integers(0, 3 * N + 1, size=int(rng.integers(2, 6))).tolist()) | {0})
        if len(ks) >= 2:
            out.append({Fraction(k, N): float(rng.choice([1, -1, 1, 1]) * 10 ** rng.uniform(-2, 2))
                        for k in ks})
    return out


@pytest.mark.parametrize("den", _random_commensurate_dens(30, seed=7))
def test_random_commensurate_both_methods_match_mpmath(den):
    # random signs and scales (stable and unstable, zeros near the cut and near 0)
    T = fa.FracTF(1.0, den)
    ref = mp_newton_principal_poles(T)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for method in ("matignon", "argument-principle"):
            r = fa.stability(T, method=method)
            assert len(r.poles) == len(ref), method
            if len(ref):
                assert match(r.poles, ref) < 1e-8, method
            assert r.stable == bool(np.all(ref.real < -1e-10 * np.abs(ref))), method
