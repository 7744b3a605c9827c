"""Robustness of a designed loop: exact stability and step metrics under plant errors.

The paper assumes the zeros ``z_i`` are known exactly. Two kinds of error are
examined, each on the **exact** fractional loop (stability first by
:func:`fracapprox.stability`; an unstable loop is reported, not simulated):

* **mis-known zeros** (``zero_errors``): the canceller is built with
  ``z_hat_i = z_i (1 + delta_i)`` while the plant keeps its true zeros, i.e.
  the loop is ``closed_loop(G, C2 * canceller(z_hat, v))``. Then
  ``C1 G`` keeps a full (not partial) NMP factor ``1 - s/z`` divided by
  ``Q_{z_hat, v}``, so partial cancellation is only approximate;
* **plant errors** (``G_perturbations``): the design's controller
  ``C2 * C1`` (nominal zeros) on a perturbed plant, e.g. from
  :func:`perturb_mode` (flexible-mode frequency and damping of Example 1).

Metrics are those of :mod:`fracapprox.tuning._objectives` on the design's horizon.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..exact._cancellation import canceller, integer_coefficients, polynomial_roots
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError
from ..responses._loop import closed_loop
from ._executor import sweep
from ._objectives import refine_extrema, step_metrics, time_grid

__all__ = ["RobustnessCase", "robustness", "perturb_mode"]


@dataclass(frozen=True)
class RobustnessCase:
    """One perturbed loop.

    Attributes
    ----------
    label : str
        E.g. ``"z -5%"`` or the key given in ``G_perturbations``.
    kind : {"zero", "plant"}
    delta : tuple of float
        Relative zero errors (``kind == "zero"``), else ``()``.
    stable : bool
        Exact stability of the perturbed loop.
    stability_margin : float
        Matignon margin (> 1 stable); with a dead time (no Matignon test) the largest
        real part of the characteristic roots, negated (> 0 stable, 1/s).
    metrics : dict or None
        Step metrics (``None`` when unstable).
    """

    label: str
    kind: str
    delta: tuple[float, ...]
    stable: bool
    stability_margin: float
    metrics: dict | None


def _case(job) -> RobustnessCase:
    label, kind, delta, G, C, horizon = job
    try:
        cl = closed_loop(G, C)
    except ImproperSystemError:  # a dead time and an improper C G0: advanced type, unstable
        return RobustnessCase(label, kind, delta, False, -math.inf, None)
    st = cl.stability
    margin = float(st.margin) if cl.delay_loop is None else _decay(st)
    if not st.stable:
        return RobustnessCase(label, kind, delta, False, margin, None)
    from ._evaluator import _delay_breaks

    breaks = _delay_breaks(cl.delay, horizon)
    t, uniform = time_grid(horizon, integer_order=cl.is_integer_order, breaks=breaks)
    r = cl.step(t)
    _, ry, ru = r  # the 1-D output and control effort
    m = step_metrics(r.t, ry, ru, uniform, r.impulse_u, breaks=breaks)
    if not cl.is_integer_order:
        refine_extrema(cl.step, r.t, ry, ru, m)
    return RobustnessCase(label, kind, delta, True, margin, m)


def _decay(st) -> float:
    """``-max Re p`` over the rightmost characteristic roots of a delayed loop (1/s)."""
    if st.kind == "neutral" and not st.stable and st.unstable_count < 0:
        return -math.inf
    poles = np.asarray(st.poles)
    return float(-np.max(poles.real)) if poles.size else math.inf


def robustness(design, G_perturbations: Mapping | None = None, *,
               zero_errors: Sequence = (), horizon: float | None = None, executor=None,
               progress=False) -> tuple[RobustnessCase, ...]:
    """Exact stability and step metrics of a design under zero and plant errors.

    Parameters
    ----------
    design : fracapprox.Design
        From :func:`fracapprox.design` or :func:`fracapprox.evaluate_design`.
    G_perturbations : dict, optional
        ``{label: G_perturbed}``: plants controlled by the design's nominal
        ``C2 * C1``.
    zero_errors : sequence
        Relative errors ``delta``: a float (the same for every zero) or a tuple
        (one per zero); the canceller uses ``z_i (1 + delta_i)``.
    horizon : float, optional
        Time window of the metrics (default: the design's).
    executor : concurrent.futures.Executor, optional
        Evaluate the cases in parallel (:func:`fracapprox.sweep`; a Dask
        client's ``get_executor()`` works the same way).
    progress : bool or callable
        Progress over the cases (:mod:`fracapprox._shared.progress`:
        ``True`` a bar on a terminal, plain lines in a log; a callable gets
        ``{"desc", "done", "total"}``).

    Returns
    -------
    tuple of RobustnessCase
        Zero cases first (in the order of ``zero_errors``), then plant cases.
    """
    from ._candidates import Design

    if not isinstance(design, Design):
        raise TypeError(f"design must be a fracapprox.Design (from fa.design or "
                        f"fa.evaluate_design), got {type(design).__name__}")
    if G_perturbations is not None and not isinstance(G_perturbations, Mapping):
        raise TypeError(f"G_perturbations must be a dict {{label: perturbed plant}}, got "
                        f"{type(G_perturbations).__name__}")
    if isinstance(zero_errors, (str, bytes)) or not isinstance(zero_errors,
                                                               (Sequence, np.ndarray)):
        raise TypeError(f"zero_errors must be a sequence of relative errors, e.g. (-0.1, 0.1), "
                        f"got {zero_errors!r}")
    if horizon is None:
        hz = design.horizon
    else:
        if isinstance(horizon, (bool, np.bool_)) or not isinstance(horizon, numbers.Real):
            raise TypeError(f"horizon must be a real number (s), got {horizon!r}")
        hz = float(horizon)
        time_grid(hz)  # raises the documented "horizon must be a finite time > ..." message
    jobs = []
    m = len(design.zeros)

    def real(x):
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
            raise TypeError(f"zero_errors: relative errors must be real numbers, got {x!r}")
        return float(x)

    for d in zero_errors:
        if isinstance(d, (Sequence, np.ndarray)) and not isinstance(d, str):
            delta = tuple(real(x) for x in d)
            if len(delta) != m:
                raise ValueError(f"zero_errors: a tuple needs one error per zero ({m}), got "
                                 f"{len(delta)}")
        else:
            delta = (real(d),) * m
        if not all(math.isfinite(x) and x > -1 for x in delta):
            raise ValueError(f"zero_errors: relative errors must be finite and > -1, got {d!r}")
        zhat = [z * (1 + x) for z, x in zip(design.zeros, delta)]
        C = design.C2 * canceller(zhat, design.v)
        if all(x == 0 for x in delta):
            label = "nominal"
        elif len(set(delta)) == 1:
            label = f"z {100 * delta[0]:+g}%"
        else:
            label = "z " + ", ".join(f"{100 * x:+g}%" for x in delta)
        jobs.append((label, "zero", delta, design.G, C, hz))
    for label, G in (G_perturbations or {}).items():
        jobs.append((str(label), "plant", (), frac(G), design.C, hz))
    if not jobs:
        raise ValueError("robustness: give G_perturbations and/or zero_errors, e.g. "
                         "zero_errors=(-0.1, -0.05, 0.05, 0.1)")
    return tuple(sweep(_case, jobs, executor=executor, progress=progress, desc="robustness"))


def perturb_mode(G, *, wn_scale: float = 1.0, zeta_scale: float = 1.0) -> FracTF:
    """``G`` with its least damped complex pole pair moved (flexible-mode errors).

    The pair ``s**2 + 2 zeta wn s + wn**2`` of the denominator is replaced by
    the one with ``wn * wn_scale`` and ``zeta * zeta_scale``; the numerator is
    scaled by ``wn_scale**2`` so that the low-frequency behaviour (the factor's
    value ``wn**2`` at ``s = 0``) is unchanged.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant with at least one complex pole pair; its dead time, if
        any, is kept.
    wn_scale, zeta_scale : float
        Positive factors (e.g. 0.8 and 1.2 for +-20 %).
    """
    H = frac(G)
    for name, x in (("wn_scale", wn_scale), ("zeta_scale", zeta_scale)):
        if isinstance(x, (bool, np.bool_)) or not (
                isinstance(x, numbers.Real) and math.isfinite(x) and x > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {x!r}")
    den = integer_coefficients(H.den, "G.den")
    num = integer_coefficients(H.num, "G.num")
    r = polynomial_roots(den)
    cplx = r[r.imag > 1e-9 * np.abs(r)]
    if cplx.size == 0:
        raise ValueError("G: the plant has no complex pole pair to perturb")
    zeta = -cplx.real / np.abs(cplx)
    p = cplx[int(np.argmin(zeta))]
    wn, z = abs(p), -p.real / abs(p)
    wn2, z2 = wn * wn_scale, z * zeta_scale
    if not z2 < 1:
        raise ValueError(f"zeta_scale: the new damping {z2:.3g} must stay below 1")
    others = [x for x in r if abs(x - p) > 1e-9 * abs(p) and abs(x - np.conj(p)) > 1e-9 * abs(p)]
    newpair = np.array([1.0, 2 * z2 * wn2, wn2 ** 2])
    new_den = np.real(np.polymul(np.poly(others) if others else [1.0], newpair)) * den[0]
    return FracTF(list(num * wn_scale ** 2), list(new_den), delay=H.delay)
