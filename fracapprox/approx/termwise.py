"""Term-wise Oustaloup replacement of a FracTF (the peers' method, our baseline).

Every fractional term ``c s^a`` of the numerator and denominator is replaced by
``c s^n O_f(s)`` with ``a = n + f`` (``n = trunc(a)`` for Oustaloup,
``n = floor(a)`` for the refined filter, which needs ``0 < f < 1``) and
``O_f`` the (refined) Oustaloup filter of ``s^f`` on the design band; integer
terms are kept exactly. This is what FOMCON's ``oustapp`` does.

Numerically (never through polynomial coefficients): terms that share the
fractional part ``f`` are grouped into ``P_f(s) O_f(s)`` with an exact
polynomial ``P_f``; each sum ``T(s) = sum_f P_f(s) O_f(s)`` is expanded in
partial fractions over the (distinct) filter poles plus a polynomial part;
its zeros are the finite generalised eigenvalues of the Rosenbrock pencil of a
descriptor realisation. Frequency responses are evaluated term by term with
each filter in factored form.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import scipy.linalg

from .oustaloup import oustaloup_zpk, refined_oustaloup_zpk
from .result import Approximation, _symmetrise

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
        out = np.zeros(s.shape, dtype=complex)
        for zpk, g in self.pieces:
            pol = sum(c * s**n for n, c in g.items())
            out = out + (pol if zpk is None else pol * _zpk_eval(*zpk, s))
        return out * s ** float(self.m) if self.m else out

    def partial_fractions(self):
        """Poles, residues and ascending polynomial coefficients of ``T / s^m``."""
        poles, res = [], []
        deg = max(max(g) for _, g in self.pieces)
        poly = np.zeros(deg + 1, dtype=complex)
        for zpk, g in self.pieces:
            if zpk is None:
                for n, c in g.items():
                    poly[n] += c
                continue
            p, r, K = _filter_pf(*zpk)
            rr = np.zeros_like(r)
            for n, c in g.items():
                # s^n (K + sum r/(s-p)) = K s^n + sum r [p^n/(s-p) + sum_j s^j p^(n-1-j)]
                poly[n] += c * K
                rr += c * r * p**n
                for j in range(n):
                    poly[j] += c * np.sum(r * p ** (n - 1 - j))
            poles.append(p)
            res.append(rr)
        p = np.concatenate(poles) if poles else np.zeros(0, complex)
        r = np.concatenate(res) if res else np.zeros(0, complex)
        return p, r, poly.real

    def zeros_poles(self):
        p, r, a = self.partial_fractions()
        n, q = p.size, a.size - 1
        # descriptor realisation: diag(p) part plus polynomial part a_1 s + ... + a_q s^q
        # as C_p (s J - I)^{-1} B_p with J the nilpotent lower shift of size q + 1
        nq = q + 1 if q >= 1 else 0
        N = n + nq
        A = np.zeros((N, N), dtype=complex)
        E = np.zeros((N, N), dtype=complex)
        B = np.zeros(N, dtype=complex)
        C = np.zeros(N, dtype=complex)
        A[range(n), range(n)] = p
        E[range(n), range(n)] = 1.0
        B[:n] = 1.0
        C[:n] = r
        if nq:
            A[n:, n:] = np.eye(nq)
            E[n + 1:, n:-1] += np.eye(nq - 1)
            B[n] = 1.0
            C[n:] = -np.concatenate([[0.0], a[1:]])
        M = np.zeros((N + 1, N + 1), dtype=complex)
        M[:N, :N], M[:N, N], M[N, :N], M[N, N] = A, B, C, a[0]
        EE = np.zeros_like(M)
        EE[:N, :N] = E
        ev = scipy.linalg.eigvals(M, EE)
        scale = max(np.max(np.abs(p)) if p.size else 1.0, 1.0)
        z = ev[np.isfinite(ev) & (np.abs(ev) < 1e10 * scale)]
        origin = np.zeros(-self.m, dtype=complex)
        return _symmetrise(z), np.concatenate([p, origin])


def _cancel(zeros, poles, rtol=1e-12):
    """Remove pole/zero pairs that coincide (the same filter pole in N and D)."""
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
    coincident filter poles of numerator and denominator.
    """
    num, den = _Sum(H.num, band, N, refined), _Sum(H.den, band, N, refined)
    zn, pn = num.zeros_poles()
    zd, pd = den.zeros_poles()
    zeros, poles = _cancel(np.concatenate([zn, pd]), np.concatenate([zd, pn]))

    def response(s):
        return num(s) / den(s)

    s0 = np.array([1j * math.sqrt(band[0] * band[1])])
    val = response(s0)[0]
    gain = val * np.exp(np.sum(np.log(s0[0] - poles)) - np.sum(np.log(s0[0] - zeros)))
    method = "refined-oustaloup" if refined else "oustaloup"
    info = {"N": N, "design_band": band, "terms_replaced": sum(
        1 for c, a in list(H.num.terms()) + list(H.den.terms()) if a.denominator != 1),
        "evaluation": "term by term, each Oustaloup filter in factored (zero/pole) form; "
                      "poles and zeros from Rosenbrock pencils of descriptor realisations"}
    info.update(kw.pop("info", {}))
    return Approximation.from_zpk(zeros, poles, float(np.real(gain)), band=band, method=method,
                                  info=info, response=response, **kw)
