"""Model reduction: balanced truncation with python-control's ``balred``.

:func:`reduce` truncates a stable model (SLICOT ``AB09AD`` through slycot) and
reports the dropped Hankel singular values with the Enns/Glover bound
``max_w |H(jw) - H_r(jw)| <= 2 sum(dropped)``.

References: Moore (1981); Enns (1984); Glover (1984).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..approx._statespace import ss_from_pole_residue
from ..exceptions import FracApproxError

__all__ = ["hankel_singular_values", "reduce", "ReducedModel"]


def hankel_singular_values(sys) -> np.ndarray:
    """Hankel singular values of a stable continuous-time ``StateSpace`` (descending).

    Computed by python-control's ``hsvd`` (gramians through SLICOT).
    """
    return np.asarray(control.hsvd(sys), dtype=float)


@dataclass(frozen=True)
class ReducedModel:
    """Result of :func:`reduce`.

    Attributes
    ----------
    sys : control.StateSpace
        The reduced model.
    hsv : numpy.ndarray
        All Hankel singular values of the original model (descending).
    dropped : numpy.ndarray
        The Hankel singular values of the removed states.
    error_bound : float
        ``2 * sum(dropped)``: the balanced-truncation bound on
        ``max_w |H(jw) - H_r(jw)|`` (Enns 1984, Glover 1984).
    """

    sys: control.StateSpace
    hsv: np.ndarray
    dropped: np.ndarray
    error_bound: float

    def __iter__(self):
        return iter((self.sys, self.dropped))


def reduce(sys, order: int) -> ReducedModel:
    """Balanced truncation of a stable model to ``order`` states.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or Approximation
        Stable continuous-time SISO model (an ``Approximation`` is realised in
        modal form first).
    order : int
        Number of states to keep, ``1 <= order <= sys.nstates``.

    Returns
    -------
    ReducedModel
        ``.sys`` (python-control ``balred``, method ``"truncate"``, SLICOT
        AB09AD through slycot), ``.hsv`` (all Hankel singular values),
        ``.dropped`` and ``.error_bound = 2 * sum(dropped)``. Unpacks as
        ``rsys, dropped = reduce(sys, n)``.

    Raises
    ------
    ValueError
        ``order`` out of range, or an unstable ``sys``.
    """
    if isinstance(sys, control.TransferFunction):
        sys = control.tf2ss(sys)
    elif all(hasattr(sys, a) for a in ("poles", "residues", "direct")):  # an Approximation
        sys = ss_from_pole_residue(sys.poles, sys.residues, sys.direct, form="modal")
    if not isinstance(sys, control.StateSpace):
        raise TypeError(
            f"sys: expected a control.StateSpace or an Approximation, got {type(sys).__name__}"
        )
    if sys.dt not in (0, None):
        raise ValueError("sys: reduce() handles continuous-time models; reduce before discretising")
    if not all(np.all(np.isfinite(np.asarray(m, dtype=float))) for m in (sys.A, sys.B, sys.C,
                                                                         sys.D)):
        raise ValueError("sys: the state-space matrices contain NaN or inf; give a finite model")
    n = sys.nstates
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise TypeError(f"order must be an integer, got {order!r}")
    if not 1 <= order <= n:
        raise ValueError(f"order must be between 1 and sys.nstates = {n}, got {order}")
    if np.any(np.linalg.eigvals(sys.A).real >= 0):
        raise FracApproxError(
            "sys: balanced truncation needs a stable model; this one has poles with Re >= 0"
        )
    hsv = hankel_singular_values(sys)
    rsys = control.balred(sys, order, method="truncate")
    dropped = hsv[rsys.nstates:]
    return ReducedModel(rsys, hsv, dropped, float(2 * dropped.sum()))
