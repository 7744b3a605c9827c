"""Pole relocation: vector fitting (Sanathanan-Koerner iteration) with Lawson reweighting.

One vector-fitting step (Gustavsen and Semlyen 1999) with the current poles
``a_k`` solves the linear least-squares problem

    w_i [ (d + sum_k r_k/(s_i - a_k)) - H_i sum_k c_k/(s_i - a_k) ] = w_i H_i

for ``r, d, c``; the new poles are the zeros of
``sigma(s) = 1 + sum_k c_k/(s - a_k)``: the eigenvalues of ``A - B C`` of a real
(block-diagonal) realisation of ``sigma - 1``, so they are exactly conjugate
symmetric; complex-conjugate pairs arise where they help. Any new pole with
``Re >= 0`` is reflected into the open left half-plane (``a -> -|Re a| + j Im a``,
the standard VF flip), so every iterate is stable.

The rows are weighted by ``w_i = weight_i / |H_i|`` (relative error). After
``vf_iterations`` plain steps, Lawson's iteratively reweighted least squares
multiplies the weights by the current error, ``l_i <- l_i |e_i|`` (normalised),
which drives the weighted L2 solution toward the equi-ripple (minimax) one
while the poles keep moving; the poles with the smallest maximum error seen
are returned. The final minimax residues come from
:func:`fracapprox.approx._convex.fit_residues`.

References
----------
B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain
responses by vector fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999.
C. L. Lawson, "Contributions to the theory of linear least maximum
approximation", PhD thesis, UCLA, 1961; Y. Nakatsukasa, L. N. Trefethen, "An
algorithm for real and complex rational minimax approximation", SIAM J. Sci.
Comput. 42(5):A3157-A3179, 2020 (AAA-Lawson).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .._shared.blas import single_thread_blas
from ._convex import PoleBasis, _times

__all__ = ["vf_step", "relocate_poles", "initial_poles"]

#: ``patience``: a Lawson step "gains" when it lowers the best max error by more than
#: this (relative): far above the rounding of the max error, far below the gains of the
#: steps that find the best poles (factors of 2-4 over the first 5-8 Lawson steps).
PATIENCE_GAIN = 1e-3
#: Smallest ``|Re p| / |p|`` allowed for a relocated pole (keeps it off the axis).
MIN_DAMPING = 1e-6


def initial_poles(band: tuple[float, float], n: int, widen: float) -> np.ndarray:
    """``n`` real poles ``-geomspace(wb/widen, wh*widen, n)``."""
    return -np.geomspace(band[0] / widen, band[1] * widen, n).astype(complex)


def _real_realisation(basis: PoleBasis, c: np.ndarray):
    """Real (A, B, C) of ``sum_k c_k phi_k(s)`` in the basis of :class:`PoleBasis`."""
    nr, nc = basis.real.size, basis.upper.size
    n = nr + 2 * nc
    A = np.zeros((n, n))
    B = np.zeros(n)
    C = np.zeros(n)
    A[range(nr), range(nr)] = basis.real
    B[:nr] = 1.0
    C[:nr] = c[:nr]
    for j, a in enumerate(basis.upper):
        i = nr + 2 * j
        A[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        B[i] = 2.0
        C[i], C[i + 1] = c[nr + j], c[nr + nc + j]
    return A, B, C


def _stabilise(p: np.ndarray, real_only: bool) -> np.ndarray:
    re = -np.maximum(np.abs(p.real), MIN_DAMPING * np.abs(p))
    p = re + 1j * p.imag
    if real_only:
        # a complex pair is split into two real poles at |a| / 2 and 2 |a|
        up = p[p.imag > 0]
        p = np.concatenate([p[p.imag == 0].real, -np.abs(up) / 2, -np.abs(up) * 2])
        p = p.astype(complex)
    return p


def _lstsq(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least squares by Householder QR (``M = QR``, ``x = R^-1 Q^T b``).

    Backward stable: the solution's rounding error is about ``eps cond(M)``. The normal
    equations used before (``M^T M``, error ``eps cond(M)^2``) were 100x faster on a
    loaded machine, but ``cond(M)^2`` reaches 1e11 on these column-scaled systems, so the
    relocated poles differed by 1e-5 (relative) between two BLAS kernels and every fit
    after them followed rounding. QR of these tall, narrow systems (a few hundred rows by
    a few dozen columns) under one BLAS thread costs well under a millisecond.
    """
    q, r = scipy.linalg.qr(M, mode="economic", check_finite=False)
    return scipy.linalg.solve_triangular(r, q.T @ b, check_finite=False)


def vf_step(poles: np.ndarray, s: np.ndarray, h: np.ndarray, wt: np.ndarray,
            real_only: bool = False) -> np.ndarray:
    """One vector-fitting pole relocation; returns the new (stable) poles."""
    basis = PoleBasis(poles)
    Phi = basis.matrix(s)
    n = basis.n_states
    A = np.hstack([Phi, -h[:, None] * Phi[:, :n]]) * wt[:, None]
    y = h * wt
    cs = np.sqrt(np.sum(np.abs(A) ** 2, axis=0))
    cs[cs == 0] = 1.0
    M = np.vstack([(A / cs).real, (A / cs).imag])
    x = _lstsq(M, np.concatenate([y.real, y.imag])) / cs
    c = x[basis.ncol:]
    Ar, Br, Cr = _real_realisation(basis, c)
    z = np.linalg.eigvals(Ar - np.outer(Br, Cr))
    z = np.where(np.abs(z.imag) <= 1e-10 * np.abs(z), z.real, z)
    return _stabilise(np.asarray(z, dtype=complex), real_only)


def _max_error(poles, s, h, wt):
    """Weighted error of the relative-L2 residue fit with these poles."""
    A = PoleBasis(poles).matrix(s) * wt[:, None]
    y = h * wt
    cs = np.sqrt(np.sum(np.abs(A) ** 2, axis=0))
    cs[cs == 0] = 1.0
    M = np.vstack([(A / cs).real, (A / cs).imag])
    x = _lstsq(M, np.concatenate([y.real, y.imag])) / cs
    return np.abs(_times(A, x) - y), x


def relocate_poles(poles: np.ndarray, s: np.ndarray, h: np.ndarray, wt: np.ndarray, *,
                   vf_iterations: int = 10, lawson_iterations: int = 40,
                   real_only: bool = False,
                   patience: int | None = None) -> tuple[np.ndarray, dict]:
    """Vector fitting then Lawson-reweighted vector fitting; best poles by max error.

    Parameters
    ----------
    poles : initial poles (conjugate-closed, stable).
    s, h, wt : evaluation points ``1j*omega``, target ``H(s)``, row weights.
    vf_iterations : plain (relative-L2) VF steps (10: VF converges in a few).
    lawson_iterations : reweighted steps (40: the max error stops improving
        after 20-30 on the targets of the test suite).
    real_only : split complex pairs into real poles (for sign-constrained fits).
    patience : stop the Lawson phase once this many of its steps in a row have not
        lowered the best max error by more than a relative ``PATIENCE_GAIN`` (counted
        from the end of the plain VF steps); None (default): all
        ``lawson_iterations`` steps. The best poles seen are returned either way.

    Returns
    -------
    poles, info
        The stable poles with the smallest max weighted error found, and a
        record (``history`` of max errors, ``best_iteration``).
    """
    with single_thread_blas():  # small products: threads only wait (fracapprox._shared.blas)
        return _relocate(np.asarray(poles, dtype=complex), s, h, wt, vf_iterations,
                         lawson_iterations, real_only, patience)


def _relocate(p, s, h, wt, vf_iterations, lawson_iterations, real_only, patience=None):
    e, _ = _max_error(p, s, h, wt)
    best = (float(np.max(e)), p, 0)
    hist = [best[0]]
    lw = np.ones_like(wt)
    gained = (best[0], vf_iterations)  # the last best that gained PATIENCE_GAIN, and when
    stopped = None
    for it in range(1, vf_iterations + lawson_iterations + 1):
        if patience is not None and it > vf_iterations and it - gained[1] > patience:
            stopped = it - 1
            break
        try:
            p_new = vf_step(p, s, h, wt * lw, real_only)
        except np.linalg.LinAlgError:  # pragma: no cover - degenerate least squares
            break
        if not np.all(np.isfinite(p_new)):
            break
        p = p_new
        e, _ = _max_error(p, s, h, wt)
        emax = float(np.max(e))
        hist.append(emax)
        if emax < best[0]:
            best = (emax, p, it)
        if emax < (1.0 - PATIENCE_GAIN) * gained[0]:
            gained = (emax, max(it, vf_iterations))
        if it > vf_iterations:
            lw = lw * (e / np.max(e)) + 1e-12
            lw = lw / np.max(lw)
    return best[1], {"history": hist, "best_iteration": best[2],
                     "vf_iterations": vf_iterations, "lawson_iterations": lawson_iterations,
                     "stopped_after": stopped}
