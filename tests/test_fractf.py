"""FracTF / FracPoly: exact exponents, arithmetic, conversion, evaluation accuracy."""

from __future__ import annotations

from fractions import Fraction

import control
import mpmath as mp
import mpref
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fracapprox import (
    ExponentError,
    FracPoly,
    FracTF,
    canceller,
    exponent,
    frac,
    partial_cancel,
    plants,
    s,
)

RNG = np.random.default_rng(12345)
# complex test points: 10 decades of modulus, all principal-sheet angles (|arg| < pi)
MODULI = np.logspace(-4, 6, 41)
ANGLES = np.array([-0.999 * np.pi, -2.0, -np.pi / 2, -0.3, 0.0, 0.7, np.pi / 2, 2.5])
POINTS = (MODULI[:, None] * np.exp(1j * ANGLES[None, :])).ravel()


# ------------------------------------------------------------------ exponents
@pytest.mark.parametrize(
    "given_, expected",
    [(0.05, Fraction(1, 20)), (0.5, Fraction(1, 2)), (1.25, Fraction(5, 4)), (2, Fraction(2)),
     ("1/20", Fraction(1, 20)), (" 3/7 ", Fraction(3, 7)), (Fraction(2, 3), Fraction(2, 3)),
     (np.float64(0.1), Fraction(1, 10)), (np.int64(3), Fraction(3))],
)
def test_exact_exponents(given_, expected):
    assert exponent(given_) == expected
    # the same conversion happens inside FracPoly
    assert FracPoly({given_: 1.0}).exponents == (expected,)


def test_third_as_float_rejected_naming_exponent_tol():
    with pytest.raises(ExponentError, match="exponent_tol"):
        exponent(0.3333333333333333)
    with pytest.raises(ExponentError, match="exponent_tol"):
        FracTF({0.3333333333333333: 1.0}, 1)
    assert exponent(1 / 3, exponent_tol=1e-12) == Fraction(1, 3)
    assert FracTF({1 / 3: 1.0}, 1, exponent_tol=1e-12).num.exponents == (Fraction(1, 3),)


@pytest.mark.parametrize("bad", ["one half", "1/0x", float("nan"), float("inf"), True, None])
def test_bad_exponents(bad):
    with pytest.raises(ExponentError, match="exponent"):
        exponent(bad)


# --------------------------------------------------------------- construction
def test_term_merging_and_zero_dropping():
    p = FracPoly([(1.0, "1/2"), (2.0, 0.5), (3.0, 0), (-3.0, Fraction(0))])
    assert p.exponents == (Fraction(1, 2),)
    np.testing.assert_array_equal(p.coefficients, [3.0])
    # sums merge equal exponents
    q = FracPoly({Fraction(1, 3): 1.0}) + FracPoly({Fraction(2, 6): 2.0, 1: 1.0})
    assert q.as_dict() == {Fraction(1, 3): 3.0, Fraction(1): 1.0}


def test_constructor_forms_agree():
    a = FracTF([2.0, 1.0], [1.0, 3.0, 2.0])
    b = FracTF({1: 2.0, 0: 1.0}, {2: 1.0, 1: 3.0, 0: 2.0})
    c = FracTF([(2.0, 1), (1.0, 0)], [(1.0, 2), (3.0, 1), (2.0, 0)])
    d = (2 * s + 1) / (s**2 + 3 * s + 2)
    for x in (b, c, d):
        np.testing.assert_allclose(x(POINTS), a(POINTS), rtol=1e-14)


def test_issue_expression_equals_example1():
    H = 335.17 * (1 + s / 8.3257) / (s**4 + 0.55437 * s**3 + 139.6 * s**2 + 27.91 * s)
    x = POINTS
    expected = 335.17 * (1 + x / 8.3257) / (x**4 + 0.55437 * x**3 + 139.6 * x**2 + 27.91 * x)
    np.testing.assert_allclose(H(x), expected, rtol=1e-12)
    assert H.is_integer_order and H.relative_degree == 3


def test_fractional_power_of_s():
    h = s ** Fraction(1, 20)
    assert h.num.exponents == (Fraction(1, 20),)
    x = POINTS
    np.testing.assert_allclose(h(x), np.exp(np.log(x) / 20), rtol=1e-14)
    g = (s / 8.2) ** Fraction(1, 20)
    np.testing.assert_allclose(g(x), np.exp(np.log(x / 8.2) / 20), rtol=1e-13)
    with pytest.raises(TypeError, match="integer powers"):
        (s + 1) ** Fraction(1, 2)


def test_integer_powers_and_reciprocal():
    H = (s + 2) / (s**2 + s + 1)
    x = POINTS[:50]
    np.testing.assert_allclose((H**3)(x), H(x) ** 3, rtol=1e-12)
    np.testing.assert_allclose((H**-2)(x), H(x) ** -2, rtol=1e-12)
    np.testing.assert_allclose((H**0)(x), np.ones_like(x), rtol=0, atol=0)
    np.testing.assert_allclose(H.reciprocal()(x), 1 / H(x), rtol=1e-14)
    # integral-valued float / Fraction exponents are integer powers for any FracTF
    for n in (2.0, Fraction(4, 2), -1.0):
        np.testing.assert_allclose((H**n)(x), H(x) ** float(n), rtol=1e-12)


# ---------------------------------------------------------------- arithmetic
_OPS = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "/": lambda a, b: a / b,
}


def _ops_reference(op, a, b):
    return _OPS[op](a, b)


@pytest.mark.parametrize("op", ["+", "-", "*", "/"])
def test_arithmetic_with_numbers_both_sides(op):
    H = (s ** Fraction(1, 2) + 2) / (s + 3)
    x = POINTS
    for k in (2, 2.5, np.float64(-1.5), np.int32(4)):
        np.testing.assert_allclose(_ops_reference(op, H, k)(x), _ops_reference(op, H(x), k),
                                   rtol=1e-13)
        np.testing.assert_allclose(_ops_reference(op, k, H)(x), _ops_reference(op, k, H(x)),
                                   rtol=1e-13)


@pytest.mark.parametrize("op", ["+", "-", "*", "/"])
def test_arithmetic_with_control_tf_both_sides(op):
    H = 1 / (s ** Fraction(3, 2) + 0.5 * s ** Fraction(1, 2) + 1)
    G = control.tf([1, 2], [1, 3, 5])
    x = POINTS
    gx = G(x)
    np.testing.assert_allclose(_ops_reference(op, H, G)(x), _ops_reference(op, H(x), gx),
                               rtol=1e-12)
    # control.TransferFunction.__truediv__ raises TypeError on unknown types instead of
    # returning NotImplemented (python-control 0.10.2), so tf / FracTF needs frac(tf)
    left = frac(G) if op == "/" else G
    right = _ops_reference(op, left, H)
    assert isinstance(right, FracTF)
    np.testing.assert_allclose(right(x), _ops_reference(op, gx, H(x)), rtol=1e-12)


def test_unary_minus_and_complex_rejected():
    H = 1 / (s + 1)
    np.testing.assert_allclose((-H)(POINTS), -H(POINTS), rtol=0)
    with pytest.raises(TypeError, match="real"):
        H + 1j


finite = st.floats(min_value=-10, max_value=10, allow_nan=False).filter(lambda c: abs(c) > 1e-3)
exps = st.fractions(min_value=0, max_value=3, max_denominator=6)
polys = st.lists(st.tuples(finite, exps), min_size=1, max_size=4)


@settings(max_examples=60, deadline=None)
@given(polys, polys, polys, polys, st.sampled_from(["+", "-", "*", "/"]))
def test_property_arithmetic_matches_factor_evaluation(n1, d1, n2, d2, op):
    """(A op B)(x) == A(x) op B(x), with A(x), B(x) evaluated term by term directly."""
    def direct(terms, x):
        return sum(c * np.exp(float(a) * np.log(x)) for c, a in terms)

    a_tf, b_tf = FracTF(FracPoly(n1), FracPoly(d1)), FracTF(FracPoly(n2), FracPoly(d2))
    if a_tf.num.is_zero or b_tf.num.is_zero or a_tf.den.is_zero or b_tf.den.is_zero:
        return
    x = np.array([0.3 + 0.4j, 1.7 - 0.2j, -2.0 + 0.5j, 0.05j, 3.0])
    av = direct(n1, x) / direct(d1, x)
    bv = direct(n2, x) / direct(d2, x)
    got = _ops_reference(op, a_tf, b_tf)(x)
    want = _ops_reference(op, av, bv)
    # cancellation in sums: tolerance relative to the size of the operands
    scale = np.abs(av) + np.abs(bv) if op in "+-" else np.abs(want)
    ok = np.isfinite(want) & (scale < 1e8) & (scale > 1e-8)
    assert np.all(np.abs(got[ok] - want[ok]) <= 1e-9 * scale[ok] + 1e-300)


# ---------------------------------------------------------------- conversion
@pytest.mark.parametrize(
    "sys",
    [control.tf([1], [1, 1]), control.tf([-4.906, -0.5884, 335.17], [1, 0.55437, 139.6, 27.91, 0]),
     control.tf([2, 0, 1], [1, 4, 6, 4, 1]), control.tf([3.0], [1.0])],
)
def test_control_round_trip(sys):
    H = FracTF.from_control(sys)
    assert frac(sys)(1j).real == pytest.approx(H(1j).real, rel=1e-15)
    w = np.logspace(-3, 3, 61)
    resp = control.frequency_response(sys, w)
    np.testing.assert_allclose(H.frequency_response(w).response, resp.complex.ravel(), rtol=1e-12)
    back = H.to_control()
    np.testing.assert_allclose(control.frequency_response(back, w).complex.ravel(),
                               resp.complex.ravel(), rtol=1e-12)


def test_to_control_negative_exponents_cleared():
    H = (1 + 1 / s) / (s + 2)  # = (s + 1) / (s (s + 2))
    T = H.to_control()
    x = POINTS[:40]
    np.testing.assert_allclose(T(x), (x + 1) / (x * (x + 2)), rtol=1e-12)


def test_from_statespace():
    ss = control.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]])
    np.testing.assert_allclose(frac(ss)(POINTS), 2 / (POINTS + 1), rtol=1e-12)


def test_frequency_response_fields():
    H = 10 / (s + 1) ** 3
    w = np.logspace(-2, 3, 200)
    fr = H.frequency_response(w)
    np.testing.assert_allclose(fr.magnitude, 10 / (1 + w**2) ** 1.5, rtol=1e-12)
    np.testing.assert_allclose(fr.phase, -3 * np.degrees(np.arctan(w)), rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(fr.magnitude_db, 20 * np.log10(10 / (1 + w**2) ** 1.5), rtol=1e-12)
    mag, phase, omega = fr
    np.testing.assert_array_equal(omega, w)
    # python-control (wrapped phase) agrees once unwrapped
    ref = control.frequency_response(H.to_control(), w)
    np.testing.assert_allclose(fr.phase, np.degrees(np.unwrap(ref.phase.ravel())), atol=1e-9)


# ---------------------------------------------------------------- accuracy
def _mp_example2(x):
    return mpref.polyval(mpref.mpf_list(mpref.EX2_NUM), x) / mpref.polyval(
        mpref.mpf_list(mpref.EX2_DEN), x)


def _mp_c1(x, z, v):
    return 1 / mpref.q_factor(x, z, v)


def _relerr(got, ref):
    return np.array([float(abs(mp.mpc(g) - r) / abs(r)) for g, r in zip(got, ref)])


def test_example2_plant_accuracy_over_10_decades():
    mp.mp.dps = mpref.DPS
    G = plants.example2()
    x = POINTS
    ref = [_mp_example2(mp.mpc(complex(v))) for v in x]
    err = _relerr(G(x), ref)
    # measured: max 1.6e-15, median 1.5e-16 (grouped Horner); allow a factor ~50
    assert err.max() < 1e-13, err.max()
    assert np.median(err) < 1e-14


def test_c1_and_p_accuracy_v20():
    mp.mp.dps = mpref.DPS
    G = plants.example1()
    C1, P = partial_cancel(G, 20)
    z_mp = mpref.positive_real_zeros(mpref.mpf_list(mpref.EX1_NUM))[0]
    x = POINTS
    ref_c1 = [_mp_c1(mp.mpc(complex(v)), z_mp, 20) for v in x]
    assert _relerr(C1(x), ref_c1).max() < 1e-13
    bn, an = mpref.mpf_list(mpref.EX1_NUM), mpref.mpf_list(mpref.EX1_DEN)
    # P = C1 G exactly (in exact arithmetic): reference C1_mp * G_mp
    ref_p = [r * mpref.polyval(bn, mp.mpc(complex(v))) / mpref.polyval(an, mp.mpc(complex(v)))
             for r, v in zip(ref_c1, x)]
    err = _relerr(P(x), ref_p)
    # near the cancelled zero 1 - (s/z)^(1/20) loses a few digits (measured max 1.7e-14)
    assert np.median(err) < 1e-14
    assert err.max() < 1e-12


def test_canceller_accuracy_example2_dissimilar():
    mp.mp.dps = mpref.DPS
    zs = mpref.positive_real_zeros(mpref.mpf_list(mpref.EX2_NUM))
    C1 = canceller([float(z) for z in zs], (3, 2, 4))
    x = POINTS[::3]
    ref = [1 / (mpref.q_factor(mp.mpc(complex(v)), zs[0], 3)
                * mpref.q_factor(mp.mpc(complex(v)), zs[1], 2)
                * mpref.q_factor(mp.mpc(complex(v)), zs[2], 4)) for v in x]
    assert _relerr(C1(x), ref).max() < 1e-12


def test_evaluation_is_vectorised_and_shape_preserving():
    H = canceller(8.2057, 20)
    x = POINTS.reshape(41, 8)
    out = H(x)
    assert out.shape == (41, 8)
    np.testing.assert_array_equal(out.ravel(), H(POINTS))
    assert isinstance(H(1j), complex | np.complexfloating)


# ---------------------------------------------------------------- properties
def test_commensurate_order_and_degrees():
    C1, P = partial_cancel(plants.example1(), 20)
    assert C1.commensurate_order == Fraction(1, 20)
    assert P.commensurate_order == Fraction(1, 20)
    assert FracTF({Fraction(2, 3): 1, Fraction(1, 2): 1}, 1).commensurate_order == Fraction(1, 6)
    assert FracTF({Fraction(3, 2): 1}, {Fraction(9, 4): 1}).commensurate_order == Fraction(3, 4)
    assert FracTF(5.0).commensurate_order == 1
    _, P2 = partial_cancel(plants.example2(), (3, 2, 4))
    assert P2.commensurate_order == Fraction(1, 12)
    # paper: C(s) = C1 C2 for v = 20 is "almost bi-proper": deg num 1, deg den 19/20
    C = C1 * (0.1 + 0.5 * s)
    assert C.num.degree == 1 and C.den.degree == Fraction(19, 20)
    assert not C.is_proper and C.relative_degree == Fraction(-1, 20)
    assert P.is_proper and P.is_strictly_proper and P.relative_degree == Fraction(59, 20)
    assert (s / (s + 1)).is_proper and not (s / (s + 1)).is_strictly_proper


def test_repr_and_str_readable():
    H = (2 * s ** Fraction(1, 2) + 1) / (s**2 + 3)
    r = repr(H)
    assert r.startswith("FracTF(") and "s^(1/2)" in r and "s^2" in r
    text = str(H)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 3 and set(lines[1].strip()) == {"-"}
    assert "2 s^(1/2) + 1" in lines[0] and "s^2 + 3" in lines[2]
    assert "s - 1" in str(s - 1)


@pytest.mark.parametrize("v", [5, (3, 2, 4)])
def test_example2_p_accuracy_against_mpmath(v):
    mp.mp.dps = mpref.DPS
    G = plants.example2()
    _, P = partial_cancel(G, v)
    zs = mpref.positive_real_zeros(mpref.mpf_list(mpref.EX2_NUM))
    vs = (v,) * 3 if isinstance(v, int) else v
    bn, an = mpref.mpf_list(mpref.EX2_NUM), mpref.mpf_list(mpref.EX2_DEN)
    x = POINTS[::2]
    ref = []
    for val in x:
        X = mp.mpc(complex(val))
        q = 1
        for z, vi in zip(zs, vs):
            q *= mpref.q_factor(X, z, vi)
        ref.append(mpref.polyval(bn, X) / mpref.polyval(an, X) / q)
    err = _relerr(P(x), ref)
    # P is the simplified form prod (1 - (s/z)^(1/v)) G~ with float zeros and deflated G~;
    # measured: median 9e-16, max 2.1e-13 (on the positive real axis next to z = 20)
    assert np.median(err) < 5e-15, np.median(err)
    assert err.max() < 2e-12, err.max()


@pytest.mark.parametrize(
    "given_, expected",
    [(np.float32(0.1), Fraction(1, 10)), (np.float16(0.05), Fraction(1, 20)),
     (np.float32(1.25), Fraction(5, 4))],
)
def test_low_precision_numpy_floats_are_their_short_decimal(given_, expected):
    # regression: np.float32(0.1) was widened to 0.10000000149011612 and rejected
    assert exponent(given_) == expected
    with pytest.raises(ExponentError, match="exponent_tol"):
        exponent(np.float32(1 / 3))
