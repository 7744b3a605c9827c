"""Partial cancellation of unstable poles (the paper's Section II remark, its reference [18]).

For a plant with a real unstable pole ``p > 0``, ``G(s) = G~(s) / (1 - s/p)``,
and any integer ``v >= 1``, the identity of paper eq. (2),

    1 - s/p = [1 - (s/p)^(1/v)] * Q_{p,v}(s),   Q_{p,v}(s) = sum_{k=1..v} (s/p)^((k-1)/v),

read the other way round gives the pre-compensator ``C1 = Q_{p,v}`` (a *zero*
factor of the controller, :func:`pole_canceller`): ``P = C1 G = G~ / [1 -
(s/p)^(1/v)]``. Nothing is cancelled: ``1 - (s/p)^(1/v)`` still vanishes at
``s = p`` on the principal sheet, so ``P`` keeps the unstable pole (and its
growth rate ``e^(p t)``); what changes is the frequency response of the unstable
factor, whose phase lag moves towards that of a fractional factor of order
``1/v``. ``Q_{p,v}`` has no zero on the principal sheet (its zeros are
``w = (s/p)^(1/v) = exp(2 pi i k / v)``, ``k = 1..v-1``, with
``|arg w| >= 2 pi / v > pi / v``), so ``C1`` adds no hidden mode: the loop is
internally stable exactly when all four transfers are
(:attr:`fracapprox.ClosedLoop.internally_stable`).

Realisation: ``Q_{p,v}`` is improper (it grows like ``s^((v-1)/v)``). It is
approximated like the zero canceller, by a proper integer-order fit on a band
(:func:`fracapprox.approximate` with an explicit ``band``): the fit follows
``|Q| ~ w^((v-1)/v)`` inside the band and flattens to its direct term above it
(the roll-off relative to ``Q``). The band's upper edge must then lie well
above the loop's crossover; the loop with the fit is compared with the exact
loop by :func:`fracapprox.compare` (``docs/unstable-poles.md``).
"""

from __future__ import annotations

from ._cancellation import q_product
from ._fractf import FracTF

__all__ = ["pole_canceller"]


def pole_canceller(p, v) -> FracTF:
    """Partial canceller of real unstable poles: ``Q(s) = prod_i Q_{p_i, v_i}(s)``.

    Parameters
    ----------
    p : float or sequence of float
        Real unstable poles ``p_i > 0`` of the plant.
    v : int or sequence of int
        Cancellation degree(s) ``v_i >= 1`` (``1`` gives ``Q = 1``: no cancellation).

    Returns
    -------
    FracTF
        ``prod_i sum_{k=1..v_i} (s/p_i)^((k-1)/v_i)`` over 1, so that
        ``(1 - (s/p)^(1/v)) Q_{p,v}(s) = 1 - s/p`` (paper eq. 2). Improper for
        ``v > 1`` (module docstring: how it is approximated).

    Raises
    ------
    ValueError
        ``p <= 0`` or not finite, ``v < 1`` or not an integer, or a length mismatch.
    UnsupportedZeroError
        A complex ``p``.
    """
    return FracTF(q_product(p, v), 1.0)
