"""The poles of a transfer function on the principal sheet, for the inversions of this layer.

:func:`principal_poles` is shared by the delay-free inversion (:mod:`._timeresp`) and the
delayed loops (:mod:`._delay_loop`): an integer-order denominator by its polynomial roots
(:func:`fracapprox.exact._cancellation.polynomial_roots`), a fractional one by Matignon's
principal-sheet zeros (:func:`fracapprox.stability`).

References
----------
D. Matignon, "Stability properties for generalized fractional differential systems",
ESAIM: Proceedings 5 (1998) 145-158.
"""

from __future__ import annotations

import numpy as np

from ..exact._fracpoly import FracPoly
from ..exact._fractf import FracTF

__all__ = ["principal_poles"]


def principal_poles(den: FracPoly) -> tuple[np.ndarray, bool]:
    """Poles (principal sheet) of ``1/den`` and whether ``den`` has a branch cut."""
    if den.is_integer_order:
        from ..exact._cancellation import polynomial_roots

        low = int(den.lowest)
        d = den.shift(-low)
        coefs = np.zeros(int(d.degree) + 1)
        for c, e in d.terms():
            coefs[int(d.degree) - int(e)] = c
        roots = polynomial_roots(coefs) if coefs.size > 1 else np.zeros(0, dtype=complex)
        return np.concatenate([roots, np.zeros(max(low, 0), dtype=complex)]), False
    from ..exact._matignon import stability

    return np.asarray(stability(FracTF(1.0, den)).poles, dtype=complex), True
