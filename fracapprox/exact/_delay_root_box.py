"""The characteristic roots of a delayed loop in a box, checked complete by the argument principle.

Newton's method from the chain asymptotics (:func:`fracapprox.exact._delay_roots.quasi_roots`)
can converge to a neighbouring root and leave a gap in a chain: with a double open-loop
pole and a right-half-plane zero, ``(1 - s) exp(-s) / (s + 1)**2`` under a filtered PID,
the root near ``Im p = 12`` was missed, and the root-residue response that subtracts the
chain roots (:mod:`fracapprox.responses._root_residues`) was wrong by 2e-3 with an
estimate of 1e-10. Here the zeros of ``Q(s) = D0(s) + N0(s) exp(-tau s)`` in the box

    x_lo <= Re s <= x_hi,   0 <= Im s <= y_hi   (principal sheet)

are counted by the winding number of ``Q`` along its boundary and compared with the roots
found there; a shortfall triggers Newton's method from a grid over the box (spacing
``1 / (2 tau)``), and what is still missing is reported (``complete`` false), never hidden.

* ``Q`` is evaluated as ``Q(s) exp(tau min(Re s, 0))`` (a positive factor: the same
  argument, no overflow left of the axis);
* the bottom edge runs just below the real axis (``Im s = -h``, ``h`` below every root's
  imaginary part) so real roots are inside; for a fractional loop it runs along the upper
  lip of the cut ``(-inf, 0]`` and dips below the axis for ``Re s > 0`` only;
* ``y_hi`` lies half a chain spacing ``pi / tau`` above the highest root found,
  ``x_hi = max(Re p, 0) + 2 / tau``; ``x_lo`` is ``2 / tau`` left of the leftmost root
  found, moved left until ``|N0 exp(-tau s)| > 2 |D0|`` on the whole left edge (then
  ``Q`` has no zero there, and the dominance grows exponentially further left);
* each edge is sampled and refined until every step turns ``Q`` by under 45 degrees and
  moves it by under half its distance to 0 (as the Nyquist count of
  :func:`fracapprox.exact._delay_roots.delay_stability`).

References
----------
P. Henrici, *Applied and Computational Complex Analysis*, Vol. 1, Wiley, 1974, Sec. 4.10
(the argument principle and the winding number). T. Vyhlidal and P. Zitek, "Mapping based
algorithm for large-scale computation of quasi-polynomial zeros", IEEE TAC 54 (2009) 171-177.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._delay import DelayLoop
from ._delay_roots import quasi_roots

__all__ = ["RootBox", "boxed_roots"]

#: Most samples of ``Q`` on the box's boundary (beyond: the count is reported unknown).
MAX_BOUNDARY_SAMPLES = 400_000


@dataclass(frozen=True)
class RootBox:
    """Roots of ``Q`` (conjugates included, by decreasing real part) and their check.

    Attributes
    ----------
    roots : ndarray
        All roots found with ``|Im p| <= y_hi`` (also left or right of the box).
    counted : int
        Zeros of ``Q`` in the box by the argument principle (``-1``: the boundary could not
        be resolved within ``MAX_BOUNDARY_SAMPLES``).
    found : int
        Roots found in the box (``Im p >= 0``).
    box : tuple of float
        ``(x_lo, x_hi, y_hi)``.
    """

    roots: np.ndarray
    counted: int
    found: int
    box: tuple

    @property
    def complete(self) -> bool:
        """Every zero of ``Q`` in the box was found."""
        return self.counted == self.found


def _scaled_q(loop: DelayLoop):
    N0, D0, tau = loop.L0.num, loop.L0.den, loop.tau

    def g(s):
        m = np.minimum(s.real, 0.0)
        with np.errstate(all="ignore"):
            return D0(s) * np.exp(tau * m) + N0(s) * np.exp(-tau * (s - m))

    return g


def _winding(g, s: np.ndarray) -> float | None:
    """Winding number of ``g`` along the closed polyline ``s`` (first point repeated)."""
    v = g(s)
    for _ in range(60):
        if not np.all(np.isfinite(v)) or np.any(v == 0):
            return None
        dv = np.abs(np.diff(v))
        da = np.abs(np.angle(v[1:] / v[:-1]))
        bad = np.nonzero((da > math.pi / 4)
                         | (dv > 0.5 * np.minimum(np.abs(v[1:]), np.abs(v[:-1]))))[0]
        if bad.size == 0:
            return float(np.sum(np.angle(v[1:] / v[:-1]))) / (2 * math.pi)
        if s.size + bad.size > MAX_BOUNDARY_SAMPLES:
            return None
        mid = 0.5 * (s[bad] + s[bad + 1])
        # keep the upper lip of the cut: a midpoint on the real axis gets +0.0j
        mid = np.where(mid.imag == 0, mid.real + 0j, mid)
        s = np.insert(s, bad + 1, mid)
        v = np.insert(v, bad + 1, g(mid))
    return None


def _segment(a: complex, b: complex, step: float) -> np.ndarray:
    n = max(8, int(math.ceil(abs(b - a) / step)) + 1)
    u = np.linspace(0.0, 1.0, n)[:-1]
    out = a + (b - a) * u
    return np.where(out.imag == 0, out.real + 0j, out)


def _count(loop: DelayLoop, x_lo: float, x_hi: float, y_hi: float, h: float,
           cut: bool) -> int:
    step = 0.25 / loop.tau
    if cut:
        corners = [complex(x_lo, 0.0), 0j, complex(0.0, -h), complex(x_hi, -h),
                   complex(x_hi, y_hi), complex(x_lo, y_hi)]
    else:
        corners = [complex(x_lo, -h), complex(x_hi, -h), complex(x_hi, y_hi),
                   complex(x_lo, y_hi)]
    path = np.concatenate([_segment(corners[i], corners[(i + 1) % len(corners)], step)
                           for i in range(len(corners))] + [np.array([corners[0]])])
    w = _winding(_scaled_q(loop), path)
    if w is None or abs(w - round(w)) > 0.1:
        return -1
    return int(round(w))


def _left_edge(loop: DelayLoop, x: float, y_hi: float) -> float:
    """``x`` moved left until ``|N0 exp(-tau s)| > 2 |D0|`` on ``Re s = x``,
    ``0 <= Im s <= y_hi``."""
    N0, D0, tau = loop.L0.num, loop.L0.den, loop.tau
    y = np.linspace(0.0, y_hi, max(64, int(4 * y_hi * tau)))
    for _ in range(200):
        s = x + 1j * y
        with np.errstate(all="ignore"):
            ok = np.abs(N0(s)) > 2 * np.abs(D0(s)) * np.exp(tau * x)
        if np.all(ok):
            return x
        x -= 2.0 / tau
    return x


def _in_box(p: np.ndarray, x_lo: float, x_hi: float, y_hi: float) -> np.ndarray:
    return (p.real >= x_lo) & (p.real <= x_hi) & (p.imag >= 0) & (p.imag <= y_hi)


def boxed_roots(loop: DelayLoop, count: int) -> RootBox:
    """The roots of ``count`` chain branches, checked by the argument principle (module
    docstring)."""
    tau = loop.tau
    cut = not loop.L0.is_integer_order
    roots, _ = quasi_roots(loop, count)
    up = roots[roots.imag >= 0]
    if up.size == 0:
        return RootBox(roots, -1, 0, (math.nan, math.nan, math.nan))
    y_hi = float(np.max(up.imag)) + math.pi / tau
    x_hi = max(float(np.max(up.real)), 0.0) + 2.0 / tau
    x_lo = _left_edge(loop, float(np.min(up.real)) - 2.0 / tau, y_hi)
    pos = roots.imag[roots.imag > 0]
    h = min(1e-3 / tau, 0.5 * float(np.min(pos))) if pos.size else 1e-3 / tau
    counted = _count(loop, x_lo, x_hi, y_hi, h, cut)
    found = int(np.sum(_in_box(roots, x_lo, x_hi, y_hi)))
    if counted != found:
        re = np.linspace(x_lo, x_hi, int(math.ceil(2 * (x_hi - x_lo) * tau)) + 1)
        im = np.linspace(0.0, y_hi, int(math.ceil(2 * y_hi * tau)) + 1)
        grid = (re[:, None] + 1j * im[None, :]).ravel()
        roots, _ = quasi_roots(loop, count, extra_starts=grid)
        # Newton from the grid also lands far above the box: those roots come with gaps
        # (a caller subtracting every root up to the highest would leave them uncounted)
        roots = roots[np.abs(roots.imag) <= y_hi]
        found = int(np.sum(_in_box(roots, x_lo, x_hi, y_hi)))
    return RootBox(roots, counted, found, (x_lo, x_hi, y_hi))
