"""The exact DC gain of a system, for step responses and their characteristics."""

from __future__ import annotations

from ..exact._fractf import FracTF

__all__ = ["dc_gain"]


def dc_gain(T: FracTF) -> float:
    """``lim_{s -> 0} T(s)`` from the lowest-order terms (exact; ``inf`` with an integrator)."""
    if T.num.is_zero:
        return 0.0
    nl, dl = T.num.lowest, T.den.lowest
    if nl > dl:
        return 0.0
    if nl < dl:
        return float("inf")
    return float(T.num.as_dict()[nl] / T.den.as_dict()[dl])
