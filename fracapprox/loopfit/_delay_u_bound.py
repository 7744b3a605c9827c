"""The control effort's error bound on a loop whose plant has a dead time.

The bound of :mod:`._loop_weight` on ``sup_{t >= t_u} |du(t)|`` is, for any split
frequency ``W``,

    (1/pi) [ int_0^W |F| dw + (|F(W)| + TV_[W, inf) F) / t_u ],   F = dU(jw)/(jw) - c.

With ``G = G0 exp(-tau s)`` (``C2``, ``C1`` delay-free), ``F = P Q - c`` with the delay-free
``P = C2 C1 eps / (jw)`` (``c = P(inf)``) and ``Q = S S_a``, which ripples with period
``2 pi / tau`` in ``w``. A log grid samples that ripple only up to some ``W_u``; there
``TV_[W, W_u] F`` is sampled as before, and above ``W_u`` (where ``|L0|, |La0| < 1``)

    TV_[W_u, inf) F <= TV(P) + int |P'| q dw + int |P| q' dw,
    q  = (|L0| + |La0| + |L0 La0|) / ((1 - |L0|)(1 - |La0|))          >= |Q - 1|,
    q' = (|L0'| + tau |L0|) / ((1 - |L0|)^2 (1 - |La0|))
         + (|La0'| + tau |La0|) / ((1 - |L0|)(1 - |La0|)^2)           >= |dQ/dw|,

from ``|1 + L0 e^{-jw tau}| >= 1 - |L0|`` and ``|d(L0 e^{-jw tau})/dw| <= |L0'| + tau |L0|``
(``L0 = C2 G0 C1``, ``La0 = C2 G0 C1a``, ``'`` the derivative in ``w`` along the axis): all
delay-free, smooth functions, summed on the grid like the delay-free bound's total
variation. The split into a rational part (:func:`._step_split.u_split`) is not used.

References
----------
G. Doetsch, Introduction to the Theory and Application of the Laplace Transformation,
Springer, 1974 (the inversion integral; integration by parts).
R. Bellman and K. L. Cooke, Differential-Difference Equations, Academic Press, 1963.
"""

from __future__ import annotations

import numpy as np

from ._log_quadrature import _whole_count

__all__ = ["delayed_u_bound", "U_RIPPLE_SAMPLES"]

#: The exact integrand is sampled up to where each ripple period ``2 pi / tau`` still gets
#: this many points of the finer grid.
U_RIPPLE_SAMPLES = 10
#: Relative step of the central difference of the delay-free loops along ``jw``.
_DIFF_STEP = 1e-6
#: Safety factor of the power-law tail of ``int |P| q' dw`` above the grid.
_TAIL_SAFETY = 2.0


def _abs_derivative(H, w: np.ndarray) -> np.ndarray:
    """``|d H(jw) / dw|`` by a central difference of relative step ``_DIFF_STEP``."""
    h = _DIFF_STEP * w
    return np.abs((np.asarray(H(1j * (w + h)), complex)
                   - np.asarray(H(1j * (w - h)), complex)) / (2 * h))


def delayed_u_bound(loop, approx, u_t_min: float, w_lo: float, w_hi: float,
                    points_per_decade: int, w_gain: float) -> tuple[float, float, dict]:
    """``(bound, c, parts)`` of ``sup_{t >= u_t_min} |du|`` for a delayed plant (module doc).

    ``loop`` is a :class:`._loop_weight.LoopData` with ``tau > 0`` in ``G`` only; ``w_gain``
    the frequency from which ``|L0|, |La0|`` stay below ``ENVELOPE_GAIN``. ``inf`` when
    ``P`` does not settle above the band or the loop gains do not fall below it a decade
    under ``w_hi``.
    """
    tau = loop.tau
    C1, C2G0, C2 = loop.C1, loop.C2G0, loop.C2

    def P(w):
        s = 1j * np.asarray(w, dtype=float)
        c1 = np.asarray(C1(s), complex)
        with np.errstate(all="ignore"):
            return (np.asarray(C2(s), complex) * c1
                    * (np.asarray(approx(s), complex) / c1 - 1.0) / s)

    c = _limit(P, w_hi)
    if c is None:
        return float("inf"), float("nan"), {"delay": tau}
    w_res = U_RIPPLE_SAMPLES ** -1 * 2 * np.pi * points_per_decade / (np.log(10.0) * tau)
    w_u = min(max(w_gain, w_res), w_hi / 10)
    if not w_gain <= w_u:
        return float("inf"), float("nan"), {"delay": tau}
    L0 = C2G0 * C1

    def La0(s):
        return np.asarray(C2G0(s), complex) * np.asarray(approx(s), complex)

    def F(w):
        return loop.errors(w, approx)["dU"] / (1j * w) - c

    f_below = float(np.max(np.abs(F(w_lo * np.array([1e-2, 1e-1])))))
    out = []
    for ppd in (points_per_decade // 2, points_per_decade):
        # exact part, [w_lo, w_u]
        w = np.geomspace(w_lo, w_u, _whole_count(ppd * np.log10(w_u / w_lo)) + 1)
        Fv = F(w)
        G = np.abs(Fv)
        low = np.concatenate([[0.0], np.cumsum(0.5 * (G[1:] + G[:-1]) * np.diff(w))])
        low += max(G[0], f_below) * w[0]
        tv = np.concatenate([np.cumsum(np.abs(np.diff(Fv))[::-1])[::-1], [0.0]])
        # envelope part, [w_u, w_hi] and the tail above
        w2 = np.geomspace(w_u, w_hi, _whole_count(ppd * np.log10(w_hi / w_u)) + 1)
        s2 = 1j * w2
        Pv = P(w2)
        l0 = np.abs(np.asarray(L0(s2), complex))
        la0 = np.abs(La0(s2))
        dl0 = _abs_derivative(L0, w2) + tau * l0
        dla0 = _abs_derivative(La0, w2) + tau * la0
        with np.errstate(all="ignore"):
            q = (l0 + la0 + l0 * la0) / ((1 - l0) * (1 - la0))
            q1 = dl0 / ((1 - l0) ** 2 * (1 - la0)) + dla0 / ((1 - l0) * (1 - la0) ** 2)
        if not (np.all(l0 < 1) and np.all(la0 < 1)):
            return float("inf"), float("nan"), {"delay": tau}
        dP = np.abs(np.diff(Pv))
        qm = np.maximum(q[1:], q[:-1])
        g = np.abs(Pv) * q1
        tv_env = float(np.sum(dP) + np.sum(dP * qm)
                       + np.sum(np.maximum(g[1:], g[:-1]) * np.diff(w2)))
        # above w_hi: P settles monotonically to c (as the delay-free bound assumes), q
        # falls; |P| q' ~ w^-b with b > 1 measured over the last decade
        g_top, g_dec = float(g[-1]), float(np.abs(P(np.array([w_hi / 10]))[0])
                                             * _q1_at(L0, La0, tau, w_hi / 10))
        b = np.log(g_dec / g_top) / np.log(10.0) if g_top > 0 and g_dec > 0 else np.inf
        if not b > 1.0:
            return float("inf"), float("nan"), {"delay": tau}
        tail = abs(Pv[-1] - c) * (1 + q[-1]) + _TAIL_SAFETY * g_top * w_hi / (b - 1.0)
        tot = low + (G + tv + tv_env + tail) / u_t_min
        out.append(float(np.min(tot)) / np.pi)
    return out[1] + abs(out[1] - out[0]), float(np.real(c)), {
        "delay": tau, "envelope_w": float(w_u)}


def _limit(P, w_hi: float) -> complex | None:
    """``P(inf)``, or None if ``P`` has not settled above ``w_hi``.

    Settled: ``P(1e3 w_hi)`` and ``P(1e4 w_hi)`` agree within 1e-3 (the limit ``c``, as
    the delay-free bound tests ``F``), or ``|P|`` falls as one power law over
    ``w_hi .. 1e4 w_hi`` (the exponents of its two halves within a factor 2; ``c = 0``).
    """
    w = w_hi * np.array([1.0, 1e2, 1e3, 1e4])
    v = P(w)
    if not np.all(np.isfinite(v)):
        return None
    if abs(v[2] - v[3]) <= 1e-3 * abs(v[3]):
        return complex(v[3])
    a = np.abs(v)
    if np.all(a > 0):
        b1, b2 = np.log(a[1] / a[0]) / 2.0, np.log(a[3] / a[1]) / 2.0
        if b1 < 0 and b2 < 0 and 0.5 < b1 / b2 < 2.0:
            return 0j
    return None


def _q1_at(L0, La0, tau: float, w: float) -> float:
    """``q'`` of the module docstring at one frequency."""
    ww = np.array([w])
    l0 = float(np.abs(np.asarray(L0(1j * ww), complex))[0])
    la0 = float(np.abs(La0(1j * ww))[0])
    d0 = float(_abs_derivative(L0, ww)[0]) + tau * l0
    da = float(_abs_derivative(La0, ww)[0]) + tau * la0
    return d0 / ((1 - l0) ** 2 * (1 - la0)) + da / ((1 - l0) * (1 - la0) ** 2)
