"""Independent high-precision references (mpmath) shared by the core tests.

Nothing here uses fracapprox: polynomials are evaluated from the coefficients
printed in the paper, powers on the principal branch ``exp(a log s)``.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath as mp

DPS = 40

# Paper eq. (7): Example 1, descending coefficients (as printed)
EX1_NUM = ["-4.906", "-0.5884", "335.17"]
EX1_DEN = ["1", "0.55437", "139.6", "27.91", "0"]
# Paper eq. (12): Example 2
EX2_NUM = ["-14340.4953", "0.4446e7", "0.5697e9", "-0.1908e11", "-0.9354e12", "0.6919e13",
           "0.2839e15"]
EX2_DEN = ["1", "486.7", "69317.7", "0.1616e8", "0.1062e10", "0.6167e11", "0.2624e13",
           "0.3595e14", "0.142e15", "0"]


def mpf_list(coefs):
    return [mp.mpf(c) for c in coefs]


def polyval(desc, x):
    """Horner in mpmath on descending coefficients."""
    acc = mp.mpf(0)
    for c in desc:
        acc = acc * x + c
    return acc


def polyroots(desc):
    """All roots (mpmath, high precision) of a polynomial given in descending order."""
    c = list(desc)
    while c and c[-1] == 0:
        c.pop()
    return mp.polyroots(c[::-1], maxsteps=200, extraprec=200, asc=True)


def power(x, a: Fraction):
    """Principal branch ``x**a = exp(a log x)``."""
    return mp.exp(mp.mpf(a.numerator) / a.denominator * mp.log(x))


def q_factor(x, z, v: int):
    """``Q_{z,v}(x) = sum_{k=1..v} (x/z)^((k-1)/v)`` (paper eq. 3)."""
    return sum(power(x / z, Fraction(k, v)) for k in range(v))


def positive_real_zeros(desc):
    rts = polyroots(desc)
    return sorted((r.real for r in rts if abs(r.imag) < mp.mpf(10) ** -20 and r.real > 0),
                  reverse=True)
