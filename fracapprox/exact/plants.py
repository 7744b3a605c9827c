"""The paper's plants (Merrikh-Bayat and Bayat, Section III)."""

from __future__ import annotations

from ._fractf import FracTF

__all__ = ["example1", "example2", "unstable_nmp"]


def example1() -> FracTF:
    """One-link flexible robot arm, paper eq. (7) (from the paper's ref. [31]).

    ``G(s) = (-4.906 s^2 - 0.5884 s + 335.17) / (s (s^3 + 0.55437 s^2 + 139.6 s + 27.91))``

    Non-minimum-phase zero at 8.2057, poles at 0, -0.2 and -0.1772 +- 11.8109j
    (damping ratio 0.0150), as stated in the paper.
    """
    return FracTF([-4.906, -0.5884, 335.17], [1.0, 0.55437, 139.6, 27.91, 0.0])


def example2() -> FracTF:
    """Identified flexible-link manipulator, paper eq. (12) (from the paper's ref. [32]).

    Numerator ``b6 s^6 + ... + b0`` and denominator ``a9 s^9 + ... + a1 s``
    (``a0 = 0``) with the coefficients printed in the paper. Non-minimum-phase
    zeros at 400.0282, 45.0015 and 19.9982; lightly damped poles.
    """
    b = [-14340.4953, 0.4446e7, 0.5697e9, -0.1908e11, -0.9354e12, 0.6919e13, 0.2839e15]
    a = [1.0, 486.7, 69317.7, 0.1616e8, 0.1062e10, 0.6167e11, 0.2624e13, 0.3595e14,
         0.142e15, 0.0]
    return FracTF(b, a)


def unstable_nmp() -> FracTF:
    """Inverted-pendulum-like plant with a right-half-plane pole and zero (docs/unstable-poles.md).

    ``G(s) = (1 - s/6) / ((1 - s)(1 + s/2))``: an unstable pole at ``s = 1``
    (a pendulum's ``sqrt(g/l)`` for ``l`` = 9.8 m), a stable pole at ``-2`` and a
    non-minimum-phase zero at ``6`` (a non-collocated sensor); ``G(0) = 1``.
    Constructed for this project's worked example, not taken from the paper:
    ``z/p = 6`` leaves room for a robust loop (any stabilising controller has
    ``max |S| >= (z + p)/(z - p) = 1.4``).
    """
    return FracTF([-1.0 / 6.0, 1.0], [-0.5, -0.5, 1.0])
