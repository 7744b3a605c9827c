"""Independent reference for delayed rational loops: the series in exp(-s tau), term by term in
closed form (mpmath partial fractions at 50 digits).

For ``X = A exp(-a s) / (1 + L0 exp(-tau s))`` with rational ``A`` and ``L0``,
``X / s**j = sum_k (-1)**k A L0**k exp(-(a + k tau) s) / s**j``; each term
``F_k = A L0**k / s**j`` is rational with known poles (those of ``A``, ``L0`` and the origin,
given factored, so no root finding), and its inverse transform is
``sum_p exp(p t) sum_i h_{p,i} t**(M_p - 1 - i) / (M_p - 1 - i)!`` from the Taylor
coefficients ``h_{p,i}`` of ``(s - p)**M_p F_k(s)`` at ``p`` (exact power-series arithmetic
in mpmath). Nothing here uses fracapprox.
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath as mp

DPS = 50


@dataclass(frozen=True)
class Rational:
    """``gain * num(s) / prod (s - p)**m``: ``num`` ascending coefficients, ``poles`` a dict."""

    num: tuple
    gain: object
    poles: tuple  # ((p, m), ...), distinct p


def rational(num_asc, poles, gain=1):
    """Build a :class:`Rational`; ``poles`` a list of (pole, multiplicity)."""
    with mp.workdps(DPS):
        return Rational(tuple(mp.mpmathify(c) for c in num_asc), mp.mpmathify(gain),
                        tuple((mp.mpmathify(p), int(m)) for p, m in poles))


def _pmul(a, b):
    out = [mp.mpf(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for k, y in enumerate(b):
            out[i + k] += x * y
    return out


def _smul(a, b, n):
    out = [mp.mpf(0)] * n
    for i in range(min(n, len(a))):
        for k in range(min(n - i, len(b))):
            out[i + k] += a[i] * b[k]
    return out


def _shift(num, p):
    """Ascending coefficients of ``num(p + w)`` in ``w``."""
    n = len(num)
    out = [mp.mpf(0)] * n
    for d, c in enumerate(num):
        for i in range(d + 1):
            out[i] += c * mp.binomial(d, i) * p ** (d - i)
    return out


def _pow_poly(a, k):
    out = [mp.mpf(1)]
    for _ in range(k):
        out = _pmul(out, a)
    return out


def _merge(*pole_lists):
    acc = {}
    for pl in pole_lists:
        for p, m in pl:
            key = None
            for q in acc:
                if abs(q - p) <= mp.mpf(10) ** (-DPS + 5) * max(1, abs(p)):
                    key = q
            acc[key if key is not None else p] = acc.get(key if key is not None else p, 0) + m
    return acc


def term_parts(A: Rational, L0: Rational, k: int, j: int):
    """``[(p, [c_1..c_M])]``: ``F_k = sum_p sum_i c_i / (s - p)**i`` (strictly proper F_k)."""
    with mp.workdps(DPS):
        num = _pmul(list(A.num), _pow_poly(list(L0.num), k))
        gain = A.gain * L0.gain ** k
        poles = _merge(A.poles, [(p, k * m) for p, m in L0.poles], [(mp.mpf(0), j)])
        poles = {p: m for p, m in poles.items() if m > 0}
        out = []
        for p, M in poles.items():
            h = _shift(num, p)[:M] + [mp.mpf(0)] * max(0, M - len(num))
            h = [gain * c for c in h]
            for q, mq in poles.items():
                if q is p:
                    continue
                c = p - q  # 1/(c + w)**mq
                ser = [c ** (-mq) * mp.binomial(-mq, i) * c ** (-i) for i in range(M)]
                h = _smul(h, ser, M)
            # (s - p)**-M * sum h_i w**i: coefficient of (s - p)**-(M - i) is h_i
            out.append((p, [h[M - i] for i in range(1, M + 1)]))
        return out


def term_value(parts, t):
    """``f_k(t)`` (``t >= 0``) from :func:`term_parts` (real part)."""
    with mp.workdps(DPS):
        t = mp.mpmathify(t)
        acc = mp.mpc(0)
        for p, cs in parts:
            poly = mp.mpf(0)
            for i, c in enumerate(cs):  # c / (s - p)**(i + 1) -> c t**i / i! exp(p t)
                poly += c * t ** i / mp.factorial(i)
            acc += poly * mp.exp(p * t)
        return acc.real


def series_reference(A: Rational, L0: Rational, a, tau, times, j: int = 1):
    """``x(t)`` of ``A exp(-a s) / ((1 + L0 exp(-tau s)) s**j)`` at each time (floats)."""
    with mp.workdps(DPS):
        a, tau = mp.mpmathify(a), mp.mpmathify(tau)
        tmax = max(times)
        K = 0
        while a + K * tau <= tmax:
            K += 1
        parts = [term_parts(A, L0, k, j) for k in range(K)]
        out = []
        for t in times:
            t = mp.mpmathify(t)
            acc = mp.mpf(0)
            for k in range(K):
                tk = t - a - k * tau
                if tk < 0:
                    break
                acc += (-1) ** k * term_value(parts[k], tk)
            out.append(float(acc))
        return out


def pi_y(t):
    """``y`` of ``exp(-s)/(s + 1)`` under ``C = 1 + 1/s`` (so ``L0 = 1/s``), in closed form:
    ``sum_{1 <= k <= t} (-1)**(k+1) (t - k)**k / k!``."""
    t = mp.mpf(t)
    return sum((-1) ** (k + 1) * (t - k) ** k / mp.factorial(k)
               for k in range(1, int(mp.floor(t)) + 1))


def pi_u(t):
    """``u = e + int e`` of the same loop, ``e = 1 - y``."""
    t = mp.mpf(t)
    iy = sum((-1) ** (k + 1) * (t - k) ** (k + 1) / mp.factorial(k + 1)
             for k in range(1, int(mp.floor(t)) + 1))
    return (1 - pi_y(t)) + (t - iy)
