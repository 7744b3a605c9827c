"""Several transforms over one denominator, inverted on shared parabolas.

The closed loop's ``y`` and ``u`` are the inverse transforms of ``N_T / (s D)``
and ``N_U / (s D)``: same poles (the zeros of ``D``, found once by the caller),
same times, hence the same blocks of :func:`fracapprox.responses._contours.time_blocks`
and the same parabola nodes. :func:`fracapprox.responses._common_den.invert_over_den`
evaluates ``D`` once per node and each numerator once, takes every transform's
round-off condition number from those same values, and inverts all of them in one
matrix product per block (``Im(exp(t s^T) W V)``, ``V`` one column per transform)
with :func:`invert_shared`, the block loop (the method of
:func:`fracapprox.responses._pole_subtraction.invert_subtracted`, which is its
one-transform case); the numbers are those of one inversion per transform, to
round-off (the sums are matrix products instead of row sums).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from . import _contours as contours
from ._contours import _EPS, DISCRETISATION_CONSTANT, LEAVE_DEPTH, Inversion, parabola_block

__all__ = ["invert_shared"]


def invert_shared(values: Callable, t: np.ndarray, parts_list: Sequence, n: int,
                  block_ratio: float | None = None, *, leave_depth: float = LEAVE_DEPTH
                  ) -> list[Inversion]:
    """Invert ``m`` transforms on shared blocks of parabolas (times ``t > 0``, ascending).

    ``values(s)`` returns ``(F, cond)``: arrays of shape ``(m, s.size)`` with the
    transforms at the nodes and the relative condition numbers of those
    evaluations (``cond`` may be ``None``: ``F`` accurate to ``8 eps``);
    ``parts_list[i]`` holds the principal parts of transform ``i``. Method,
    error estimate and parameters: :func:`fracapprox.responses._pole_subtraction.
    invert_subtracted` (``block_ratio=None``: ``contours.BLOCK_RATIO``, read at
    call time). ``leave_depth=math.inf`` subtracts every principal part on every block
    (the terms of the dead-time series, whose high-order open-loop poles must never be
    left to the contour).
    """
    ratio = contours.BLOCK_RATIO if block_ratio is None else block_ratio
    t = np.asarray(t, dtype=float)
    m = len(parts_list)
    y = np.empty((m, t.size))
    err = np.empty((m, t.size))
    blocks = [(i0, i1, *parabola_block(t[i0], t[i1 - 1], n))
              for i0, i1 in contours.time_blocks(t, ratio)]
    s_all = np.concatenate([b[2] for b in blocks])
    f_all, c_all = values(s_all)  # one evaluation on all the blocks' nodes at once
    start = 0
    for i0, i1, s, w, rate in blocks:
        sl = slice(start, start + s.size)
        start += s.size
        yb, eb = _invert_block(t[i0:i1], s, w, rate, f_all[:, sl],
                               None if c_all is None else c_all[:, sl], parts_list, leave_depth)
        y[:, i0:i1], err[:, i0:i1] = yb, eb
    evals = -(-s_all.size // max(t.size, 1))
    return [Inversion(y=y[i], error_estimate=err[i], evaluations=evals) for i in range(m)]


def _invert_block(tb, s, w, rate, fvals, cond, parts_list, leave_depth=LEAVE_DEPTH):
    """One block: nodes ``s`` (1-D), weights ``w``, rate ``exp(-c N)``, ``F`` (rows)."""
    mu = s[0].real  # s(0) = mu
    disc = DISCRETISATION_CONSTANT * rate
    # exp(t s) w as exp(t Re s) (cos(t Im s) + i sin(t Im s)) w, in real arithmetic: numpy's
    # complex exp costs twice its three real parts, and the sums become real products
    E = np.exp(np.multiply.outer(tb, s.real))
    ph = np.multiply.outer(tb, s.imag)
    EC, ES = E * np.cos(ph), E * np.sin(ph)
    vals = fvals.copy()
    yp = np.zeros((len(parts_list), tb.size))
    ep = np.zeros((len(parts_list), tb.size))
    for i, parts in enumerate(parts_list):
        for k, c in enumerate(parts.centers):
            sub = bool(np.real(np.sqrt(c / mu)) > 1.0 - leave_depth)
            yk, ek = parts.time_term(k, tb)
            # a pole left to the contour costs the rate's relative error on its own
            # contribution (at small t it can dwarf the response)
            if sub:
                ep[i] += ek
                vals[i] = vals[i] - parts.part(k, s)
                yp[i] += yk.real
            else:
                ep[i] += disc * np.abs(yk)
    z = vals * w[None, :]  # Im(e^(ts) z) = e^(t Re s) (cos(t Im s) Im z + sin(t Im s) Re z)
    y = (EC @ z.imag.T + ES @ z.real.T).T + yp
    aw = np.abs(w)
    m = len(parts_list)
    cols = [np.abs(vals) * aw]  # sum_k |w_k e^(s_k t) R(s_k)| = E @ (|w| |R|)
    if cond is not None:
        cols.append(cond * np.abs(fvals) * aw)
    sums = E @ np.concatenate(cols).T
    scale = sums[:, :m].T
    roundoff = 8 * _EPS * scale
    if cond is not None:
        # error of F(s) is ~ eps cond |F(s)|; that of the rest of the sum ~ 8 eps |term|
        roundoff = roundoff + 2 * _EPS * sums[:, m:].T
    err = disc * scale + roundoff + E[:, -1][None, :] * cols[0][:, -1][:, None] + ep
    return y, err
