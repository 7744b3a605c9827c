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
    """``Q_{z,v}(x) = sum_{k=1..v} (x/z)^((k-1)/v)`` (paper eq. 3).

    As powers of the principal root ``r = (x/z)^(1/v)``: ``(x/z)^(k/v) = exp(k log(x/z) / v)
    = r**k`` for integer ``k``, so one exp and one log instead of ``v`` of each (10 times
    faster at v = 20, the cost of the mpmath loop references; the same sum to the working
    precision: within 3e-40 relative of the term-by-term powers at 40 digits)."""
    r = power(x / z, Fraction(1, v))
    acc, term = mp.mpf(0), mp.mpf(1)
    for _ in range(v):
        acc += term
        term *= r
    return acc


def positive_real_zeros(desc):
    rts = polyroots(desc)
    return sorted((r.real for r in rts if abs(r.imag) < mp.mpf(10) ** -20 and r.real > 0),
                  reverse=True)


def foh_response(num, den, t, u, idx):
    """Response of a strictly proper ``num/den`` (descending float coefficients, simple
    non-zero poles) to the
    first-order-hold interpolant of the samples ``(t, u)``, at rest before ``t[0]``, at the
    samples ``t[k]``, ``k in idx``: ``y(t_k) = u_0 s(t_k - t_0) + sum_{i<k} c_i r(t_k - t_i)``
    with ``c_i`` the slope changes and the step ``s`` and ramp ``r`` responses from partial
    fractions (poles by :func:`polyroots`, residues ``N(p)/D'(p)``) at ``DPS`` digits."""
    with mp.workdps(DPS):
        nm, dn = [mp.mpf(float(x)) for x in num], [mp.mpf(float(x)) for x in den]
        poles = polyroots(dn)
        dd = [c * (len(dn) - 1 - i) for i, c in enumerate(dn[:-1])]
        res = [polyval(nm, p) / polyval(dd, p) for p in poles]
        g0 = polyval(nm, 0) / polyval(dn, 0)
        g1 = mp.diff(lambda s: polyval(nm, s) / polyval(dn, s), 0)  # G'(0)

        def ramp(x):
            return mp.re(g0 * x + g1 + sum(r / p**2 * mp.exp(p * x) for r, p in zip(res, poles)))

        def step(x):
            return mp.re(g0 + sum(r / p * mp.exp(p * x) for r, p in zip(res, poles)))

        tt = [mp.mpf(float(x)) for x in t]
        uu = [mp.mpf(float(x)) for x in u]
        m = [(uu[i + 1] - uu[i]) / (tt[i + 1] - tt[i]) for i in range(len(tt) - 1)]
        c = [m[0]] + [m[i] - m[i - 1] for i in range(1, len(m))]
        out = []
        for k in idx:
            y = uu[0] * step(tt[k] - tt[0])
            y += sum(c[i] * ramp(tt[k] - tt[i]) for i in range(k) if c[i] != 0)
            out.append(float(y))
        return out
