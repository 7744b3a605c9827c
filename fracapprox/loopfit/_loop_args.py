"""Arguments of the loop-weighted fit (:func:`._loop_fit.loop_weighted_fit`), checked.

Every bad argument raises a ``TypeError``/``ValueError`` that names it and says what to
give instead.
"""

from __future__ import annotations

import numpy as np

from .._shared.checks import check_order
from ..exact._fractf import FracTF, frac

__all__ = ["OUTPUTS", "LOOP_NORMS", "POLISH", "check_loop", "check_fit_args"]

OUTPUTS = ("y", "u")
LOOP_NORMS = ("auto", "l1", "minimax")
#: ``polish=``: "auto" polishes in time when the loop can be simulated (integer-order G, C2).
POLISH = ("auto", True, False)


def _check_outputs(outputs) -> tuple[str, ...]:
    if isinstance(outputs, str):
        outputs = (outputs,)
    try:
        out = tuple(outputs)
    except TypeError:
        raise TypeError(f"outputs must be a tuple drawn from {OUTPUTS}, got {outputs!r}") from None
    if not out or any(o not in OUTPUTS for o in out) or len(set(out)) != len(out):
        raise ValueError(f"outputs must be a non-empty tuple drawn from {OUTPUTS} "
                         f"(e.g. ('y',) for the output alone), got {outputs!r}")
    return out


def check_loop(loop) -> tuple[FracTF, FracTF]:
    """``loop=(G, C2)``: plant and controller as FracTF, or a clear error."""
    try:
        G, C2 = loop
    except (TypeError, ValueError):
        raise TypeError(f"loop must be a pair (G, C2) of plant and controller, got "
                        f"{loop!r}") from None
    try:
        return frac(G), frac(C2)
    except TypeError as exc:
        raise TypeError(f"loop: G and C2 must be FracTF or control.TransferFunction "
                        f"({exc})") from None


def check_fit_args(C1, order, loop, outputs, norm, iterations, u_t_min, horizon, target,
                   polish):
    """Checked arguments of :func:`._loop_fit.loop_weighted_fit` (see its docstring)."""
    outputs = _check_outputs(outputs)
    if norm not in LOOP_NORMS:
        raise ValueError(f"norm must be one of {LOOP_NORMS}, got {norm!r}")
    n = check_order(order)
    iterations = check_order(iterations, "iterations")
    if not isinstance(C1, FracTF):
        raise TypeError("loop-weighted fits need the exact canceller C1 as a FracTF "
                        f"(its asymptote fixes the relative degree), got {type(C1).__name__}")
    G, C2 = check_loop(loop)
    u_t_min = None if u_t_min is None else float(u_t_min)
    if horizon is not None:
        horizon = float(horizon)
        if not (np.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon must be a positive time in seconds, got {horizon!r}")
    if u_t_min is not None and not (np.isfinite(u_t_min) and u_t_min > 0):
        raise ValueError(f"u_t_min must be a positive time in seconds, got {u_t_min!r}")
    if target is not None and not (isinstance(target, (int, float)) and np.isfinite(target)
                                   and target > 0):
        raise ValueError(f"target (loop_target) must be a positive error bound, got "
                         f"{target!r}")
    if not (polish is True or polish is False or polish == "auto"):
        raise ValueError(f"polish (loop_polish) must be 'auto', True or False, got {polish!r}")
    if C1.delay:
        raise ValueError(f"C1: has the dead time exp(-{C1.delay!r} s); the canceller is "
                         f"approximated by a rational model, so keep the delay in G or C2")
    if G.delay or C2.delay:
        if "u" in outputs and C2.delay:
            raise ValueError(
                f"outputs: with the dead time exp(-{C2.delay!r} s) in the controller C2 the "
                f"control effort's error has no certified bound (only y's), so a fit cannot "
                f"minimise it; pass outputs=('y',) or put the delay in G")
        if polish is True:
            raise ValueError("polish=True: with a dead time the loop cannot be simulated in "
                             "python-control (no delay there); pass polish=False or 'auto' "
                             "(the frequency-domain fit, certified by the delay-exact bound)")
    if polish is True and not (G.is_integer_order and C2.is_integer_order):
        raise ValueError("polish=True simulates the approximated loop in python-control, "
                         "which needs an integer-order plant G and controller C2; pass "
                         "polish=False (or 'auto') for a fractional G or C2")
    return outputs, n, iterations, G, C2, u_t_min, horizon, target, polish
