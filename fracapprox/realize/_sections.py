"""Second-order sections of a discrete model: :func:`to_sos`.

A discrete ``StateSpace`` becomes scipy second-order sections
(``scipy.signal.zpk2sos`` order, zeros from python-control / SLICOT, poles
from ``eig(A)``, one first-order section per real pole, gain matched at one
point of the unit circle) - the form that stays usable in single precision.
The sections are checked against the state space on the unit circle
(``SOS_RTOL``) and an ``AccuracyWarning`` says when they deviate.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import scipy.signal

from ..approx._improper_factors import check_finite_ss
from ..exceptions import AccuracyWarning, FracApproxError

__all__ = ["to_sos", "SOS_RTOL"]


def _discrete_ss(sys_d) -> control.StateSpace:
    if isinstance(sys_d, control.TransferFunction):
        sys_d = control.ss(sys_d)
    if not isinstance(sys_d, control.StateSpace):
        raise TypeError(
            f"sys_d: expected a discrete control.StateSpace (see fracapprox.discretize), "
            f"got {type(sys_d).__name__}"
        )
    if sys_d.ninputs != 1 or sys_d.noutputs != 1:
        raise ValueError(
            f"sys_d must be SISO (one input, one output), got {sys_d.ninputs} inputs and "
            f"{sys_d.noutputs} outputs; export each channel separately"
        )
    if sys_d.dt in (0, None) or sys_d.dt is True:
        raise ValueError(
            "sys_d must be discrete-time with a numeric dt; discretise first with "
            "fracapprox.discretize(sys, dt)"
        )
    return sys_d


def _split(roots: np.ndarray):
    roots = np.asarray(roots, dtype=complex)
    tol = 1e-10 * np.maximum(1.0, np.abs(roots))
    real = list(roots[np.abs(roots.imag) <= tol].real)
    upper = list(roots[roots.imag > tol])
    return real, upper


def _take_nearest(pool: list, target) -> complex | None:
    if not pool:
        return None
    j = int(np.argmin([abs(x - target) for x in pool]))
    return pool.pop(j)


def _sections_from_zpk(z, p, k) -> np.ndarray:
    """Sections with first-order factors for real poles, second-order for conjugate pairs.

    Real poles are not combined in pairs (unlike ``scipy.signal.zpk2sos``): with a
    small ``dt`` the poles crowd near ``z = 1`` and the pair polynomial
    ``1 - (p1 + p2) z^-1 + p1 p2 z^-2`` loses ``eps / |p1 - p2|`` of relative
    accuracy in its roots (measured: 0.5 % at low frequency for a 14-pole
    canceller at ``dt = 1e-4``), while a first-order factor ``1 - p z^-1`` keeps
    ``1 - p`` to ``eps / (1 - p)``. Each pole takes the nearest remaining zero.
    """
    rp, cp = _split(p)
    rz, cz = _split(z)
    # poles closest to the unit circle first (scipy's convention)
    cp.sort(key=lambda x: -abs(x))
    rp.sort(key=lambda x: -abs(x))
    rows = []
    for pk in cp:
        den = [1.0, -2 * pk.real, abs(pk) ** 2]
        zk = _take_nearest(cz, pk)
        if zk is not None:
            num = [1.0, -2 * zk.real, abs(zk) ** 2]
        else:
            z1 = _take_nearest(rz, pk.real)
            z2 = _take_nearest(rz, pk.real)
            num = np.real(np.poly([x for x in (z1, z2) if x is not None])).tolist()
            # fewer zeros than poles: (z - z1) / (z^2 + ...) = (z^-1 - z1 z^-2) / (1 + ...)
            num = [0.0] * (3 - len(num)) + num
        rows.append(list(num) + den)
    while rp:
        pk = rp.pop(0)
        zk = _take_nearest(rz, pk)
        if zk is None and cz and rp:
            zc = cz.pop(0)
            p2 = rp.pop(0)
            rows.append([1.0, -2 * zc.real, abs(zc) ** 2, 1.0, -(pk + p2), pk * p2])
            continue
        # (z - zk) / (z - pk) = (1 - zk z^-1) / (1 - pk z^-1); 1 / (z - pk) = z^-1 / (1 - pk z^-1)
        num = [1.0, -zk, 0.0] if zk is not None else [0.0, 1.0, 0.0]
        rows.append(num + [1.0, -pk, 0.0])
    if rz or cz:
        raise FracApproxError(
            f"sys_d has more zeros ({len(z)}) than poles ({len(p)}): not causal"
        )
    if not rows:
        rows.append([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    sos = np.array(rows, dtype=float)
    sos[0, :3] *= k
    return sos


def to_sos(sys_d) -> np.ndarray:
    """Second-order sections of a discrete SISO model.

    Parameters
    ----------
    sys_d : control.StateSpace
        Discrete-time model (``dt > 0``).

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        Rows ``[b0, b1, b2, 1, a1, a2]`` as in ``scipy.signal.sosfilt``:
        one section per conjugate pole pair and one first-order section
        (``b2 = a2 = 0``) per real pole (see :func:`_sections_from_zpk` for
        why real poles are not paired), gain in the first section.

    Notes
    -----
    Poles are ``eig(A)``, zeros the invariant zeros (python-control
    ``zeros``, SLICOT AB08ND), the gain is matched to the state-space
    response at a point of the unit circle away from poles and zeros.

    Warns
    -----
    AccuracyWarning
        If the SOS response deviates from ``sys_d`` by more than ``SOS_RTOL``
        (relative, 40 log-spaced points of the unit circle, checked on every call).
    """
    sys_d = _discrete_ss(sys_d)
    check_finite_ss(sys_d, "sys_d")
    A = np.asarray(sys_d.A, dtype=float)
    p = np.linalg.eigvals(A) if A.size else np.zeros(0, dtype=complex)
    z = np.asarray(control.zeros(sys_d), dtype=complex) if A.size else np.zeros(0, dtype=complex)
    z = z[np.isfinite(z)]
    best = None
    for theta in np.linspace(0.3, 2.8, 11):
        z0 = np.exp(1j * theta)
        dist = min(np.min(np.abs(z0 - p)) if p.size else 1, np.min(np.abs(z0 - z)) if z.size else 1)
        if best is None or dist > best[0]:
            best = (dist, z0)
    z0 = best[1]
    h0 = complex(np.asarray(sys_d(z0)).ravel()[0])
    # H(z) = k prod(z - z_i) / prod(z - p_i); in z^-1 sections the extra z^(n_p - n_z) is a delay
    ratio = np.exp(np.sum(np.log(z0 - z)) - np.sum(np.log(z0 - p)))
    k = (h0 / ratio).real
    sos = _sections_from_zpk(z, p, k)
    _check_sos(sos, sys_d)
    return sos


#: :func:`to_sos` warns when its sections deviate from the state space by more than this
#: (pointwise relative error on the unit circle; measured 2e-12 .. 7e-9 for canceller fits of
#: order 6 .. 20 at dt = 1e-2 .. 1e-5).
SOS_RTOL = 1e-6


def _check_sos(sos: np.ndarray, sys_d) -> float:
    """Max relative deviation of the SOS response from ``sys_d`` on 40 points of the unit circle."""
    theta = np.geomspace(1e-6, 3.1, 40)
    _, h = scipy.signal.sosfreqz(sos, worN=theta)
    ref = np.asarray(sys_d(np.exp(1j * theta))).ravel()
    floor = 1e-12 * max(float(np.max(np.abs(ref))), 1e-300)
    err = float(np.max(np.abs(h - ref) / np.maximum(np.abs(ref), floor)))
    if not err <= SOS_RTOL:
        warnings.warn(
            f"to_sos: the second-order sections deviate from the state space by {err:.2e} "
            f"(relative, on the unit circle); the zeros/poles of sys_d are ill-conditioned "
            f"(check its minimality, e.g. fracapprox.reduce before discretising)",
            AccuracyWarning,
            stacklevel=3,
        )
    return err

