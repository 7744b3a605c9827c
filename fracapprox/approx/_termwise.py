"""Term-wise Oustaloup replacement of a FracTF (the peers' method, our baseline).

Every fractional term ``c s^a`` of the numerator and denominator is replaced by
``c s^n O_f(s)`` with ``a = n + f`` (``n = trunc(a)`` for Oustaloup,
``n = floor(a)`` for the refined filter, which needs ``0 < f < 1``) and
``O_f`` the (refined) Oustaloup filter of ``s^f`` on the design band; integer
terms are kept exactly. This is what FOMCON's ``oustapp`` does.

Numerically (never through polynomial coefficients): terms that share the
fractional part ``f`` are grouped into ``P_f(s) O_f(s)`` with an exact
polynomial ``P_f``; each sum ``T(s) = sum_f P_f(s) O_f(s)`` is expanded in
partial fractions over the (distinct) filter poles;
its zeros are the eigenvalues of a proper realisation of
``T(s) / (s - w0)^q`` (see ``_Sum.zeros_poles``), refined by Newton's method on ``T``.
Frequency responses are evaluated term by term with each filter in factored
form.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ._oustaloup_filters import oustaloup_zpk, refined_oustaloup_zpk
from ._result import Approximation, _symmetrise

__all__ = ["termwise_oustaloup"]


def _filter_pf(z, p, k):
    """Partial fractions of a biproper zpk filter with distinct poles: (p, r, k)."""
    r = np.empty(p.size, dtype=complex)
    for i, pi in enumerate(p):
        r[i] = k * np.exp(np.sum(np.log(pi - z)) - np.sum(np.log(pi - np.delete(p, i))))
    return p, r, k


def _zpk_eval(z, p, k, s):
    out = np.full(s.shape, k, dtype=complex)
    for zi, pi in zip(np.sort_complex(z), np.sort_complex(p)):
        out = out * ((s - zi) / (s - pi))
    return out


class _Sum:
    """``T(s) = s^m sum_f P_f(s) O_f(s)`` for one of numerator / denominator."""

    def __init__(self, poly, band, N, refined):
        groups: dict[Fraction, dict[int, float]] = {}
        for c, a in poly.terms():
            n = math.floor(a) if refined else math.trunc(a)
            f = a - n
            groups.setdefault(f, {})
            groups[f][n] = groups[f].get(n, 0.0) + c
        self.m = min(min(g) for g in groups.values())
        self.m = min(self.m, 0)
        self.pieces = []  # (filter zpk or None, {power: coef}) with powers >= 0
        for f, g in groups.items():
            g = {n - self.m: c for n, c in g.items()}
            if f == 0:
                zpk = None
            elif refined:
                zpk = refined_oustaloup_zpk(float(f), band, N)
            else:
                zpk = oustaloup_zpk(float(f), band, N)
            self.pieces.append((zpk, g))

    def __call__(self, s):
        return self.reduced(s) * s ** float(self.m) if self.m else self.reduced(s)

    def reduced(self, s):
        """``T(s) / s^m`` (all powers non-negative), term by term in factored form."""
        out = np.zeros(s.shape, dtype=complex)
        for zpk, g in self.pieces:
            pol = sum(c * s**n for n, c in g.items())
            out = out + (pol if zpk is None else pol * _zpk_eval(*zpk, s))
        return out

    def zeros_poles(self, w0: float):
        """Zeros and poles of ``T``.

        ``F(s) = (T(s)/s^m) / (s - w0)^q`` (``q`` the largest power, ``w0 > 0`` an
        auxiliary point in the right half-plane) is proper:
        ``F = d + sum_p R_p/(s - p) + sum_{j=1..q} c_j/(s - w0)^j`` with
        ``R_p = r_p P_f(p) / (p - w0)^q`` (``r_p`` the filter residues; no large
        powers of the poles appear) and ``c_j`` the Taylor coefficients of
        ``T/s^m`` at ``w0``, computed by the trapezoidal rule on a circle of
        radius ``w0/2`` (exponentially accurate: the nearest pole is at distance
        ``>= w0``). The zeros of ``T`` are the eigenvalues of ``A - B C / d`` of the
        diagonal-plus-Jordan realisation of ``F``, refined by Newton's method on ``T``.
        """
        q = max(max(g) for _, g in self.pieces)
        d = 0.0
        poles, res = [], []
        for zpk, g in self.pieces:
            if zpk is None:
                d += g.get(q, 0.0)
                continue
            p, r, K = _filter_pf(*zpk)
            d += g.get(q, 0.0) * K
            Pp = sum(c * p**n for n, c in g.items())
            poles.append(p)
            res.append(r * Pp / (p - w0) ** q)
        p = np.concatenate(poles) if poles else np.zeros(0, complex)
        R = np.concatenate(res) if res else np.zeros(0, complex)
        n = p.size
        A = np.zeros((n + q, n + q), dtype=complex)
        B = np.zeros(n + q, dtype=complex)
        C = np.zeros(n + q, dtype=complex)
        A[range(n), range(n)] = p
        g_ = np.sqrt(np.abs(R))
        g_[g_ == 0] = 1.0
        B[:n], C[:n] = g_, R / g_
        if q:
            M = 64
            theta = 2 * np.pi * np.arange(M) / M
            rho = w0 / 2
            vals = self.reduced(w0 + rho * np.exp(1j * theta))
            t = np.fft.fft(vals) / M / rho ** np.arange(M)  # Taylor coefficients t_k
            J = w0 * np.eye(q) + np.eye(q, k=1)
            A[n:, n:] = J
            B[n + q - 1] = 1.0
            C[n:] = t[:q]  # [c_q, ..., c_1] = [t_0, ..., t_{q-1}]
        if d == 0:
            raise ValueError("internal error: term-wise model with a zero leading coefficient")
        z = np.linalg.eigvals(A - np.outer(B, C) / d)
        z = _newton_refine_zeros(z, self.reduced)
        origin = np.zeros(-self.m, dtype=complex)
        return _symmetrise(z), np.concatenate([p, origin])


def _newton_refine_zeros(z, f, iters: int = 4):
    """Newton steps on ``f`` (derivative by a complex-step-free central difference)."""
    z = np.asarray(z, dtype=complex).copy()
    for _ in range(iters):
        h = 1e-7 * np.maximum(np.abs(z), 1e-12)
        fz = f(z)
        fp = (f(z + h) - f(z - h)) / (2 * h)
        with np.errstate(all="ignore"):
            cand = z - fz / fp
        # refinement only: a step beyond 1e-3 |z| is a jump to another root or to noise
        ok = np.isfinite(cand) & (np.abs(cand - z) <= 1e-3 * np.abs(z))
        ok[ok] = np.abs(f(cand[ok])) < np.abs(fz[ok])
        z = np.where(ok, cand, z)
    return z


def _cancel(zeros, poles, rtol=1e-12):
    """Remove the pairs that coincide exactly (the same filter pole in N and D)."""
    z = list(zeros)
    keep = []
    for pi in poles:
        j = next((i for i, zi in enumerate(z) if abs(zi - pi) <= rtol * max(abs(pi), 1e-300)),
                 None)
        if j is None:
            keep.append(pi)
        else:
            z.pop(j)
    return np.asarray(z, dtype=complex), np.asarray(keep, dtype=complex)


def termwise_oustaloup(H, band: tuple[float, float], N: int, refined: bool = False,
                       **kw) -> Approximation:
    """Replace every ``s^a`` of ``H`` by an Oustaloup filter (see module docstring).

    Returns an :class:`Approximation` in zero/pole/gain form whose frequency
    response is evaluated term by term in factored form (recorded in
    ``info["evaluation"]``); ``.order`` is the number of states after cancelling
    the filter poles shared by numerator and denominator (no other cancellation).
    """
    num, den = _Sum(H.num, band, N, refined), _Sum(H.den, band, N, refined)
    w0 = math.sqrt(band[0] * band[1])
    zn, pn = num.zeros_poles(w0)
    zd, pd = den.zeros_poles(w0)
    # a filter O_f used in both numerator and denominator puts the same poles in pn and
    # pd: they cancel exactly (nothing else is cancelled, as in FracTF arithmetic)
    pd_left, pn_left = _cancel(pd, pn)
    zeros, poles = np.concatenate([zn, pd_left]), np.concatenate([zd, pn_left])

    def response(s):
        return num(s) / den(s)

    s0 = np.array([1j * math.sqrt(band[0] * band[1])])
    val = response(s0)[0]
    gain = val * np.exp(np.sum(np.log(s0[0] - poles)) - np.sum(np.log(s0[0] - zeros)))
    method = "refined-oustaloup" if refined else "oustaloup"
    info = {"N": N, "design_band": band, "terms_replaced": sum(
        1 for c, a in list(H.num.terms()) + list(H.den.terms()) if a.denominator != 1),
        "evaluation": "term by term, each Oustaloup filter in factored (zero/pole) form; "
                      "poles and zeros from proper partial-fraction realisations, "
                      "refined by Newton's method on the factored sums"}
    info.update(kw.pop("info", {}))
    return Approximation.from_zpk(zeros, poles, float(np.real(gain)), band=band, method=method,
                                  info=info, response=response, **kw)
