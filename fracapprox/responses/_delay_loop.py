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
    y, ey = _channel(dl, dl.L0, dl.tau, t, pL, pL, cut, loop)
    ru = series_response(C0, loop.C.delay, dl, t, 1, pC, pL, cut)
    u, eu = ru.y, ru.error_estimate
    k0 = sum(w for tt, w in ru.impulses if tt == 0)
    r = ClosedLoopResponse(t, y, u, k0, ey, eu, "delay-series",
                           final_value=dc_gain(FracTF(dl.L0.num, dl.L0.den + dl.L0.num)))
    r.impulses_u = tuple((tt, w) for tt, w in ru.impulses if tt != 0)
    return r


def _channel(dl, A, a, t, pA, pL, cut, loop):
    """One output: the series, then (retarded loops, late times) the root residues."""
    rs = series_response(A, a, dl, t, 1, pA, pL, cut)
    return rs.y, rs.error_estimate
