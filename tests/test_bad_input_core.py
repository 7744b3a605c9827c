"""Bad input to the core: each case raises a clear exception naming the argument."""

from __future__ import annotations

from fractions import Fraction

import control
import numpy as np
import pytest

from fracapprox import (
    ExponentError,
    FracApproxError,
    FracTF,
    NotIntegerOrderError,
    UnsupportedZeroError,
    canceller,
    exponent,
    feedback,
    fopid,
    frac,
    margins,
    nmp_zeros,
    partial_cancel,
    pid,
    plants,
    q_factor,
    s,
)
from fracapprox.exceptions import ZeroDenominatorError

NAN, INF = float("nan"), float("inf")


# ------------------------------------------------------------- v (degree)
@pytest.mark.parametrize("v", [0, -3, 2.5, NAN, INF])
def test_v_not_integer_at_least_one(v):
    with pytest.raises(ValueError, match=r"v must be an integer >= 1"):
        canceller(8.2057, v)
    with pytest.raises(ValueError, match=r"v must be an integer >= 1"):
        partial_cancel(plants.example1(), v)
    with pytest.raises(ValueError, match=r"v must be an integer >= 1"):
        q_factor(8.2057, v)


@pytest.mark.parametrize("v", ["3", True, None, 1j])
def test_v_wrong_type(v):
    with pytest.raises(TypeError, match=r"v must be an integer >= 1"):
        canceller(8.2057, v)


def test_v_per_zero_checked_and_counted():
    with pytest.raises(ValueError, match=r"v must be an integer >= 1"):
        partial_cancel(plants.example2(), (3, 0, 4))
    with pytest.raises(ValueError, match=r"v: give one degree per zero \(3 zeros\)"):
        partial_cancel(plants.example2(), (3, 2))


# ---------------------------------------------------------------- z (zero)
@pytest.mark.parametrize("z", [0, -1.5, NAN, INF, -INF])
def test_z_not_positive_finite(z):
    with pytest.raises(ValueError, match=r"z must be a finite positive real"):
        canceller(z, 2)
    with pytest.raises(ValueError, match=r"z must be a finite positive real"):
        partial_cancel(plants.example1(), 2, zeros=[z])


def test_z_complex_is_unsupported():
    with pytest.raises(UnsupportedZeroError, match=r"z = \(1\+2j\).*real right-half-plane"):
        canceller(1 + 2j, 2)
    assert issubclass(UnsupportedZeroError, ValueError)


def test_z_wrong_type_and_empty():
    with pytest.raises(TypeError, match=r"z must be a positive real number"):
        canceller("a", 2)
    with pytest.raises(ValueError, match=r"z: at least one zero"):
        canceller([], 2)


def test_zeros_that_are_not_zeros_of_g():
    with pytest.raises(ValueError, match=r"zeros: 3.0 is not a zero of G.*nmp_zeros"):
        partial_cancel(plants.example1(), 2, zeros=[3.0])


def test_complex_rhp_zeros_of_plant():
    G = control.tf([1, -2, 5], [1, 2, 3, 4])  # zeros 1 +- 2j
    with pytest.raises(UnsupportedZeroError, match=r"complex right-half-plane zeros.*'ignore'"):
        nmp_zeros(G)
    with pytest.raises(UnsupportedZeroError, match=r"complex right-half-plane zeros"):
        partial_cancel(G, 2)
    # the documented alternative
    assert nmp_zeros(G, complex_zeros="ignore").size == 0
    with pytest.raises(ValueError, match=r"complex_zeros must be 'raise' or 'ignore'"):
        nmp_zeros(G, complex_zeros="skip")


def test_plant_without_rhp_zero():
    with pytest.raises(ValueError, match=r"G: the plant has no real right-half-plane zeros"):
        partial_cancel(control.tf([1, 2], [1, 3, 2]), 3)


def test_nmp_zeros_of_fractional_numerator():
    with pytest.raises(ValueError, match=r"G.num: expected an integer-order polynomial"):
        nmp_zeros(FracTF({Fraction(1, 2): 1.0, 0: -1.0}, [1, 1]))


# ----------------------------------------------------------- coefficients
@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_nonfinite_coefficients(bad):
    with pytest.raises(ValueError, match=r"num: coefficients must be finite"):
        FracTF([1.0, bad], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"den: coefficients must be finite"):
        FracTF(1.0, [1.0, bad])
    with pytest.raises(ValueError, match=r"num: coefficients must be finite"):
        FracTF({Fraction(1, 2): bad}, 1.0)
    with pytest.raises(ValueError, match=r"tf.den: coefficients must be finite"):
        frac(control.tf([1.0], [1.0, bad]))
    with pytest.raises(ValueError, match=r"operand: .* must be finite"):
        s * bad
    with pytest.raises(ValueError, match=r"operand: .* must be finite"):
        bad + s
    with pytest.raises(ValueError, match=r"kp: coefficients must be finite"):
        pid(bad)
    with pytest.raises(ValueError, match=r"kd: coefficients must be finite"):
        fopid(1.0, 1.0, 0.5, bad, 0.5)


def test_complex_and_nonnumeric_coefficients():
    with pytest.raises(TypeError, match=r"num: coefficients must be real"):
        FracTF([1, 1j], [1, 1])
    with pytest.raises(TypeError, match=r"real"):
        s + 2j
    with pytest.raises(TypeError, match=r"num: expected a mapping"):
        FracTF(["a"], [1])
    with pytest.raises(TypeError, match=r"den: expected a number"):
        FracTF(1, object())


# -------------------------------------------------------------- exponents
def test_float_exponent_not_short_decimal():
    with pytest.raises(ExponentError, match=r"exponent_tol"):
        FracTF({0.3333333333333333: 1.0}, 1)
    with pytest.raises(ExponentError, match=r"exponent_tol"):
        fopid(1, 1, 0.5, 1, 2 / 3)
    # pi: the best fraction with denominator <= 10000 (355/113) is 2.7e-7 away
    with pytest.raises(ExponentError, match=r"not within exponent_tol=1e-12 of a fraction"):
        exponent(np.pi, exponent_tol=1e-12)
    with pytest.raises(ExponentError, match=r"exponent_tol must be >= 0"):
        exponent(np.pi, exponent_tol=-1.0)
    assert issubclass(ExponentError, ValueError)


def test_negative_orders_in_fopid():
    with pytest.raises(ValueError, match=r"lam must be >= 0"):
        fopid(1, 1, -0.5, 1, 0.5)
    with pytest.raises(ValueError, match=r"mu must be >= 0"):
        fopid(1, 1, 0.5, 1, -1)


def test_pid_tau():
    for tau in (0, -1.0):
        with pytest.raises(ValueError, match=r"tau must be > 0"):
            pid(1, kd=1, tau=tau)


def test_fractional_power_of_non_monomial():
    with pytest.raises(TypeError, match=r"only integer powers"):
        (s + 1) ** Fraction(1, 2)
    with pytest.raises(TypeError, match=r"only integer powers"):
        (-s) ** Fraction(1, 2)


# ----------------------------------------------------- zero denominator
def test_zero_denominator():
    for make in (lambda: FracTF(1, 0), lambda: FracTF(1, [0, 0]), lambda: s / 0,
                 lambda: s / FracTF(0), lambda: FracTF(0).reciprocal(), lambda: 1 / FracTF(0)):
        with pytest.raises(ZeroDenominatorError, match=r"zero"):
            make()
    assert issubclass(ZeroDenominatorError, ValueError)
    assert issubclass(ZeroDenominatorError, ZeroDivisionError)


# ---------------------------------------------------------- conversions
def test_to_control_of_fractional_system():
    with pytest.raises(NotIntegerOrderError, match=r"fractional exponents \['1/2'\].*approximate"):
        (1 / (s ** Fraction(1, 2) + 1)).to_control()
    C1, _ = partial_cancel(plants.example1(), 20)
    with pytest.raises(NotIntegerOrderError, match=r"1/20"):
        C1.to_control()
    assert issubclass(NotIntegerOrderError, FracApproxError)


def test_frac_of_unsupported_objects():
    with pytest.raises(TypeError, match=r"sys: cannot convert str"):
        frac("x")
    with pytest.raises(ValueError, match=r"tf: only SISO"):
        frac(control.tf([[[1]], [[1]]], [[[1, 1]], [[1, 2]]]))
    with pytest.raises(ValueError, match=r"tf: only continuous-time"):
        frac(control.tf([1], [1, 0.5], dt=0.1))
    with pytest.raises(TypeError, match=r"sys: cannot convert"):
        feedback("L")


# ---------------------------------------------------------- feedback sign
@pytest.mark.parametrize("sign", [0, 2, -2, "-", None, "+1"])
def test_feedback_sign(sign):
    with pytest.raises(ValueError, match=r"sign must be -1 .* or \+1"):
        feedback(1 / s, sign=sign)


# ------------------------------------------------------------- omega
@pytest.mark.parametrize("omega", [[-1.0, 1.0], [NAN], [INF], [[1.0, 2.0]]])
def test_bad_omega_values(omega):
    with pytest.raises(ValueError, match=r"omega: frequencies must be a 1-D array"):
        (1 / (s + 1)).frequency_response(omega)


@pytest.mark.parametrize("omega", ["abc", [1j], object()])
def test_bad_omega_types(omega):
    with pytest.raises(TypeError, match=r"omega: expected real frequencies"):
        (1 / (s + 1)).frequency_response(omega)


def test_bad_evaluation_point():
    with pytest.raises(TypeError, match=r"s: expected complex numbers"):
        (1 / (s + 1))("abc")


def test_margins_bad_input():
    with pytest.raises(ValueError, match=r"omega_range must satisfy"):
        margins(1 / s, omega_range=(-1, 10))
    with pytest.raises(TypeError, match=r"sys: cannot convert"):
        margins([1, 2, 3])


def test_feedback_sign_bool_rejected():
    # True == 1 passed the sign check and then failed deep inside with 'factor: ... boolean'
    with pytest.raises(ValueError, match=r"sign must be -1 .* or \+1"):
        feedback(1 / s, sign=True)


@pytest.mark.parametrize("L,H,sign", [(1, 1, 1), (-1, 1, -1), (2 / s, s / 2, 1)])
def test_feedback_algebraic_loop(L, H, sign):
    # 1 - sign L H == 0 identically: was 'den: the denominator of a FracTF must not be zero'
    with pytest.raises(ZeroDenominatorError, match=r"L, H: the closed loop is undefined"):
        feedback(L, H, sign=sign)


def test_zero_plant_has_no_zeros():
    # was 'the zero pseudo-polynomial has no degree' (argument not named)
    G0 = FracTF(0, [1, 1])
    for call in (lambda: nmp_zeros(G0), lambda: partial_cancel(G0, 2)):
        with pytest.raises(ValueError, match=r"G.num: the plant is identically zero"):
            call()


def test_scalar_num_den_named_in_errors():
    # were reported as 'constant: ...' (the helper's name, not the argument)
    with pytest.raises(ValueError, match=r"^num: coefficients must be finite"):
        FracTF(NAN)
    with pytest.raises(ValueError, match=r"^den: coefficients must be finite"):
        FracTF(1.0, INF)
    with pytest.raises(TypeError, match=r"^num: coefficients must be real"):
        FracTF(1j)


@pytest.mark.parametrize("bad", ["1", b"1"])
def test_string_gains_are_rejected(bad):
    # float("1") would quietly accept a string as the gain 1.0
    with pytest.raises(TypeError, match="kp.*string"):
        pid(bad)
