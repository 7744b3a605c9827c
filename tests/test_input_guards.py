"""Bad inputs to gang_of_four, forced_response and FracTF arithmetic: typed errors naming the
argument, within a second (never a hang, a bare AttributeError or numpy's ComplexWarning)."""

from __future__ import annotations

import warnings
from fractions import Fraction

import control
import numpy as np
import pytest

import fracapprox as fa
from fracapprox import s
from fracapprox.exact._fracpoly import MAX_EXPONENT

G = 1 / (s + 1)
T = np.linspace(0.0, 1.0, 11)


def test_gang_of_four_rejects_a_non_system_naming_it():
    with pytest.raises(TypeError, match="C: expected a FracTF"):
        fa.gang_of_four(G, "x")
    with pytest.raises(TypeError, match="G: expected a FracTF"):
        fa.gang_of_four(object(), G)


def test_gang_of_four_accepts_control_tf_like_closed_loop():
    C = control.tf([1.0], [1.0, 2.0])
    S, PS, CS, Tc = fa.gang_of_four(G, C)
    # closed forms: G = 1/(s+1), C = 1/(s+2), D = (s+1)(s+2) + 1
    for x in (0.3j, 2.0 + 1j):
        D = (x + 1) * (x + 2) + 1
        np.testing.assert_allclose(
            [S(x), PS(x), CS(x), Tc(x)],
            [(x + 1) * (x + 2) / D, (x + 2) / D, (x + 1) / D, 1 / D], rtol=1e-14)


_AT_THE_LIMIT = s ** MAX_EXPONENT  # built before no_heavy_work forbids squaring


@pytest.fixture
def no_heavy_work(monkeypatch):
    """Fail if a refusal comes only after the costly work: repeated squaring of a
    pseudo-polynomial, or either root finder of the stability test."""
    from fracapprox.exact import _fracpoly as fracpoly
    from fracapprox.exact import _matignon as matignon

    def started(*_args, **_kw):
        raise AssertionError("the costly work started before the argument was refused")

    monkeypatch.setattr(fracpoly, "_by_squaring", started)
    monkeypatch.setattr(matignon, "_matignon", started)
    monkeypatch.setattr(matignon, "principal_zeros_argument_principle", started)


@pytest.mark.parametrize("build", [
    lambda: (s + 1) ** 10 ** 6,
    lambda: 1 / (s ** 10 ** 9 + 1),
    lambda: fa.stability(1 / (s ** Fraction(1000001, 3) + s + 1)),
    lambda: _AT_THE_LIMIT * s,
    lambda: fa.FracTF({2 * MAX_EXPONENT: 1.0}, 1.0),
], ids=["power_1e6", "evaluate_s_1e9", "stability_1000001_3", "product", "mapping"])
def test_exponents_beyond_the_limit_raise_quickly(build, no_heavy_work):
    # refused before any power is multiplied out or any root is sought (they ran for ever)
    with pytest.raises(ValueError, match="MAX_EXPONENT"):
        build()


@pytest.mark.parametrize("T", [1 / (s ** 500 + s + 1), 1 / (s ** Fraction(2999, 3) + s + 1)],
                         ids=["s500", "s2999_3"])
def test_stability_refuses_degrees_it_cannot_certify(T, no_heavy_work):
    # both were reported stable with no pole (the winding number lost every zero near
    # degree 500 in s); numpy's companion roots of s^500 + s + 1 put 250 in the RHP
    with pytest.raises(ValueError, match="MAX_S_DEGREE"):
        fa.stability(T)


@pytest.mark.parametrize("n", [120, 300])
def test_stability_at_high_integer_degree_counts_every_pole(n):
    # reference: numpy's companion-matrix roots of s^n + s + 1 (well separated zeros)
    st = fa.stability(1 / (s ** n + s + 1))
    ref = np.roots(np.r_[1.0, np.zeros(n - 2), 1.0, 1.0])
    assert st.poles.size == n
    assert int(np.sum(st.poles.real > 0)) == int(np.sum(ref.real > 0)) and not st.stable


def test_exponent_at_the_limit_is_kept():
    p = (s + 1) ** 10  # well inside: unchanged
    assert p.num.degree == 10
    q = s ** MAX_EXPONENT
    assert q.num.degree == MAX_EXPONENT and q(1.0) == 1.0


def test_forced_response_requires_u():
    with pytest.raises(TypeError, match="u: the input samples are required"):
        fa.forced_response(G, T, None)


@pytest.mark.parametrize("t, u, name", [
    (T + 0j, 1.0, "t"),
    (T, np.ones(11) + 1j, "u"),
    (T, 1.0 + 0j, "u"),
])
def test_forced_response_refuses_complex_samples(t, u, name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning on the way
        with pytest.raises(TypeError, match=f"{name}: expected real samples"):
            fa.forced_response(G, t, u)


def test_loop_response_refuses_complex_inputs():
    loop = fa.closed_loop(G, fa.pid(1.0, ki=1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(TypeError, match="d: expected real samples"):
            loop.response(T, r=1.0, d=np.ones(11) * 1j)
