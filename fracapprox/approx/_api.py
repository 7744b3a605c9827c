"""``approximate``: integer-order models of a fractional transfer function, with their error."""

from __future__ import annotations

import functools
import numbers
import time
from collections.abc import Callable

import numpy as np

from .._shared.checks import check_band, check_order
from ..exact._fractf import FracTF
from ._convex import fit_residues
from ._fit_checks import check_fit
from ._grid import ERROR_POINTS, default_band, evaluate_target, fit_grid, log_grid
from ._relocate import initial_poles, relocate_poles
from ._result import Approximation, approximation_error
from ._termwise import termwise_oustaloup

__all__ = ["approximate", "METHODS", "DEFAULT_WIDEN", "MAX_FIT_ORDER", "MAX_OUSTALOUP_N"]

METHODS = ("optimal", "minimax", "lsq", "oustaloup", "refined-oustaloup")
#: Initial / fixed real poles span the band widened by this factor on each side
#: (the notes found 3-10 good; wider (>= 30) produced right-half-plane zeros).
DEFAULT_WIDEN = 3.0
#: Largest ``order`` of the fits, checked before any work (the basis is grid points x order
#: complex values, relocation costs O(order^3) per iteration; beyond ~60 poles a fit over
#: even 100 decades gains nothing, and order=1000 ran > 90 s, order=1e5 asked for 298 GiB).
MAX_FIT_ORDER = 200
#: Largest ``N`` of the term-wise Oustaloup methods (2N + 1 poles per fractional term).
MAX_OUSTALOUP_N = 100


def _check_size(order, termwise: bool) -> None:
    """``order`` within its documented limit (a ValueError naming it), before any work."""
    limit, name = (MAX_OUSTALOUP_N, "MAX_OUSTALOUP_N") if termwise else \
        (MAX_FIT_ORDER, "MAX_FIT_ORDER")
    if order is not None and check_order(order) > limit:
        raise ValueError(f"order: at most {limit} for this method ({name} in "
                         f"fracapprox.approx._api), got {order!r}; a lower order or a "
                         f"narrower band fits as well")


def _refit_without_direct(poles, s, h, wt, fit_kw: dict, band, method: str, info: dict):
    """The same fit with the direct term fixed to 0 (the minimum-phase fallback of
    :func:`~fracapprox.approx._fit_checks.check_fit`)."""
    fit = fit_residues(poles, s, h, wt, **dict(fit_kw, hf_bound=0.0))
    # |d| <= 0 holds to the solver's tolerance only (d ~ -1e-16 puts a zero at +1e14): d = 0
    return Approximation.from_pole_residue(fit.poles, fit.residues, 0.0, band=band,
                                           method=method, info=dict(info, **fit.info),
                                           warn=False)


def _weights(weight, omega: np.ndarray) -> np.ndarray:
    if weight is None:
        return np.ones_like(omega)
    w = np.asarray(weight(omega) if callable(weight) else weight, dtype=float)
    if w.shape != omega.shape:
        raise ValueError(f"weight: expected {omega.size} values (one per grid frequency), "
                         f"got shape {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
        raise ValueError("weight: values must be finite, non-negative and not all zero")
    return w / np.max(w)


def _real_option(value, name: str, minimum: float) -> float:
    """A finite real number ``>= minimum`` (named in the error message)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    v = float(value) if ok else float("nan")
    if not (np.isfinite(v) and v >= minimum):
        raise ValueError(f"{name} must be a finite real number >= {minimum:g}, got {value!r}")
    return v


def _as_target(H):
    """A SISO python-control ``TransferFunction`` becomes a FracTF (default band, term-wise
    methods); any other python-control system is rejected unless SISO (used as a callable)."""
    try:
        import control
    except ImportError:  # pragma: no cover - control is a dependency
        return H
    if isinstance(H, control.TransferFunction):
        return FracTF.from_control(H)
    if isinstance(H, control.InputOutputSystem) and (H.ninputs != 1 or H.noutputs != 1):
        raise ValueError(f"H: only SISO systems can be approximated, got "
                         f"{H.noutputs}x{H.ninputs}; approximate one channel at a time")
    return H


def _dc_value(H, dc_gain) -> float | None:
    if dc_gain is None or (isinstance(dc_gain, (bool, np.bool_)) and not dc_gain):
        return None
    if isinstance(dc_gain, (bool, np.bool_)):
        with np.errstate(all="ignore"):
            h0 = complex(np.asarray(H(np.array([0j])))[0])
        if not np.isfinite(h0) or abs(h0.imag) > 1e-12 * max(abs(h0), 1.0):
            raise ValueError(f"dc_gain=True: H(0) = {h0} is not finite and real; pass "
                             f"dc_gain=<value> or leave it False")
        return h0.real
    v = float(dc_gain) if isinstance(dc_gain, numbers.Real) else float("nan")
    if not np.isfinite(v):
        raise ValueError(f"dc_gain must be True, False or a finite number, got {dc_gain!r}")
    return v


def approximate(H: FracTF | Callable, method: str = "optimal", order: int | None = None,
                band: tuple[float, float] | None = None, *, omega=None, weight=None,
                widen: float = DEFAULT_WIDEN, design_band: tuple[float, float] | None = None,
                dc_gain: bool | float = False, minimum_phase: bool = False,
                hf_bound: float | None = None, vf_iterations: int = 10,
                lawson_iterations: int = 40) -> Approximation:
    """Integer-order approximation of ``H`` over a frequency band, with its error.

    The band fits and the term-wise Oustaloup models. Loop-weighted fits of a canceller
    (the closed loop's step errors minimised, not the band error) are
    :func:`fracapprox.fit_in_loop`; ``fracapprox.approximate(..., loop=(G, C2))`` still
    reaches them for one release (deprecated).

    Parameters
    ----------
    H : FracTF or callable
        Target; a callable must accept an array of complex ``s`` (``H(1j*w)``).
    method : {"optimal", "minimax", "lsq", "oustaloup", "refined-oustaloup"}
        ``"lsq"``: ``order`` real poles fixed at ``-geomspace(wb/widen, wh*widen)``,
        residues and direct term by weighted linear least squares on the relative
        error. ``"minimax"``: the same poles, minimising the maximum relative error
        (SOCP, cvxpy + Clarabel). ``"optimal"`` (default): vector-fitting pole
        relocation (complex pairs allowed, every iterate stable) with Lawson
        reweighting (:mod:`fracapprox.approx._relocate`), then the minimax step.
        ``"oustaloup"`` / ``"refined-oustaloup"``: the peers' term-wise
        replacement of every ``s^a`` of a FracTF (:mod:`~fracapprox.approx._termwise`).
    order : int, optional
        Number of poles (states) for the fits (default 11); for the Oustaloup
        methods the literature's ``N`` (``2N + 1`` poles per fractional term,
        default 5). The result's ``.order`` is always the number of states.
    band : (wb, wh), optional
        Band in rad/s on which the fit is made and judged. Default for a FracTF:
        its break frequencies widened by two decades each side
        (:func:`~fracapprox.approx._grid.default_band`); required for a callable.
    omega : array_like, optional
        Fitting grid (must cover ``band``); default 150 log-spaced points per
        decade (at least 400).
    weight : callable or array, optional
        Extra non-negative weight on the relative error, ``weight(omega)`` or one
        value per grid point (e.g. emphasise loop crossover and resonances).
    widen : float
        Spread of the fixed / initial poles beyond the band (default 3).
    design_band : (wb, wh), optional
        Oustaloup methods only: the filters' design band (default ``band``).
    dc_gain : bool or float
        ``True``: impose ``A(0) = H(0)`` (must be finite); a number imposes that value.
    minimum_phase : bool
        Real poles only and residue-sign constraints that make the fit
        minimum-phase with a stable inverse (zeros interlace the poles).
        Residues negative if ``|H|`` is larger at ``wh`` than at ``wb``, else positive.
        Such models have a monotone magnitude and a phase within ``[0, 90]`` deg
        (rising) or ``[-90, 0]`` deg (falling), up to an overall sign: targets like
        ``s^alpha`` (``|alpha| < 1``) and Example 1's canceller fit as well as without
        the option; targets outside that class (a FOPID, ``1/(1 + s^1.3)``, Example 2's
        three-zero canceller) fit badly (tens of degrees) -- check ``.error``.
    hf_bound : float, optional
        Impose ``|A(inf)| = |direct| <= hf_bound``.
    vf_iterations, lawson_iterations : int
        Relocation iterations of ``"optimal"`` (see
        :func:`~fracapprox.approx._relocate.relocate_poles`).
    Returns
    -------
    Approximation
        With ``.error`` measured against ``H`` on 1201 log-spaced points of
        ``band`` and ``.info`` (grid size, solver, iterations, fit time). Fits are
        stable by construction; if a result is not (term-wise models can be), an
        :class:`~fracapprox.UnstableFitWarning` is issued and ``is_stable`` is False.
        A FracTF target that is minimum phase gets a minimum-phase fit where a re-fit
        with direct term 0 achieves it (:mod:`~fracapprox.approx._fit_checks`).

    Warns
    -----
    NonMinimumPhaseFitWarning
        Minimum-phase target, fit with a right-half-plane zero (named in the message).
    AccuracyWarning
        ``.error.max_rel`` above ``fit_checks.ACCURACY_WARN_REL`` (= 1) or ``.error.max_db``
        above ``fit_checks.ACCURACY_WARN_DB`` (= 6.02 dB, the model under half the target);
        or a FracTF target with a principal-sheet pole in ``Re s > 0``, which the stable
        fit cannot represent (the pole and the dB error are named).

    Raises
    ------
    ValueError
        Unknown method, ``order < 1`` or above ``MAX_FIT_ORDER`` (fits) /
        ``MAX_OUSTALOUP_N`` (term-wise), bad band or grid, ``H`` not finite and
        non-zero on the band, infeasible constraints.
    TypeError
        ``H`` not callable; Oustaloup methods on a non-FracTF; no band for a callable.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    H = _as_target(H)
    if isinstance(H, FracTF) and H.delay:
        from ..exact._delay import no_delay

        no_delay(H, "H", "approximate (a rational fit of a dead time is a Pade-like model)")
    band = default_band(H) if band is None else check_band(band)
    if not callable(H):
        raise TypeError("H must be a FracTF or a callable H(s) of complex s")
    termwise = method in ("oustaloup", "refined-oustaloup")
    _check_size(order, termwise)
    # options that the chosen method would silently ignore are refused
    ignored = ({"design_band": design_band is not None} if not termwise else
               {"omega": omega is not None, "weight": weight is not None,
                "dc_gain": not (dc_gain is None or (isinstance(dc_gain, (bool, np.bool_))
                                                    and not dc_gain)),
                "minimum_phase": bool(minimum_phase), "hf_bound": hf_bound is not None})
    bad_opts = [k for k, used in ignored.items() if used]
    if bad_opts:
        raise ValueError(f"{', '.join(bad_opts)}: not used by method={method!r}; "
                         + ("design_band applies to the term-wise Oustaloup methods only"
                            if not termwise else
                            "the term-wise Oustaloup models have no fitting options; use "
                            "method='optimal' or 'minimax'"))
    t0 = time.perf_counter()
    refit = None
    w_err = log_grid(band, ERROR_POINTS)
    h_err = evaluate_target(H, w_err)
    if method in ("oustaloup", "refined-oustaloup"):
        if not isinstance(H, FracTF):
            raise TypeError(f"method={method!r} replaces the s^a terms of a FracTF; got "
                            f"{type(H).__name__} (use 'optimal' for a callable)")
        N = check_order(5 if order is None else order)
        dband = band if design_band is None else check_band(design_band, "design_band")
        approx = termwise_oustaloup(H, dband, N, refined=(method == "refined-oustaloup"),
                                    warn=False)
        approx = approx.replace(band=band)
    else:
        n = check_order(11 if order is None else order)
        widen = _real_option(widen, "widen", 1.0)
        if hf_bound is not None:
            hf_bound = _real_option(hf_bound, "hf_bound", 0.0)
        if method == "optimal":
            vf_iterations = check_order(vf_iterations, "vf_iterations", minimum=0)
            lawson_iterations = check_order(lawson_iterations, "lawson_iterations", minimum=0)
        w = fit_grid(band, omega, min_points=n + 1)
        h = evaluate_target(H, w)
        wt = _weights(weight, w) / np.abs(h)
        s = 1j * w
        dc = _dc_value(H, dc_gain)
        info = {"grid_points": int(w.size), "widen": float(widen)}
        sign = None
        gsign = 1
        if minimum_phase:
            # |H| rising over the band -> negative residues (as for s^alpha, alpha > 0)
            sign = -1 if abs(h[-1]) > abs(h[0]) else 1
            gsign = 1 if h[0].real >= 0 else -1
        poles = initial_poles(band, n, widen)
        if method == "optimal":
            poles, rinfo = relocate_poles(poles, s, h, wt, vf_iterations=vf_iterations,
                                          lawson_iterations=lawson_iterations,
                                          real_only=minimum_phase)
            info["relocation"] = rinfo
        fit_kw = {"kind": "lsq" if method == "lsq" else "minimax", "dc_gain": dc,
                  "residue_sign": sign, "gain_sign": gsign, "hf_bound": hf_bound}
        fit = fit_residues(poles, s, h, wt, **fit_kw)
        if hf_bound is None and getattr(H, "is_strictly_proper", False):
            refit = functools.partial(_refit_without_direct, fit.poles, s, h, wt, fit_kw, band,
                                      method, dict(info, weighted_objective=fit.objective))
        info.update(fit.info)
        info["weighted_objective"] = fit.objective
        approx = Approximation.from_pole_residue(fit.poles, fit.residues, fit.direct,
                                                 band=band, method=method, info=info,
                                                 warn=False)
    approx = approx.replace(error=approximation_error(approx(1j * w_err), h_err, w_err),
                            info={**approx.info, "fit_time_s": time.perf_counter() - t0})
    if not approx.is_stable:
        import warnings

        from ..exceptions import UnstableFitWarning

        bad = approx.poles[approx.poles.real >= 0]
        warnings.warn(f"{method} approximation of order {approx.order} is not stable: "
                      f"{bad.size} pole(s) with Re >= 0 (e.g. {bad[0]:.4g})",
                      UnstableFitWarning, stacklevel=2)
    return check_fit(approx, H, h_err, w_err, refit)
