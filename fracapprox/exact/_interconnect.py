"""Interconnections of FracTF systems."""

from __future__ import annotations

import numpy as np

from ..exceptions import ZeroDenominatorError
from ._fractf import FracTF, frac

__all__ = ["feedback", "series"]


def feedback(L, H=1, sign: int = -1) -> FracTF:
    """Closed loop ``L / (1 - sign L H)`` (negative feedback by default).

    Parameters
    ----------
    L : FracTF, control.TransferFunction or number
        Forward path.
    H : FracTF, control.TransferFunction or number
        Feedback path (default 1, unity feedback).
    sign : {-1, +1}
        Sign of the feedback at the summing junction, as in
        ``control.feedback``: -1 negative, +1 positive.

    Returns
    -------
    FracTF
        ``N_L D_H / (D_L D_H - sign N_L N_H)``, written without cancelling
        common factors (its denominator is the characteristic pseudo-polynomial
        of the loop).
    """
    if isinstance(sign, (bool, np.bool_)) or sign not in (-1, 1):
        raise ValueError(f"sign must be -1 (negative feedback) or +1 (positive), got {sign!r}")
    Lf, Hf = frac(L), frac(H)
    for name, x in (("L", Lf), ("H", Hf)):
        if x.delay:
            raise ValueError(
                f"{name}: has the dead time exp(-{x.delay!r} s); the closed loop "
                f"L/(1 + L H) of a delayed loop is not a FracTF with a delay (its poles are "
                f"the infinitely many roots of a quasi-polynomial). Use "
                f"fracapprox.closed_loop(G, C), which keeps plant and controller (the delay "
                f"anywhere in the forward path) and computes its step, responses and "
                f"stability exactly; a delay in a feedback path H is not supported")
    num = Lf.num * Hf.den
    den = Lf.den * Hf.den - float(sign) * (Lf.num * Hf.num)
    if den.is_zero:
        raise ZeroDenominatorError(
            f"L, H: the closed loop is undefined, 1 - sign*L*H is identically zero "
            f"(L*H == {int(sign):+d} with sign={int(sign):+d}); change the loop gain or the "
            f"feedback sign"
        )
    return FracTF(num, den)


def series(*systems) -> FracTF:
    """Product of the given systems (left to right)."""
    if not systems:
        raise ValueError("systems: give at least one system")
    out = frac(systems[0])
    for sys in systems[1:]:
        out = out * frac(sys)
    return out
