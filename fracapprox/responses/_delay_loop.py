"""Exact step responses and stability of a unity-feedback loop with a dead time.

``fa.closed_loop(G, C)`` with ``G = G0 exp(-tau_G s)`` and/or ``C = C0 exp(-tau_C s)``
keeps the loop by its parts (:class:`fracapprox.exact._delay.DelayLoop`: ``L0 = C0 G0``,
``tau = tau_G + tau_C``). Its closed-loop transfers are

* ``y``: ``L0 exp(-tau s) / (1 + L0 exp(-tau s))``,
* ``u``: ``C0 exp(-tau_C s) / (1 + L0 exp(-tau s))`` (the control effort is delayed by
  the controller's own dead time only),

each inverted by

* the series in ``exp(-s tau)`` (:mod:`fracapprox.responses._delay_series`, exact for
  bounded ``t``) up to the time where its error estimate reaches ``tol``, and
* for later times of a retarded loop, the residues of the characteristic roots plus the
  contour (:mod:`fracapprox.responses._root_residues`), whose error estimate is the
  tail of the roots not subtracted.

The reported error estimate at every ``t`` is that of the method used there; where both
apply (the overlap), the larger of the estimate and their difference.
"""

from __future__ import annotations

import numpy as np

from ..exact._delay import DelayLoop
from ..exact._delay_roots import delay_stability
from ..exact._fractf import FracTF
from ..exceptions import UnstableSystemError
from ._dc import dc_gain
from ._delay_series import series_response
from ._response_data import ClosedLoopResponse
from ._timeresp import principal_poles

__all__ = ["loop_stability", "delayed_step", "open_loop_poles", "check_delayed_stable",
           "SERIES_TOL"]

#: The series is used while its error estimate stays below this (absolute, relative to the
#: response's scale ``max(1, |y|)``); beyond, the root residues take over (retarded loops).
SERIES_TOL = 1e-12
#: Dead times of overlap in which both methods run (and check each other).
OVERLAP = 3


def open_loop_poles(*systems: FracTF) -> np.ndarray:
    """Principal-sheet zeros of the denominators (each found on its own, then joined)."""
    out = [principal_poles(H.den)[0] for H in systems]
    return np.concatenate(out) if out else np.zeros(0, dtype=complex)


def _has_cut(*systems: FracTF) -> bool:
    return any(not H.without_delay().is_integer_order for H in systems)


def loop_stability(loop):
    """:class:`~fracapprox.exact._delay_roots.DelayStability` of a delayed ``ClosedLoop``."""
    return delay_stability(loop.delay_loop, open_loop_poles(loop.G, loop.C))


def check_delayed_stable(loop, allow_unstable: bool) -> None:
    """Raise for a neutral loop with ``|c| >= 1`` (always) or an unstable loop."""
    dl: DelayLoop = loop.delay_loop
    if dl.kind == "neutral" and abs(dl.c) >= 1:
        from ..exact._delay import delay_loop

        delay_loop(loop.G, loop.C)  # raises, saying why
    if allow_unstable:
        return
    st = loop.stability
    if not st.stable:
        bad = st.unstable_poles
        raise UnstableSystemError(
            f"the closed loop with the dead time {dl.tau!r} s is unstable: "
            f"{st.unstable_count} characteristic roots with Re s > 0 (argument principle), "
            f"e.g. {np.round(bad[:4], 6).tolist()}; its response grows. Lower the gain or "
            f"the delay (check fracapprox.margins(L): the delay margin pm / wc), or pass "
            f"allow_unstable=True", poles=bad)


def delayed_step(loop, t: np.ndarray, method: str, allow_unstable: bool) -> ClosedLoopResponse:
    """``y`` and ``u`` of the unit step of a delayed loop (module docstring)."""
    if method not in ("auto", "contour"):
        raise ValueError(f"method={method!r}: a loop with a dead time is inverted by the series "
                         f"in exp(-s tau) and the root residues (method='auto')")
    check_delayed_stable(loop, allow_unstable)
    dl: DelayLoop = loop.delay_loop
    G0, C0 = loop.G.without_delay(), loop.C.without_delay()
    pG, pC = open_loop_poles(G0), open_loop_poles(C0)
    pL = np.concatenate([pC, pG])
    cut = _has_cut(G0, C0)
    y, ey, _ = _channel(dl, dl.L0, dl.tau, t, pL, pL, cut)
    u, eu, imp = _channel(dl, C0, loop.C.delay, t, pC, pL, cut)
    k0 = sum(w for tt, w in imp if tt == 0)
    r = ClosedLoopResponse(t, y, u, k0, ey, eu, "delay-series",
                           final_value=dc_gain(FracTF(dl.L0.num, dl.L0.den + dl.L0.num)))
    r.impulses_u = tuple((tt, w) for tt, w in imp if tt != 0)
    return r


def _channel(dl: DelayLoop, A: FracTF, a: float, t: np.ndarray, pA, pL, cut: bool
             ) -> tuple[np.ndarray, np.ndarray, tuple]:
    """One output: the series, then (retarded loops, late times) the root residues.

    The root residues are tried for ``t >= a + 2 tau`` (below, their tail bound is
    useless); the series runs up to ``OVERLAP`` dead times past the first time where the
    residues' estimate is below ``SERIES_TOL`` (or to the end). At each time the result
    with the smaller estimate is kept; where both exist and differ by more than the sum
    of their estimates an :class:`~fracapprox.AccuracyWarning` is issued.
    """
    y = np.zeros(t.shape)
    err = np.full(t.shape, np.inf)
    tail = t >= a + 2 * dl.tau
    if dl.kind == "retarded" and np.any(tail):
        from ._root_residues import root_residue_response

        yb, eb = root_residue_response(dl, A, a, t[tail])
        y[tail], err[tail] = yb, eb
        good = np.nonzero(eb <= SERIES_TOL * np.maximum(1.0, np.abs(yb)))[0]
        t_s = float(t[tail][good[0]]) + OVERLAP * dl.tau if good.size else np.inf
    else:
        t_s = np.inf
    near = t <= t_s
    # at least the first time: the impulses of the k = 0 term (a retarded loop has no other)
    rs = series_response(A, a, dl, t[near] if np.any(near) else t[:1], 1, pA, pL, cut)
    if not np.any(near):
        return y, err, rs.impulses
    both = near & np.isfinite(err)
    if np.any(both):
        ys, es = rs.y[both[near]], rs.error_estimate[both[near]]
        if np.any(np.abs(ys - y[both]) > es + err[both]):
            import warnings

            from ..exceptions import AccuracyWarning

            warnings.warn("delayed loop: the series in exp(-s tau) and the root residues "
                          "disagree beyond their error estimates", AccuracyWarning,
                          stacklevel=3)
    use = np.zeros(t.shape, dtype=bool)
    use[near] = rs.error_estimate <= err[near]
    y[use] = rs.y[use[near]]
    err[use] = rs.error_estimate[use[near]]
    return y, err, rs.impulses
