"""Exact stability of a delayed loop: the argument principle plus Newton's method on the roots.

The closed-loop poles of ``L = L0 exp(-tau s)``, ``L0 = N0/D0``, are the zeros of the
quasi-polynomial ``Q(s) = D0(s) + N0(s) exp(-tau s)`` on the principal sheet.

Count (the verdict)
    The number of zeros of ``Q`` with ``Re s > 0`` is ``P + W``: ``P`` the zeros of
    ``D0`` there (open-loop unstable poles, principal sheet) and ``W`` the winding
    number of ``1 + L`` along the boundary of the right half-disk ``|s| < R`` (indented
    around ``s = 0``): the Nyquist criterion on the principal sheet (Hwang and Cheng
    2006; Merrikh-Bayat and Karimi-Ghartemani 2009). ``R`` is certified from the
    coefficients: ``sum |n_k| R**b_k < |d_n| R**deg - sum_rest |d_k| R**a_k`` proves
    ``|L(s)| <= |L0(s)| < 1`` on the whole arc (``|exp(-tau s)| <= 1`` for
    ``Re s >= 0``), so ``1 + L`` stays in the right half-plane there and the arc adds
    exactly ``2 arg(1 + L(jR))``. Along the imaginary axis ``1 + L(j omega)`` is sampled
    and refined until every step turns by less than 45 degrees and moves by less than
    half the distance to 0 (``exp(-j omega tau)`` sets the density, about
    ``R tau`` samples). ``|1 + L(j omega)|`` at rounding level is a root on the axis:
    not stable (marginal).

Roots (reported like the poles of :class:`fracapprox.Stability`)
    Newton's method on ``Q`` from (i) the asymptotics of the chains, ``p_k`` with
    ``L0(p) exp(-tau p) = -1`` and ``L0 ~ c s**-r`` at high frequency (retarded:
    ``p = (-log(-p**r / c) + 2 pi i k) / tau``, iterated; neutral:
    ``exp(-tau p) = -1/c``), (ii) the delay-free closed-loop poles, and (iii) a grid in
    ``0 <= Im s <= 2 pi / tau``; distinct roots with ``Im p >= 0`` and their
    conjugates, sorted by decreasing real part. The count is checked against the roots
    found with ``Re p > 0``.

References
----------
C. Hwang and Y.-C. Cheng, "A numerical algorithm for stability testing of fractional
delay systems", Automatica 42 (2006) 825-831. F. Merrikh-Bayat and M.
Karimi-Ghartemani, "An efficient numerical algorithm for stability testing of
fractional-delay systems", ISA Trans. 48 (2009) 32-37. T. Vyhlidal and P. Zitek,
"Mapping based algorithm for large-scale computation of quasi-polynomial zeros",
IEEE TAC 54 (2009) 171-177. C. Bonnet and J. R. Partington, Automatica 38 (2002)
1133-1138. R. Bellman and K. L. Cooke, *Differential-Difference Equations* (1963).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from ._delay import DelayLoop
from ._fracpoly import FracPoly

__all__ = ["DelayStability", "delay_stability", "quasi_roots", "characteristic"]

_EPS = np.finfo(float).eps
#: Largest number of samples of ``1 + L(j omega)`` on the axis.
MAX_SAMPLES = 2_000_000


@dataclass(frozen=True)
class DelayStability:
    """Result of :func:`delay_stability` (``fa.stability`` of a delayed loop).

    Attributes
    ----------
    stable : bool
        No zero of ``Q`` with ``Re s >= 0`` (argument principle) and, for a neutral
        loop, ``|c| < 1``.
    poles : numpy.ndarray
        The rightmost roots found by Newton's method (principal sheet), sorted by
        decreasing real part (conjugate pairs both listed).
    unstable_count : int
        Zeros with ``Re s > 0`` from the argument principle (the verdict's source);
        ``-1``: infinitely many (a neutral loop with ``|c| > 1``).
    kind : {"retarded", "neutral"}
    tau : float
        Loop delay.
    chain_abscissa : float
        Where the root chains go: ``-inf`` (retarded) or ``ln|c| / tau`` (neutral).
    method : str
        ``"argument-principle+newton"``.
    residual : float
        Largest ``|Q(p)| / (sum |terms|)`` over the reported roots.
    """

    stable: bool
    poles: np.ndarray
    unstable_count: int
    kind: str
    tau: float
    chain_abscissa: float
    method: str
    residual: float

    def __bool__(self) -> bool:
        return self.stable

    @property
    def unstable_poles(self) -> np.ndarray:
        return self.poles[self.poles.real >= -1e-10 * np.abs(self.poles)]


def characteristic(loop: DelayLoop):
    """``Q(s)``, ``Q'(s)`` and the size ``sum |terms|`` of ``Q`` (vectorised callables)."""
    N0, D0, tau = loop.L0.num, loop.L0.den, loop.tau
    dN, dD = N0.derivative(), D0.derivative()

    def Q(s):
        e = np.exp(-tau * s)
        return D0(s) + N0(s) * e

    def dQ(s):
        e = np.exp(-tau * s)
        return dD(s) + (dN(s) - tau * N0(s)) * e

    def size(s):
        r = np.abs(s)
        return D0.abs_evaluate(r) + N0.abs_evaluate(r) * np.abs(np.exp(-tau * s))

    return Q, dQ, size


def _newton(loop: DelayLoop, z0: np.ndarray, iters: int = 60) -> tuple[np.ndarray, np.ndarray]:
    Q, dQ, size = characteristic(loop)
    z = np.asarray(z0, dtype=complex).copy()
    with np.errstate(all="ignore"):
        for _ in range(iters):
            step = Q(z) / dQ(z)
            step = np.where(np.isfinite(step), step, 0)
            # keep on the principal sheet: no step across the cut
            z = z - step
            z = np.where(z.imag == 0, z + 0j, z)
            if np.all(np.abs(step) <= 4 * _EPS * np.maximum(np.abs(z), 1e-300)):
                break
        res = np.abs(Q(z)) / size(z)
    ok = np.isfinite(z) & (res < 1e-9)
    if not loop.L0.is_integer_order:
        # the principal sheet: the cut (-inf, 0] is not in the domain (an integer-order Q is
        # entire, and its negative real roots count: they were dropped here once, and the
        # rightmost root of (1 - s/2) exp(-s) / ((s + 1)(s/2 + 1)) under PI, -0.398, was
        # missing from the reported poles)
        ok &= np.abs(np.angle(z)) < math.pi
    return z[ok], res[ok]


def _chain_starts(loop: DelayLoop, count: int) -> np.ndarray:
    L0, tau = loop.L0, loop.tau
    if L0.num.is_zero:
        return np.zeros(0, dtype=complex)
    c = L0.num.leading_coefficient / L0.den.leading_coefficient
    r = float(L0.relative_degree)
    out = []
    for k in range(-1, count):
        for branch in (2 * k + 1, 2 * k):  # exp(-tau p) = -p**r / c: odd or even turns
            p = complex(0.0, (branch + 0.5) * math.pi / tau) + 1j * 0.0
            for _ in range(40):
                if r:
                    w = -(p**r) / c
                else:
                    w = complex(-1.0 / c)
                if w == 0:
                    break
                p = (-cmath.log(w) + 2j * math.pi * branch) / tau
                if r == 0:
                    break
            if p.imag >= 0:
                out.append(p)
    return np.array(out, dtype=complex)


def quasi_roots(loop: DelayLoop, count: int = 10, extra_starts=()) -> tuple[np.ndarray, float]:
    """Distinct roots of ``Q`` from the chain asymptotics, the delay-free poles and a grid.

    ``count`` chain branches on each side. Returns the roots (conjugates included) sorted
    by decreasing real part, and the largest relative residual.
    """
    tau = loop.tau
    starts = [_chain_starts(loop, count), np.asarray(list(extra_starts), dtype=complex)]
    # a grid over the first strip above the real axis, scaled to the loop
    im = np.linspace(0.0, 2 * math.pi / tau, 13)
    re = np.linspace(-3.0 / tau, 2.0 / tau, 11)
    starts.append((re[:, None] + 1j * im[None, :]).ravel())
    z, res = _newton(loop, np.concatenate(starts))
    z = np.where(np.abs(z.imag) <= 1e-12 * np.abs(z), z.real + 0j, z)
    z = z[z.imag >= 0]
    keep: list[complex] = []
    rk: list[float] = []
    for zi, ri in zip(z, res):
        # Newton from a grid start can stop ~1e-8 short of a root (an ill-conditioned one:
        # six copies of -0.657 + 0.385j, 1e-8 apart, of a fitted canceller's loop made the
        # root box's count fail); distinct roots are much further apart than 1e-6 |p|
        if not any(abs(zi - k) <= 1e-6 * max(abs(k), 1e-300) for k in keep):
            keep.append(complex(zi))
            rk.append(float(ri))
    p = np.array(keep, dtype=complex)
    p = np.concatenate([p, np.conj(p[p.imag > 0])])
    order = np.lexsort((-p.imag, -p.real))
    return p[order], (max(rk) if rk else 0.0)


def _certified_radius(N0: FracPoly, D0: FracPoly) -> float:
    """An ``R`` with ``|L0(s)| < 1`` on ``|s| >= R`` (any ``arg s``), from the coefficients."""
    lead_d, deg = abs(D0.leading_coefficient), float(D0.degree)
    rest = [(abs(c), float(a)) for c, a in D0.terms() if a != D0.degree]

    def ok(R):
        low = lead_d * R**deg - sum(c * R**a for c, a in rest)
        return low > 0 and N0.abs_evaluate(np.array([R]))[0] < 0.999 * low

    R = 1.0
    for _ in range(2000):
        if ok(R):
            # larger R stay certified once the leading terms dominate: check a few
            if all(ok(R * f) for f in (1.5, 3.0, 10.0, 100.0)):
                return R
        R *= 1.25
    raise ValueError("L0: no frequency beyond which |L0| < 1 could be certified (is |c| < 1?)")


def _winding_axis(f, w: np.ndarray) -> tuple[float, float]:
    """Continuous arg change of ``f(j w)`` along ascending ``w`` (refined); min ``|f|``."""
    v = f(1j * w)
    for _ in range(60):
        dv = np.abs(np.diff(v))
        da = np.abs(np.angle(v[1:] / v[:-1]))
        bad = np.nonzero((da > math.pi / 4) | (dv > 0.5 * np.minimum(np.abs(v[1:]),
                                                                     np.abs(v[:-1]))))[0]
        if bad.size == 0:
            break
        if w.size + bad.size > MAX_SAMPLES:
            raise ValueError("stability: the Nyquist plot of the delayed loop needs more than "
                             f"{MAX_SAMPLES} samples; its crossover is too far above 1/tau")
        mid = 0.5 * (w[bad] + w[bad + 1])
        w = np.insert(w, bad + 1, mid)
        v = np.insert(v, bad + 1, f(1j * mid))
    return float(np.sum(np.angle(v[1:] / v[:-1]))), float(np.min(np.abs(v)))


def delay_stability(loop: DelayLoop, open_loop_poles: np.ndarray, count: int = 10
                    ) -> DelayStability:
    """Stability of ``1 + L0 exp(-tau s)`` (module docstring).

    Parameters
    ----------
    loop : DelayLoop
    open_loop_poles : ndarray
        Zeros of ``D0`` on the principal sheet (``P`` counts those with ``Re > 0``).
    count : int
        Chain branches tried by Newton's method.
    """
    N0, D0, tau = loop.L0.num, loop.L0.den, loop.tau
    olp = np.asarray(open_loop_poles, dtype=complex)
    axis = olp[(olp != 0) & (np.abs(olp.real) <= 1e-12 * np.abs(olp))]
    if axis.size:
        raise ValueError(f"L0: open-loop poles on the imaginary axis {axis.tolist()} (other "
                         f"than s = 0) are not supported by the delayed Nyquist count")
    P = int(np.sum(olp.real > 0))
    if loop.kind == "neutral" and abs(loop.c) >= 1:
        # the chain tends to Re s = ln|c| / tau >= 0: infinitely many roots there (|c| > 1),
        # or accumulating at the axis (|c| = 1); no finite count, the roots show the chain
        roots, resid = quasi_roots(loop, count)
        return DelayStability(stable=False, poles=roots,
                              unstable_count=-1 if abs(loop.c) > 1 else 0, kind=loop.kind,
                              tau=tau, chain_abscissa=math.log(abs(loop.c)) / tau,
                              method="neutral chain (|c| >= 1)+newton", residual=resid)

    def f(s):
        with np.errstate(all="ignore"):
            return 1.0 + N0(s) / D0(s) * np.exp(-tau * s)

    R = max(_certified_radius(N0, D0), 4.0 / tau)
    origin = D0.lowest > N0.lowest if not N0.is_zero else False
    # the indentation radius: far below every scale of the loop
    scales = [abs(p) for p in olp if p != 0] + [1.0 / tau, R]
    eps_r = min(scales) * 1e-6
    n = int(min(MAX_SAMPLES // 4, max(2000, 8 * R * tau)))
    w = np.concatenate([np.geomspace(eps_r, min(1.0 / tau, R), 400)[:-1],
                        np.linspace(min(1.0 / tau, R), R, n)])
    phi, mind = _winding_axis(f, w)
    if origin:
        th = np.linspace(math.pi / 2, -math.pi / 2, 2001)
        v = f(eps_r * np.exp(1j * th))
        indent = float(np.sum(np.angle(v[1:] / v[:-1])))
    else:
        indent = 0.0
    v_r = complex(f(1j * R))
    arc = 2 * cmath.phase(v_r)
    total = -2 * phi + indent + arc
    W = int(round(total / (2 * math.pi)))
    marginal = mind <= 1e-10
    roots, resid = quasi_roots(loop, count)
    found = int(np.sum(roots.real > 0))
    Z = P + W
    if found > Z:  # Newton found more than counted: believe the roots (they are checked)
        Z = found
    chain = -math.inf if loop.kind == "retarded" else (
        math.log(abs(loop.c)) / tau if loop.c else -math.inf)
    stable = Z == 0 and not marginal and chain < 0
    return DelayStability(stable=bool(stable), poles=roots, unstable_count=int(Z),
                          kind=loop.kind, tau=tau, chain_abscissa=chain,
                          method="argument-principle+newton", residual=resid)
