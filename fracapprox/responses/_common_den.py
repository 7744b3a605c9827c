"""Inverse transforms of several numerators over one denominator (the loop's ``y`` and ``u``).

:func:`invert_over_den` is the contour path of
:func:`fracapprox.responses._timeresp.invert_fractf` for ``N_i / D`` sharing ``D``:
residues and principal parts per transform, ``D(s)`` once per parabola node, each
``N_i(s)`` once, the round-off condition numbers from the same values, and the
block inversion of :func:`fracapprox.responses._shared_contours.invert_shared`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..exact._fracpoly import FracPoly
from ..exact._fractf import FracTF
from . import _contours as contours
from ._contours import Inversion, evaluate
from ._pole_subtraction import principal_parts
from ._residues import residues_with_errors
from ._shared_contours import invert_shared

__all__ = ["invert_over_den"]


def invert_over_den(nums: Sequence[FracPoly], den: FracPoly, t: np.ndarray,
                    poles: np.ndarray, cut: bool, nodes: int = contours.PARABOLA_NODES
                    ) -> list[Inversion]:
    """Inverse transforms of ``N_i / den`` (each strictly proper) at times ``t > 0``.

    ``poles`` are the zeros of ``den`` (the origin is skipped); residues
    ``N_i(p) / den'(p)`` with their error estimates and the principal parts per
    transform as in :func:`fracapprox.responses._timeresp.invert_fractf`;
    ``den(s)`` once per node, each ``N_i(s)`` once, and the condition numbers
    ``sum |c_k| |s|**a_k / |N_i(s)| + (same for den)`` from those values.
    """
    nz = np.asarray(poles, dtype=complex)
    nz = nz[nz != 0]
    parts_list = []
    for N in nums:
        F = FracTF._make(N, den)
        res, dp, dr = residues_with_errors(F, nz)
        parts_list.append(principal_parts(F, nz, res, cut=cut, pole_errors=dp,
                                          residue_errors=dr))

    def values(s):
        with np.errstate(all="ignore"):
            d = den(s)
            r = np.abs(s)
            cd = den.abs_evaluate(r) / np.abs(d)
            f, c = [], []
            for N in nums:
                nv = N(s)
                f.append(nv / d)
                c.append(N.abs_evaluate(r) / np.abs(nv) + cd)
        rows = [evaluate(lambda _s, v=v: v, s) for v in f]  # the shape and finiteness checks
        return np.array(rows), np.array(c)

    return invert_shared(values, t, parts_list, nodes)
