"""pid, fopid, feedback, series against their formulas and python-control."""

from __future__ import annotations

from fractions import Fraction

import control
import numpy as np
import pytest

from fracapprox import FracTF, feedback, fopid, partial_cancel, pid, plants, s, series

MODULI = np.logspace(-3, 4, 29)
ANGLES = np.array([-2.8, -1.0, 0.0, 0.6, np.pi / 2, 2.2])
POINTS = (MODULI[:, None] * np.exp(1j * ANGLES[None, :])).ravel()


def _pow(x, a):
    return np.exp(float(a) * np.log(x))


@pytest.mark.parametrize(
    "kp, ki, kd, tau",
    [(0.1, 0, 0.5, None), (0.05, 0, 0.05, None), (5, 0, 2, None), (1.5, 0.7, 0.2, None),
     (2.0, 0.0, 1.0, 0.01), (1.0, 3.0, 0.5, 0.1), (0.0, 1.0, 0.0, None)],
)
def test_pid_formula(kp, ki, kd, tau):
    C = pid(kp, ki, kd, tau)
    x = POINTS
    d = kd * x if tau is None else kd * x / (tau * x + 1)
    np.testing.assert_allclose(C(x), kp + ki / x + d, rtol=1e-13)
    # and python-control's own construction of the same controller
    sc = control.tf("s")
    ref = kp + ki / sc + (kd * sc if tau is None else kd * sc / (tau * sc + 1))
    np.testing.assert_allclose(C(x), ref(x), rtol=1e-12)


def test_pid_paper_c2_is_pd():
    # paper eq. 10: C2 = 0.1 + 0.5 s (ideal derivative, no filter): improper, degree 1
    C = pid(0.1, kd=0.5)
    assert C.num.as_dict() == {Fraction(0): 0.1, Fraction(1): 0.5}
    assert C.den.as_dict() == {Fraction(0): 1.0}
    assert not C.is_proper


@pytest.mark.parametrize(
    "kp, ki, lam, kd, mu",
    [(1.0, 0.5, Fraction(1, 2), 0.2, Fraction(3, 4)), (2.0, 1.0, 0.9, 0.5, 1.1),
     (0.3, 0.0, 1, 1.0, 0.5), (1.0, 2.0, 0, 0.5, Fraction(1, 3)), (1.0, 1.0, "2/3", 0.0, 1),
     # coinciding exponents: mu = 0 (kd s^0 adds to kp), lam = mu = 0
     (1.0, 1.0, 0.5, 2.0, 0), (1.0, 1.0, 0, 1.0, 0)],
)
def test_fopid_formula(kp, ki, lam, kd, mu):
    # Podlubny's PI^lambda D^mu: kp + ki s^-lambda + kd s^mu (principal branch)
    C = fopid(kp, ki, lam, kd, mu)
    x = POINTS
    lam_f, mu_f = Fraction(lam), Fraction(mu)
    want = kp + ki * _pow(x, -lam_f) + kd * _pow(x, mu_f)
    np.testing.assert_allclose(C(x), want, rtol=1e-12)


def test_fopid_reduces_to_pid():
    x = POINTS
    np.testing.assert_allclose(fopid(1.5, 0.7, 1, 0.2, 1)(x), pid(1.5, 0.7, 0.2)(x), rtol=1e-13)


# ------------------------------------------------------------------ feedback
LOOPS = [
    (1 / (s * (s + 1)), 1),
    (2 * (s + 3) / (s**2 + 0.2 * s + 4), (s + 1) / (s + 5)),
    (1 / (s ** Fraction(1, 2) * (s + 1)), 1),
    (pid(0.1, kd=0.5) * partial_cancel(plants.example1(), 20)[1], 1),
]


@pytest.mark.parametrize("i", range(len(LOOPS)))
@pytest.mark.parametrize("sign", [-1, 1])
def test_feedback_closed_form(i, sign):
    L, H = LOOPS[i]
    T = feedback(L, H, sign=sign)
    x = POINTS
    Lx = L(x)
    Hx = H(x) if isinstance(H, FracTF) else H
    want = Lx / (1 + Lx * Hx) if sign == -1 else Lx / (1 - Lx * Hx)
    ok = np.abs(1 - sign * Lx * Hx) > 1e-6 * (1 + np.abs(Lx * Hx))
    np.testing.assert_allclose(T(x)[ok], want[ok], rtol=1e-9)


def test_feedback_signs_differ():
    L = 2 / (s + 1)
    # negative: 2/(s+3) (pole -3); positive: 2/(s-1) (pole +1)
    np.testing.assert_allclose(feedback(L)(POINTS), 2 / (POINTS + 3), rtol=1e-13)
    x = POINTS[np.abs(POINTS - 1) > 1e-6]  # s = 1 is the positive-feedback pole
    np.testing.assert_allclose(feedback(L, sign=1)(x), 2 / (x - 1), rtol=1e-12)


@pytest.mark.parametrize("sign", [-1, 1])
def test_feedback_against_control(sign):
    G = control.tf([1, 2], [1, 3, 0.5, 0.1])
    K = control.tf([0.5, 1], [0.1, 1])
    ref = control.feedback(G, K, sign=sign)
    T = feedback(G, K, sign=sign)
    x = POINTS
    np.testing.assert_allclose(T(x), ref(x), rtol=1e-10)
    # and the characteristic polynomial (the denominator, not cancelled) has the same roots
    np.testing.assert_allclose(np.sort_complex(control.poles(T.to_control())),
                               np.sort_complex(control.poles(ref)), rtol=1e-9)


def test_feedback_accepts_control_and_numbers():
    T = feedback(control.tf([1], [1, 1]), 2.0)
    np.testing.assert_allclose(T(POINTS), 1 / (POINTS + 3), rtol=1e-13)


def test_series():
    A, B = 1 / (s + 1), control.tf([2], [1, 3])
    np.testing.assert_allclose(series(A, B, 4.0)(POINTS),
                               8 / ((POINTS + 1) * (POINTS + 3)), rtol=1e-13)
