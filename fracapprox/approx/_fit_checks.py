"""What :func:`~fracapprox.approximate` checks on a finished fit: phase and accuracy.

* **Minimum phase.** A fit of a minimum-phase target (a :class:`~fracapprox.FracTF`
  whose numerator and denominator have no principal-sheet roots with ``Re >= 0``
  other than ``s = 0``) should be minimum phase too: a right-half-plane zero in a
  canceller fit brings back the undershoot the canceller exists to remove. The
  measured failure (6 of 120 default fits of random minimum-phase targets, e.g.
  ``1/(1 + 0.211 s^1.5)`` at order 5: a zero at ``+2118``) is a direct term whose
  sign opposes the residues' high-frequency tail, which puts a real zero at about
  ``-sum(r)/d``, above the band. When the target is strictly proper and the user set
  no ``hf_bound``, the fit is re-made on the same poles with the direct term fixed
  to 0 (one more convex solve); the re-fit is kept if it is minimum phase (its
  error is reported as usual, and ``info["minimum_phase_refit"]`` records the zeros
  and error of the fit it replaced). The re-fit has one parameter fewer: on 120 random
  targets (``benchmarks/bench_fit_phase.py``) its max dB error was a few times that of
  the fit it replaced (see ``docs/input-validation.md``); passing any ``hf_bound``
  keeps the first fit (and warns). Otherwise a :class:`NonMinimumPhaseFitWarning`
  names the zero. Callable targets are not judged (their zeros are unknown).
* **Accuracy.** An :class:`~fracapprox.AccuracyWarning` is issued when the
  maximum relative error ``max |A/H - 1|`` on the band exceeds
  :data:`ACCURACY_WARN_REL` = 1 (the model is further from the target than the
  target's own size), or when the magnitude error ``max |20 log10 |A/H||`` exceeds
  :data:`ACCURACY_WARN_DB` = 20 log10 2 = 6.02 dB. The relative error alone cannot
  see a model that is too small: ``A = 0`` has ``max |A/H - 1| = 1``, so a fit that
  minimises the relative error stays at or below 1 however hopeless it is
  (``s^1.5`` at order 1: 177 dB below the target at the band's end, relative error
  1 - 1e-9; at order 5, 43 dB with relative error 0.9967 on one BLAS kernel and
  87 dB with 1.00002 on another, warned on one only). The dB rule is the relative
  rule's +6 dB (``|A/H| = 2``) made symmetric (``|A/H| = 1/2``).
* **Unstable target.** The fits are stable (every pole is kept in the left half-plane),
  and a stable rational model cannot follow a target with a principal-sheet pole in
  ``Re s > 0`` (``H(jw)`` is then not the Fourier transform of a causal, bounded
  impulse response): ``1/(s^0.5 - 1)`` at order 5 was 47 to 49 dB off. An
  :class:`~fracapprox.AccuracyWarning` names the pole and says so (before the dB
  figure) when the fit is stable; a pole on the imaginary axis (an integrator) is not
  warned.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from fractions import Fraction

import numpy as np

from ..exact._fractf import FracTF
from ..exceptions import AccuracyWarning, NonMinimumPhaseFitWarning
from ._result import Approximation, approximation_error

__all__ = ["ACCURACY_WARN_REL", "ACCURACY_WARN_DB", "target_is_minimum_phase",
           "target_unstable_poles", "check_fit"]

#: ``approximate`` warns (AccuracyWarning) when ``max |A(jw)/H(jw) - 1|`` on the band
#: exceeds this: an error as large as the target itself (about +6 dB, or -inf dB, or a
#: phase error of 60 deg) leaves nothing of the target's shape.
ACCURACY_WARN_REL = 1.0

#: ... or when ``max |20 log10 |A(jw)/H(jw)||`` exceeds this (dB): the model is more than
#: twice or less than half the target somewhere. ``|A/H| > 2`` already has a relative
#: error above 1; this catches ``|A/H| < 1/2``, which the relative error (at most 1 there)
#: cannot.
ACCURACY_WARN_DB = float(20.0 * np.log10(2.0))


def target_is_minimum_phase(H) -> bool | None:
    """``True`` if the FracTF ``H`` has no zero or pole with ``Re >= 0`` (``s = 0`` allowed).

    Roots are the principal-sheet roots of numerator and denominator
    (:func:`~fracapprox.stability`, Matignon's polynomial); ``None`` for a callable.
    """
    if not isinstance(H, FracTF):
        return None
    from ..exact._matignon import stability

    for part in (H.num, H.den):
        if all(e == Fraction(0) for e in part.exponents):
            continue  # a constant has no roots
        roots = stability(FracTF(1.0, part)).poles
        roots = roots[roots != 0]
        if np.any(roots.real >= 0):
            return False
    return True


def target_unstable_poles(H) -> np.ndarray:
    """Principal-sheet poles of the FracTF ``H`` with ``Re p > 0`` (empty for a callable).

    Parameters
    ----------
    H : FracTF or callable
        The target.

    Returns
    -------
    numpy.ndarray
        The poles (complex), from :func:`~fracapprox.stability` of ``1/den``.
    """
    if not isinstance(H, FracTF) or all(e == Fraction(0) for e in H.den.exponents):
        return np.zeros(0, dtype=complex)
    from ..exact._matignon import stability

    p = np.asarray(stability(FracTF(1.0, H.den)).poles, dtype=complex)
    return p[p.real > 0]


def _rhp_zeros(approx: Approximation) -> np.ndarray:
    z = approx.zeros
    return z[z.real >= 0]


def check_fit(approx: Approximation, H, h_err: np.ndarray, w_err: np.ndarray,
              refit: Callable[[], Approximation] | None = None) -> Approximation:
    """Keep ``approx`` minimum phase if ``H`` is, and warn with the figure when it is not,
    or when its error exceeds :data:`ACCURACY_WARN_REL` or :data:`ACCURACY_WARN_DB`.

    Parameters
    ----------
    approx : Approximation
        The fit, with ``.error`` measured on ``w_err``.
    H : FracTF or callable
        The target.
    h_err, w_err : numpy.ndarray
        The target's response on the error grid, and the grid.
    refit : callable, optional
        Makes the fallback fit (same poles, direct term 0), tried only if ``approx``
        has right-half-plane zeros while ``H`` is minimum phase.

    Returns
    -------
    Approximation
        ``approx``, or the minimum-phase re-fit.
    """
    if approx.order and target_is_minimum_phase(H):
        bad = _rhp_zeros(approx)
        if bad.size and refit is not None:
            other = refit()
            if not _rhp_zeros(other).size and other.is_stable:
                other = other.replace(
                    error=approximation_error(other(1j * w_err), h_err, w_err),
                    info={**other.info, "minimum_phase_refit": {
                        "replaced_zeros": [complex(z) for z in bad],
                        "replaced_max_db": approx.error.max_db,
                        "replaced_max_deg": approx.error.max_deg}})
                approx, bad = other, bad[:0]
        if bad.size:
            z = bad[np.argmin(np.abs(bad))]
            tried = ("the re-fit with direct term 0 was not minimum phase either; "
                     if refit is not None else "")
            warnings.warn(
                f"{approx.method} fit of order {approx.order} of a minimum-phase target has "
                f"{bad.size} right-half-plane zero(s), e.g. {z:.4g} (band {approx.band[0]:.3g}"
                f"..{approx.band[1]:.3g} rad/s): its step response can undershoot. {tried}"
                f"Try another order or band", NonMinimumPhaseFitWarning, stacklevel=3)
    e = approx.error
    unstable = target_unstable_poles(H) if approx.is_stable else np.zeros(0)
    if unstable.size:
        p = unstable[np.argmax(unstable.real)]
        db = f"{e.max_db:.3g} dB" if e is not None else "an unknown error"
        warnings.warn(
            f"the target has {unstable.size} unstable pole(s) (e.g. {p:.4g}, Re > 0 on the "
            f"principal sheet): the stable {approx.method} fit of order {approx.order} cannot "
            f"represent it ({db} off on the band). Fit a stable factor instead (e.g. "
            f"the loop's S or T, or the target times a pole canceller, "
            f"fracapprox.pole_canceller) and keep the unstable pole exact",
            AccuracyWarning, stacklevel=3)
        return approx
    if e is not None and not (e.max_rel <= ACCURACY_WARN_REL and e.max_db <= ACCURACY_WARN_DB):
        warnings.warn(
            f"{approx.method} fit of order {approx.order} is {e.max_db:.3g} dB / "
            f"{e.max_deg:.3g} deg off the target (the dB error at {e.w_db:.3g} rad/s, relative "
            f"error {e.max_rel:.3g} at {e.w_rel:.3g} rad/s; more than {ACCURACY_WARN_DB:.3g} dB "
            f"or {ACCURACY_WARN_REL:g} is warned): raise the order, narrow "
            f"the band, or check the target", AccuracyWarning, stacklevel=3)
    return approx
