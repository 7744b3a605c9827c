"""PID and fractional-order PID (PI^lambda D^mu) controllers as FracTF."""

from __future__ import annotations

from fractions import Fraction

from ._exponent import exponent
from ._fracpoly import FracPoly, _real_coefficient
from ._fractf import FracTF

__all__ = ["pid", "fopid"]


def pid(kp: float, ki: float = 0.0, kd: float = 0.0, tau: float | None = None) -> FracTF:
    """PID controller ``kp + ki/s + kd s / (tau s + 1)``.

    Parameters
    ----------
    kp, ki, kd : float
        Proportional, integral and derivative gains (finite reals).
    tau : float, optional
        Time constant of the derivative filter (> 0). ``None`` (default) gives
        the ideal, improper derivative ``kd s`` used by the paper
        ("the low-pass filter of derivative term is neglected").

    Returns
    -------
    FracTF
    """
    kp = _real_coefficient(kp, "kp")
    ki = _real_coefficient(ki, "ki")
    kd = _real_coefficient(kd, "kd")
    if tau is None:
        if ki == 0:
            return FracTF(FracPoly({1: kd, 0: kp}))
        return FracTF(FracPoly({2: kd, 1: kp, 0: ki}), FracPoly({1: 1.0}))
    tau = _real_coefficient(tau, "tau")
    if not tau > 0:
        raise ValueError(f"tau must be > 0 (derivative filter time constant) or None, got {tau}")
    filt = FracPoly({1: tau, 0: 1.0})
    if ki == 0:
        return FracTF(FracPoly({1: kp * tau + kd, 0: kp}), filt)
    num = FracPoly({2: kp * tau + kd, 1: kp + ki * tau, 0: ki})
    return FracTF(num, filt * FracPoly({1: 1.0}))


def fopid(kp: float, ki: float, lam, kd: float, mu) -> FracTF:
    """Fractional-order PID ``kp + ki / s^lam + kd s^mu`` (paper eq. 6, Podlubny).

    Parameters
    ----------
    kp, ki, kd : float
        Gains (finite reals).
    lam, mu : exponent
        Integration and differentiation orders, ``>= 0``, exact (``Fraction``,
        ``int`` or a short decimal such as ``0.5``).

    Returns
    -------
    FracTF
        ``(kd s^(lam+mu) + kp s^lam + ki) / s^lam``.
    """
    kp = _real_coefficient(kp, "kp")
    ki = _real_coefficient(ki, "ki")
    kd = _real_coefficient(kd, "kd")
    lam = exponent(lam)
    mu = exponent(mu)
    for name, val in (("lam", lam), ("mu", mu)):
        if val < 0:
            raise ValueError(
                f"{name} must be >= 0 (an order of integration/differentiation), got {val}"
            )
    # (coefficient, exponent) pairs, so that coinciding exponents (mu = 0, lam = 0) are
    # summed; a dict literal {lam + mu: kd, lam: kp} silently dropped kd when mu = 0
    if lam == 0:
        return FracTF(FracPoly([(kd, mu), (kp + ki, Fraction(0))]))
    num = FracPoly([(kd, lam + mu), (kp, lam), (ki, Fraction(0))])
    return FracTF(num, FracPoly({lam: 1.0}))
