"""Pole subtraction for the default inverse Laplace method.

The poles ``p_k`` of ``F`` off the origin are removed with their principal
parts, ``R(s) = F(s) - sum_k sum_j a_{k,j} / (s - p_k)**j``, so that ``R`` is
analytic except on the branch cut ``(-inf, 0]`` and can be inverted on the
Weideman-Trefethen parabola of :mod:`fracapprox.responses._contours`; the
principal parts are added back in closed form. See the module docstring of
:mod:`fracapprox.responses._contours` for the method and its references.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._contours import (
    _EPS,
    BLOCK_RATIO,
    LEAVE_DEPTH,
    PARABOLA_NODES,
    Inversion,
    evaluate,
)

__all__ = ["PrincipalParts", "principal_parts", "invert_subtracted", "LEAVE_DEPTH", "CLUSTER_TOL"]

#: Poles closer than this relative to their modulus (``|p_i - p_j| <= CLUSTER_TOL |p_i|``)
#: are treated as one cluster. Relative, so that clustering is the same at every time scale
#: (it was ``CLUSTER_TOL * max(1, |p|)``, an absolute 1e-3 below ``|p| = 1``, which lumped the
#: distinct poles ``1e-4 exp(+-2i pi/3)`` of ``1/(s^1.5 + 1e-6)`` into one cluster on the cut).
CLUSTER_TOL = 1e-3
#: Trapezoidal nodes on the circle used for Laurent coefficients of clusters.
CIRCLE_NODES = 64


@dataclass(frozen=True)
class PrincipalParts:
    """Principal parts ``sum_j coef[k][j-1] / (s - center[k])**j`` of ``F``.

    Attributes
    ----------
    centers : ndarray
        Pole (or pole-cluster) locations.
    coefs : tuple of ndarray
        ``coefs[k][j - 1]`` is the Laurent coefficient of ``(s - centers[k])**-j``.
    error : ndarray
        Estimated relative error of each centre's coefficients.
    pole_error : ndarray, optional
        Estimated absolute error of each centre's position (simple poles whose
        position was found numerically: Newton residual plus root condition,
        see :func:`fracapprox.responses._timeresp.invert_fractf`); ``None``: the
        round-off model ``8 eps |p|`` only.
    residue_error : ndarray, optional
        Estimated absolute error of each simple pole's residue (0 for clusters,
        whose coefficients are covered by ``error``).
    coef_noise : tuple of ndarray, optional
        Clusters: absolute round-off level ``1e3 eps max|F| rho**j`` of the
        quadrature for every Laurent coefficient ``j = 1..J`` (kept or dropped as
        negligible); its effect ``sum_j noise_j t**(j-1) / (j-1)!`` grows with
        ``t`` (a near-double pair 8.7e-4 apart: 1.8e-11 at ``t = 4.2`` against
        an estimate of 5e-12 before it was counted). Empty for simple poles.
    """

    centers: np.ndarray
    coefs: tuple
    error: np.ndarray
    pole_error: np.ndarray | None = None
    residue_error: np.ndarray | None = None
    coef_noise: tuple | None = None

    def __call__(self, s: np.ndarray) -> np.ndarray:
        out = np.zeros(np.shape(s), dtype=complex)
        for k in range(len(self.centers)):
            out = out + self.part(k, s)
        return out

    def part(self, k: int, s: np.ndarray) -> np.ndarray:
        """The principal part at ``centers[k]`` evaluated at ``s``."""
        z = 1.0 / (np.asarray(s, dtype=complex) - self.centers[k])
        out = np.zeros(z.shape, dtype=complex)
        zj = np.ones_like(z)
        for aj in self.coefs[k]:
            zj = zj * z
            out = out + aj * zj
        return out

    def time_term(self, k: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``sum_j a_j t**(j-1) e^(p t)/(j-1)!`` for centre ``k``, and its error estimate.

        The estimate is ``A(t) (e + 8 eps) + A(t) (exp(dp t) - 1) + |e^(p t)| dr``,
        with ``A(t) = sum_j |a_j| t**(j-1) |e^(p t)| / (j-1)!`` (no cancellation
        between the terms is assumed), ``e`` the coefficients' relative error,
        ``dp = max(8 eps |p|, pole_error)`` the position error (its effect grows
        like ``t |residue|``) and ``dr`` the residue error.
        """
        t = np.asarray(t, dtype=float)
        c, a, e = self.centers[k], self.coefs[k], self.error[k]
        ept = np.exp(c * t)
        term = np.zeros(t.shape, dtype=complex)
        size = np.zeros(t.shape)
        tj = np.ones(t.shape)
        for j, aj in enumerate(a):
            term = term + aj * tj * ept
            size = size + abs(aj) * tj
            tj = tj * t / (j + 1)
        size = size * np.abs(ept)
        dp = 8 * _EPS * abs(c)
        if self.pole_error is not None:
            dp = max(dp, float(self.pole_error[k]))
        dr = float(self.residue_error[k]) if self.residue_error is not None else 0.0
        err = size * (e + 8 * _EPS) + size * np.expm1(dp * t) + np.abs(ept) * dr
        if self.coef_noise is not None and len(self.coef_noise[k]):
            tj = np.ones(t.shape)
            noise = np.zeros(t.shape)
            for j, nj in enumerate(self.coef_noise[k]):
                noise = noise + nj * tj
                tj = tj * t / (j + 1)
            err = err + np.abs(ept) * noise
        return term, err

    def time_terms(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Inverse transform of all principal parts and its error estimate."""
        t = np.asarray(t, dtype=float)
        y = np.zeros(t.shape, dtype=complex)
        err = np.zeros(t.shape)
        for k in range(len(self.centers)):
            yk, ek = self.time_term(k, t)
            y, err = y + yk, err + ek
        return y, err


def _circle_radius(center: complex, others: np.ndarray, spread: float, cut: bool) -> float:
    """Radius of the circle for Laurent coefficients: half the distance to other singularities."""
    dist = [abs(center)]  # the origin (branch point or pole)
    if cut and center.real < 0:
        dist.append(abs(center.imag))  # the branch cut (-inf, 0]
    if others.size:
        dist.append(float(np.min(np.abs(others - center))))
    return max(0.5 * min(dist), 4 * spread) if spread > 0 else 0.5 * min(dist)


def principal_parts(
    F: Callable,
    poles,
    residues=None,
    *,
    cluster_tol: float = CLUSTER_TOL,
    circle_nodes: int = CIRCLE_NODES,
    cut: bool = True,
    pole_errors=None,
    residue_errors=None,
) -> PrincipalParts:
    """Principal parts of ``F`` at the given poles (the origin is skipped).

    Parameters
    ----------
    F : callable
        Vectorised ``F(s)``.
    poles : array_like
        Poles of ``F`` (complex; conjugate pairs both listed; repeated values
        for multiple poles). Poles at ``s = 0`` are ignored (the contour
        encloses the origin).
    residues : array_like, optional
        Residues of simple poles, aligned with ``poles`` (e.g. ``N(p)/D'(p)``
        computed analytically by the caller). Used for poles that are not in a
        cluster; otherwise, and when not given, coefficients come from
        quadrature.
    cluster_tol : float
        Poles within ``cluster_tol * |p|`` of each other form a cluster
        (double poles, near-double poles); relative, hence the same at every
        time scale.
    circle_nodes : int
        Nodes of the trapezoidal rule on the circle around a cluster.
    cut : bool
        Whether ``F`` has a branch cut on ``(-inf, 0]`` (fractional powers);
        ``False`` for rational ``F``, whose poles may lie on the negative axis.
    pole_errors, residue_errors : array_like, optional
        Absolute error estimates of ``poles`` and ``residues`` (aligned with
        them), carried into :class:`PrincipalParts` for the simple poles that
        use ``residues``; their effect on the response grows with
        ``t |residue|`` (see :meth:`PrincipalParts.time_term`).

    Returns
    -------
    PrincipalParts

    Notes
    -----
    Simple poles use ``residues`` when given and finite (error ``~ 8 eps``);
    a non-finite residue (``D'(p) = 0``: a multiple pole listed once) falls
    back to quadrature. A cluster of
    ``m`` poles around its centroid ``c`` gets the Laurent coefficients
    ``a_j = (1 / 2 pi i) oint F(s) (s - c)**(j-1) ds``, ``j = 1..J``
    (``J = 2m + 10``, dropping negligible ones), by the trapezoidal rule on a
    circle of radius ``rho`` = half the distance to the nearest other
    singularity (other poles, the origin, the cut), which converges
    geometrically like ``(rho / d)**M``. Truncating at ``J`` leaves terms of
    size ``(spread / rho)**J``; a true double pole is exact.
    """
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if p.ndim != 1 or not np.all(np.isfinite(p)):
        raise ValueError("poles: expected a 1-D array of finite complex numbers")
    r = None
    if residues is not None:
        r = np.atleast_1d(np.asarray(residues, dtype=complex))
        if r.shape != p.shape:
            raise ValueError(
                f"residues: expected one residue per pole ({p.size}), got shape {r.shape}"
            )
    keep = p != 0
    p = p[keep]
    r = r[keep] if r is not None else None
    dps = np.zeros(p.size) if pole_errors is None else np.atleast_1d(
        np.asarray(pole_errors, dtype=float))[keep]
    drs = np.zeros(p.size) if residue_errors is None else np.atleast_1d(
        np.asarray(residue_errors, dtype=float))[keep]
    # group into clusters (single linkage)
    label = -np.ones(p.size, dtype=int)
    nlab = 0
    for i in range(p.size):
        if label[i] >= 0:
            continue
        label[i] = nlab
        stack = [i]
        while stack:
            k = stack.pop()
            near = np.abs(p - p[k]) <= cluster_tol * abs(p[k])
            for j in np.nonzero(near & (label < 0))[0]:
                label[j] = nlab
                stack.append(j)
        nlab += 1
    centers, coefs, errs, perr, rerr, noises = [], [], [], [], [], []
    for lab in range(nlab):
        idx = np.nonzero(label == lab)[0]
        if idx.size == 1 and r is not None and np.isfinite(r[idx[0]]):
            centers.append(p[idx[0]])
            coefs.append(np.array([r[idx[0]]]))
            errs.append(8 * _EPS)
            perr.append(dps[idx[0]])
            rerr.append(drs[idx[0]])
            noises.append(np.zeros(0))
            continue
        c = complex(np.mean(p[idx]))
        spread = float(np.max(np.abs(p[idx] - c)))
        others = p[label != lab]
        rho = _circle_radius(c, others, spread, cut)
        if cut and c.real < 0 and abs(c.imag) <= 1e-6 * abs(c):
            continue  # on the cut: enclosed by the contour, left to it (see invert_subtracted)
        if not rho > 0:
            raise ValueError(
                f"poles: cannot isolate the pole (cluster) at {c} from the branch cut or the "
                f"origin; pass its residue (simple pole) or use method='talbot'"
            )
        m = idx.size
        jmax = 2 * m + 10  # negligible coefficients are dropped below (a multiple pole
        # listed once is caught this way too)
        theta = 2 * math.pi * np.arange(circle_nodes) / circle_nodes
        z = rho * np.exp(1j * theta)
        vals = evaluate(F, c + z)
        # a_j = mean(F z^j) over the circle (ds = i z dtheta)
        a = np.array([np.mean(vals * z**j) for j in range(1, jmax + 1)])
        # keep a_j above the quadrature's round-off level eps max|F| rho**j
        noise = 1e3 * _EPS * np.max(np.abs(vals)) * rho ** np.arange(1, jmax + 1)
        last = np.nonzero(np.abs(a) > noise)[0]
        a = a[: last[-1] + 1] if last.size else a[:1]
        centers.append(c)
        coefs.append(a)
        errs.append(1e3 * _EPS + (spread / rho) ** jmax if m > 1 else 1e3 * _EPS)
        perr.append(0.0)  # the expansion point is exact; the coefficients carry the error
        rerr.append(0.0)
        noises.append(noise)
    return PrincipalParts(
        centers=np.array(centers, dtype=complex), coefs=tuple(coefs), error=np.array(errs),
        pole_error=np.array(perr, dtype=float), residue_error=np.array(rerr, dtype=float),
        coef_noise=tuple(noises),
    )


def invert_subtracted(
    F: Callable,
    t: np.ndarray,
    parts: PrincipalParts,
    n: int = PARABOLA_NODES,
    condition: Callable | None = None,
    *,
    block_ratio: float = BLOCK_RATIO,
) -> Inversion:
    """Default method: subtract the principal parts, invert the rest on shared parabolas.

    Times are grouped in blocks ``[t0, L t0]`` (``L <= block_ratio``, the
    ascending times from the first one not yet covered); each block has one
    parabola (:func:`fracapprox.responses._contours.parabola_block`), ``F`` is
    evaluated once on it and the block's inverse is one matrix product
    ``Im(exp(t s^T) (w * R(s)))``. A block of one time is the single-time
    parabola of Weideman-Trefethen (``n`` nodes); ``block_ratio = 1`` gives one
    contour per time, the numbers of release 0.1.0 (slowly: one Python-level
    block per time; kept for comparison in ``benchmarks/bench_speed_responses.py``).

    In each block a pole ``p`` is subtracted when its preimage
    ``u_p = -i (sqrt(p / mu) - 1)`` under the parabola map lies within
    ``LEAVE_DEPTH`` of the real ``u`` axis (``Im u_p < LEAVE_DEPTH``, i.e. the
    pole is outside or near the contour and would spoil the trapezoidal rule);
    poles deeper inside (``Im u_p >= LEAVE_DEPTH``, close to the cut, where
    the strip of analyticity ``|Im u| < 1`` ends anyway) are left to the
    contour, which encloses them. This matters for poles a hair above the cut
    (Example 1: ``-0.2 +- 4e-5 j``; subtracting them costs about 1e-4). Then

        f(t) = L^-1[F - sum_(subtracted) P_k](t) + sum_(subtracted) p_k(t),

    with ``P_k`` the principal parts and ``p_k(t)`` their closed-form inverse
    (:class:`PrincipalParts`); the error estimate adds the contour's model
    estimate (``K exp(-c N) S``, ``c = 2 pi / sqrt(1 + 8 L)``, plus round-off
    scaled by ``condition`` and the truncation term), the residue-term errors
    (pole position and residue errors included, growing with ``t``) and, for
    each pole left to the contour, the contour's relative error
    ``K exp(-c N)`` on that pole's own contribution ``|p_k(t)|`` (which can
    dwarf the response at small ``t``).

    Parameters
    ----------
    F : callable
        Vectorised ``F(s)`` with ``F(conj s) = conj F(s)`` (real ``f``).
    t : ndarray
        Times ``> 0``, strictly increasing.
    parts : PrincipalParts
        The poles of ``F`` off the origin.
    n : int
        Parabola nodes of a single-time block; a block of ratio ``L`` gets
        ``ceil(n sqrt(1 + 8 L) / 3)`` so that its rate ``exp(-c N)`` is that of
        the single-time contour, ``exp(-2 pi n / 3)``.
    condition : callable, optional
        Relative condition number of the evaluation of ``F`` at ``s`` (e.g.
        ``sum |c_k| |s|**a_k / |N(s)| + (same for D)`` for ``F = N/D``); the
        round-off part of the estimate is ``2 eps sum_k |term_k| cond_k``.
        Without it ``F`` is assumed evaluated to ``8 eps``.
    block_ratio : float
        Largest ``t_max / t_min`` of a block (default ``BLOCK_RATIO`` = 4).

    Returns
    -------
    Inversion
        ``evaluations`` is the number of evaluations of ``F`` per time point
        (rounded up).
    """
    from ._shared_contours import invert_shared

    def values(s):
        f = evaluate(F, s)[None, :]
        return f, (None if condition is None else np.asarray(condition(s))[None, :])

    return invert_shared(values, t, [parts], n, block_ratio)[0]
