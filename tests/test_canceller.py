"""nmp_zeros, canceller, partial_cancel, q_factor: the paper's numbers and identities."""

from __future__ import annotations

from fractions import Fraction

import control
import mpmath as mp
import mpref
import numpy as np
import pytest

from fracapprox import (
    FracTF,
    UnsupportedZeroError,
    canceller,
    frac,
    nmp_zeros,
    partial_cancel,
    plants,
    q_factor,
    s,
)
from fracapprox.exact._cancellation import polynomial_roots

MODULI = np.logspace(-4, 6, 31)
ANGLES = np.array([-0.99 * np.pi, -1.2, -0.4, 0.0, 0.4, np.pi / 2, 2.9])
POINTS = (MODULI[:, None] * np.exp(1j * ANGLES[None, :])).ravel()


def test_example1_nmp_zero_paper():
    # paper Section III: z = 8.2057
    z = nmp_zeros(plants.example1())
    assert z.shape == (1,)
    assert round(float(z[0]), 4) == 8.2057
    # and against mpmath at 40 digits
    mp.mp.dps = mpref.DPS
    ref = mpref.positive_real_zeros(mpref.mpf_list(mpref.EX1_NUM))
    assert float(z[0]) == pytest.approx(float(ref[0]), rel=1e-14)


def test_example2_nmp_zeros_paper():
    # paper Section III: z1 = 400.0282, z2 = 45.0015, z3 = 19.9982 (descending)
    z = nmp_zeros(plants.example2())
    np.testing.assert_array_equal(np.round(z, 4), [400.0282, 45.0015, 19.9982])
    mp.mp.dps = mpref.DPS
    ref = [float(r) for r in mpref.positive_real_zeros(mpref.mpf_list(mpref.EX2_NUM))]
    np.testing.assert_allclose(z, ref, rtol=1e-13)


def test_nmp_zeros_accepts_control_tf():
    G = control.tf([-1, 3], [1, 2, 1])  # zero at 3
    np.testing.assert_allclose(nmp_zeros(G), [3.0], rtol=1e-15)


def test_example1_poles_and_damping_paper():
    # paper: poles 0, -0.2, -0.1772 +- 11.8109j, damping 0.0150 (from the denominator)
    G = plants.example1()
    den = mpref.mpf_list(mpref.EX1_DEN)
    mp.mp.dps = mpref.DPS
    ref = sorted(mpref.polyroots(den[:-1]) + [mp.mpc(0)], key=lambda r: (float(r.real),
                                                                          float(r.imag)))
    p = polynomial_roots(np.array([1.0, 0.55437, 139.6, 27.91, 0.0]))
    p = np.array(sorted(p, key=lambda r: (r.real, r.imag)))
    np.testing.assert_allclose(p, [complex(r) for r in ref], rtol=1e-13, atol=1e-15)
    # the paper's printed numbers, to their printed precision
    np.testing.assert_array_equal(np.round(np.sort(p.real[np.abs(p.imag) < 1e-9]), 4),
                                  [-0.2, 0.0])
    cplx = p[p.imag > 1e-9][0]
    assert round(cplx.real, 4) == -0.1772 and round(cplx.imag, 4) == 11.8109
    assert round(-cplx.real / abs(cplx), 4) == 0.0150
    # numpy's roots of the same polynomial (independent method) agree
    np.testing.assert_allclose(np.sort_complex(np.roots(G.to_control().den[0][0])),
                               np.sort_complex(p), atol=1e-12)


def test_polynomial_roots_example2_against_mpmath():
    mp.mp.dps = mpref.DPS
    coefs = np.array([float(c) for c in mpref.EX2_DEN])
    got = polynomial_roots(coefs)
    ref = np.array([complex(r) for r in mpref.polyroots(mpref.mpf_list(mpref.EX2_DEN))] + [0j])
    for r in ref:
        assert np.min(np.abs(got - r)) <= 1e-10 * max(abs(r), 1.0)


@pytest.mark.parametrize("z", [0.3, 8.2057, 400.0282])
@pytest.mark.parametrize("v", [1, 2, 5, 20])
def test_q_identity(z, v):
    # paper eq. 2: Q_{z,v}(s) * (1 - (s/z)^(1/v)) == 1 - s/z
    Q = FracTF(q_factor(z, v))
    lhs = Q * (1 - (s / z) ** Fraction(1, v))
    x = POINTS
    want = 1 - x / z
    got = lhs(x)
    np.testing.assert_allclose(got, want, rtol=1e-12 * v, atol=1e-13 * v)
    # and Q itself, term by term on the principal branch
    direct = sum(np.exp((k / v) * np.log(x / z)) for k in range(v))
    np.testing.assert_allclose(Q(x), direct, rtol=1e-13 * v)


def test_canceller_v1_is_one():
    C1 = canceller(8.2057, 1)
    np.testing.assert_array_equal(C1(POINTS), np.ones_like(POINTS))
    C1, P = partial_cancel(plants.example1(), 1)
    np.testing.assert_array_equal(C1(POINTS), np.ones_like(POINTS))
    G = plants.example1()
    np.testing.assert_allclose(P(POINTS), G(POINTS), rtol=1e-11)


def test_canceller_formula_dissimilar():
    zs, vs = [400.0282, 45.0015, 19.9982], (3, 2, 4)
    C1 = canceller(zs, vs)
    x = POINTS
    ref = 1 / np.prod([sum(np.exp(k / v * np.log(x / z)) for k in range(v))
                       for z, v in zip(zs, vs)], axis=0)
    np.testing.assert_allclose(C1(x), ref, rtol=1e-12)
    assert C1.commensurate_order == Fraction(1, 12)


@pytest.mark.parametrize(
    "plant, v",
    [("example1", 2), ("example1", 15), ("example1", 20), ("example1", 25),
     ("example2", 4), ("example2", 5), ("example2", 6), ("example2", (3, 2, 4))],
)
def test_partial_cancel_p_equals_c1_g(plant, v):
    G = getattr(plants, plant)()
    C1, P = partial_cancel(G, v)
    x = POINTS
    direct = C1(x) * G(x)
    scale = np.abs(direct)
    ok = scale > 0
    # P = prod (1 - (s/z_i)^(1/v_i)) G~: equal to rounding; near the zeros the
    # difference 1 - (s/z)^(1/v) is ill-conditioned in both forms
    rel = np.abs(P(x) - direct)[ok] / scale[ok]
    assert np.median(rel) < 1e-14
    assert rel.max() < 1e-9
    # P's numerator is the simplified form: exponents multiples of 1/v_i only, degree of G~
    vs = (v,) * 3 if isinstance(v, int) else v
    n_zeros = 1 if plant == "example1" else 3
    lcm = int(np.lcm.reduce(vs[:n_zeros]))
    assert all((e * lcm).denominator == 1 for e in P.num.exponents)
    assert P.den.same_as(G.den)
    assert P.num.degree == G.num.degree - n_zeros + sum(Fraction(1, vi) for vi in vs[:n_zeros])


def test_partial_cancel_given_zeros_and_control_tf():
    G = control.tf([-1, 2], [1, 3, 2, 0])  # 2 - s = 2 (1 - s/2)
    C1, P = partial_cancel(G, 4, zeros=[2.0])
    x = POINTS
    want = 2 * (1 - np.exp(0.25 * np.log(x / 2))) / (x**3 + 3 * x**2 + 2 * x)
    np.testing.assert_allclose(P(x), want, rtol=1e-11)
    np.testing.assert_allclose(P(x), C1(x) * frac(G)(x), rtol=1e-9)


@pytest.mark.parametrize(
    "factors, expected",
    [([(1.0, 2)], [1.0, 1.0]), ([(3.0, 2), (50.0, 1)], [50.0, 3.0, 3.0]),
     ([(1.0, 3)], [1.0, 1.0, 1.0]), ([(7.0, 4)], [7.0] * 4)],
)
def test_repeated_real_zeros(factors, expected):
    # prod (1 - s/z)^m: an m-fold zero splits into a complex cluster in floating point;
    # it must come back as m real copies (not as "complex zeros")
    num = 1
    for z, m in factors:
        num = num * (1 - s / z) ** m
    G = num / (s + 1) ** 5
    zs = nmp_zeros(G)
    np.testing.assert_allclose(zs, expected, rtol=1e-10)
    C1, P = partial_cancel(G, 3)
    x = POINTS[np.abs(POINTS) < 1e3]
    direct = C1(x) * G(x)
    want = 1.0
    for z, m in factors:
        want = want * (1 - np.exp(np.log(x / z) / 3)) ** m
    want = want / (x + 1) ** 5
    np.testing.assert_allclose(P(x), want, rtol=1e-8)
    np.testing.assert_allclose(P(x), direct, rtol=1e-8)


def test_close_complex_pair_stays_complex():
    # (s - 3)^2 + 1e-6: zeros 3 +- 0.001j, genuinely complex (spread 3e-4 >> 1e-6)
    G = ((s - 3) ** 2 + 1e-6) / (s + 1) ** 3
    with pytest.raises(UnsupportedZeroError, match=r"complex right-half-plane zeros"):
        nmp_zeros(G)
