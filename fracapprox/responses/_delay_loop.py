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
from ._delay_series import series_responses
from ._poles import principal_poles
from ._response_data import ClosedLoopResponse

__all__ = ["loop_stability", "delayed_step", "open_loop_poles", "check_delayed_stable",
           "SERIES_TOL", "transfer_response", "transfer_stability", "LoopKernels"]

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
    (y, ey, _), (u, eu, imp) = _channels(dl, [(dl.L0, dl.tau, pL), (C0, loop.C.delay, pC)],
                                         t, pL, cut)
    k0 = sum(w for tt, w in imp if tt == 0)
    r = ClosedLoopResponse(t, y, u, k0, ey, eu, "delay-series",
                           final_value=dc_gain(FracTF(dl.L0.num, dl.L0.den + dl.L0.num)))
    r.impulses_u = tuple((tt, w) for tt, w in imp if tt != 0)
    return r


def _channel(dl: DelayLoop, A: FracTF, a: float, t: np.ndarray, pA, pL, cut: bool,
             j: int = 1) -> tuple[np.ndarray, np.ndarray, tuple]:
    """One output: :func:`_channels` of one ``(A, a)``."""
    return _channels(dl, [(A, a, pA)], t, pL, cut, j)[0]


def _channels(dl: DelayLoop, specs, t: np.ndarray, pL, cut: bool, j: int = 1) -> list:
    """Outputs ``(A, a, poles of A)``: the series, then (retarded loops, late times) the
    root residues (of all outputs at once: one root set, shared contours).

    The root residues are tried for ``t >= a + 2 tau`` (below, their tail bound is
    useless); the series runs up to ``OVERLAP`` dead times past the first time where the
    residues' estimate is below ``SERIES_TOL`` (or to the end). At each time the result
    with the smaller estimate is kept; where both exist and differ by more than the sum
    of their estimates an :class:`~fracapprox.AccuracyWarning` is issued.
    Returns ``(x, error, impulses)`` per output.
    """
    tails = [t >= a + 2 * dl.tau for _, a, _ in specs]
    late = np.zeros(t.shape, dtype=bool)
    for m in tails:
        late |= m
    rr = None
    if dl.kind == "retarded" and np.any(late):
        from ._root_residues import root_residue_responses

        rr = root_residue_responses(dl, [(A, a) for A, a, _ in specs], t[late], j)
    ys, errs, t_ss = [], [], []
    for i in range(len(specs)):
        y = np.zeros(t.shape)
        err = np.full(t.shape, np.inf)
        tail = tails[i]
        t_s = np.inf
        if rr is not None and np.any(tail):
            yb, eb = rr[i][0][tail[late]], rr[i][1][tail[late]]
            y[tail], err[tail] = yb, eb
            good = np.nonzero(eb <= SERIES_TOL * np.maximum(1.0, np.abs(yb)))[0]
            t_s = float(t[tail][good[0]]) + OVERLAP * dl.tau if good.size else np.inf
        ys.append(y)
        errs.append(err)
        t_ss.append(t_s)
    # one series run for all outputs (terms with equal shifts share their contours), to the
    # latest time any of them needs; at least the first time: the impulses of the k = 0 term
    near = t <= max(t_ss)
    rss = series_responses([(A, a, pA) for A, a, pA in specs], dl,
                           t[near] if np.any(near) else t[:1], j, pL, cut)
    return [_merge(t, near, rs, y, err) for rs, y, err in zip(rss, ys, errs)]


def _merge(t, near, rs, y, err):
    """The series ``rs`` (at ``t[near]``) where its estimate is the smaller one."""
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
                          stacklevel=4)
    use = np.zeros(t.shape, dtype=bool)
    use[near] = rs.error_estimate <= err[near]
    y[use] = rs.y[use[near]]
    err[use] = rs.error_estimate[use[near]]
    return y, err, rs.impulses


def transfer_response(X, t: np.ndarray, j: int, allow_unstable: bool, what: str = "X"):
    """``x(t)`` of a :class:`~fracapprox.exact._delay.LoopTransfer` times ``1/s**j`` (1: step,
    0: impulse, 2: ramp), with its error estimate; checks stability (``allow_unstable``)."""
    from ..exceptions import ImproperSystemError
    from ._response_data import TimeResponse

    dl: DelayLoop = X.loop
    _check_transfer_stable(X, allow_unstable)
    pA, pL = open_loop_poles(X.A), open_loop_poles(dl.L0)
    cut = _has_cut(X.A, dl.L0)
    y, e, imp = _channel(dl, X.A, X.a, t, pA, pL, cut, j)
    live = [(tt, w) for tt, w in imp if tt <= t[-1]]
    if live:
        raise ImproperSystemError(
            f"{what}: the response has Dirac impulses at t = {[tt for tt, _ in live][:4]} "
            f"(a neutral loop passes the jump of each round trip on); use the step "
            f"(fracapprox.step) or filter the derivative action")
    return TimeResponse(t=t, y=y, error_estimate=e, method="delay-series")


def _check_transfer_stable(X, allow_unstable: bool) -> None:
    dl: DelayLoop = X.loop
    if dl.kind == "neutral" and abs(dl.c) >= 1:
        raise UnstableSystemError(
            f"{X.name or 'X'}: the delayed loop is neutral with |L0(inf)| = {abs(dl.c):.6g} "
            f">= 1: unstable for every delay (Bonnet and Partington 2002)")
    if allow_unstable:
        return
    st = transfer_stability(X)
    if not st.stable:
        raise UnstableSystemError(
            f"{X.name or 'X'}: the delayed loop is unstable ({st.unstable_count} roots with "
            f"Re s > 0); pass allow_unstable=True for the growing response",
            poles=st.unstable_poles)


def transfer_stability(X):
    """:class:`~fracapprox.exact._delay_roots.DelayStability` of a LoopTransfer's loop."""
    return delay_stability(X.loop, open_loop_poles(X.loop.L0))


class LoopKernels:
    """Step and ramp kernels of a LoopTransfer (for :func:`fracapprox.forced_response`)."""

    integer = False

    def __init__(self, X, allow_unstable: bool):
        _check_transfer_stable(X, allow_unstable)
        self.X = X
        self.pA, self.pL = open_loop_poles(X.A), open_loop_poles(X.loop.L0)
        self.cut = _has_cut(X.A, X.loop.L0)

    def _eval(self, taus, j):
        y, e = np.zeros(taus.shape), np.zeros(taus.shape)
        if taus.size == 0:
            return y, e
        order = np.argsort(taus, kind="stable")
        ts = taus[order]
        uniq, inv = np.unique(ts, return_inverse=True)
        yy, ee, imp = _channel(self.X.loop, self.X.A, self.X.a, uniq, self.pA, self.pL,
                               self.cut, j)
        if j == 1 and [w for tt, w in imp if tt <= uniq[-1]] and self.X.A.relative_degree < 0:
            from ..exceptions import ImproperSystemError

            raise ImproperSystemError(f"{self.X.name}: impulses in the step kernel")
        y[order], e[order] = yy[inv], ee[inv]
        return y, e

    def step(self, taus):
        return self._eval(taus, 1)

    def ramp(self, taus):
        return self._eval(taus, 2)
