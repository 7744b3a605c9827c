"""A sharper certified step-error bound: exact rational part plus a bounded remainder.

The L1 bound ``sup_t |dy(t)| <= (1/pi) int |dT(jw)| d(ln w)`` is tight only if
every frequency's contribution peaks at the same time; for fits whose error is
spread over a band it is 3-10x the true error. Split instead

    dT = R + D,    R(s) = sum_k r_k / (s - p_k)   (stable, strictly proper),
                   R(0) = dT(0),  so D(0) = 0,

with ``R`` a vector fit of the sampled ``dT(jw)``
(:func:`fracapprox.approx._relocate.relocate_poles`, absolute error on a log grid, then
least-squares residues). The step response of ``R`` is known in closed form,

    r(t) = sum_k r_k (exp(p_k t) - 1) / p_k,

and ``|r''(t)| <= M(t) = sum_k |r_k p_k| exp(Re p_k t)`` (decreasing in ``t``), so
its supremum over ``t >= 0`` is certified by sampling with steps
``delta <= sqrt(8 tol / M(t))``: between two samples ``|r|`` exceeds the larger
sample by at most ``M delta^2 / 8 <= tol`` (distance to the linear
interpolant), up to ``T_end`` where ``sum |r_k / p_k| exp(Re p_k T_end) <= tol``
(beyond it ``|r(t) - R(0)| <= tol``).
The remainder's step response is bounded by the L1 integral of ``|D|`` (or of
``2 |Re D|``, ``2 |Im D|``), computed with the quadrature error and tails
(:func:`._log_quadrature.log_integral`). Hence

    sup_t |dy(t)| <= sup_t |r(t)| + tol-slack + min L1(D),

a bound whatever the quality of ``R``; a good ``R`` only makes it sharp.

The control signal after a window, ``sup_{t_u <= t <= T} |du(t)|`` with
``du = L^-1[dU/s]``, is split the same way (:func:`impulse_sup`, :func:`u_split`):
``F = dU(jw)/(jw) - c`` (``c`` the weight of the impulse at ``t = 0``) is fitted by a
strictly proper ``R_F`` whose time function ``sum r_k exp(p_k t)`` is sampled with
``|f''| <= sum |r_k p_k^2| exp(Re p_k t)``, and the remainder ``F - R_F`` gets the
integration-by-parts bound of :mod:`._loop_weight` (which alone is 5-90x the true
``du`` on the paper's loops).

References
----------
G. Doetsch, Introduction to the Theory and Application of the Laplace Transformation,
Springer, 1974.
B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by vector
fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999 (the rational part ``R``).
"""

from __future__ import annotations

import numpy as np

from ..approx._convex import PoleBasis
from ..approx._relocate import initial_poles, relocate_poles

__all__ = ["rational_part", "step_sup", "split_bound", "SPLIT_ORDER", "impulse_sup", "u_split"]

#: Poles of the rational part beyond the states of the approximated loop (``dT = T_a - T``:
#: ``T_a`` is rational of that order, the fractional ``T`` needs about this many more).
SPLIT_ORDER = 30
#: Fit nodes (log-spaced subsample of the quadrature nodes).
_FIT_NODES = 300
#: Time-sampling slack relative to the L1 bound of dT.
_SLACK = 3e-3
#: Refit with 1.6x the poles (up to ``_RETRIES`` times, at most ``_MAX_ORDER``) while the
#: remainder exceeds this share of the rational part's supremum.
_REFIT_SHARE, _RETRIES, _MAX_ORDER = 0.25, 2, 100


def rational_part(w: np.ndarray, dT: np.ndarray, dc: float, w0: float,
                  order: int) -> tuple[np.ndarray, np.ndarray]:
    """Stable poles and residues of ``R`` (strictly proper, ``R(0) = dc``) fitted to ``dT(jw)``."""
    idx = np.unique(np.round(np.linspace(0, w.size - 1, min(_FIT_NODES, w.size))).astype(int))
    wf, hf = w[idx], dT[idx]
    s = 1j * wf
    # absolute error weighted like the remainder integral (d ln w), floor against 0/0
    wt = np.ones(wf.size)
    p0 = initial_poles((float(wf[0]) * 10, float(wf[-1]) / 10), order, 3.0)
    poles, _ = relocate_poles(p0, s, hf, wt, vf_iterations=6, lawson_iterations=4)
    basis = PoleBasis(poles)
    M = basis.matrix(s)[:, :-1]  # no direct term: R strictly proper
    A = np.vstack([M.real, M.imag])
    cs = np.sqrt(np.sum(A**2, axis=0))
    cs[cs == 0] = 1.0
    x = np.linalg.lstsq(A / cs, np.concatenate([hf.real, hf.imag]), rcond=None)[0] / cs
    p, r, _ = basis.unpack(np.concatenate([x, [0.0]]))
    # one more real pole at -w0 takes R(0) to dc exactly
    r0 = complex(dc - np.sum(-r / p))
    return np.concatenate([p, [-w0]]), np.concatenate([r, [r0.real * w0]])


def _step(p, r, t):
    """Closed-form step response of ``sum r/(s - p)`` at times ``t``."""
    e = np.exp(np.outer(t, p))
    return np.real(((e - 1.0) / p) @ r)


def step_sup(p: np.ndarray, r: np.ndarray, tol: float, max_samples: int = 400_000,
             horizon: float | None = None) -> float:
    """Certified ``sup_{t >= 0} |r(t)|`` of the step response of ``sum r_k / (s - p_k)``.

    Samples with steps ``sqrt(8 tol / M(t))`` (module docstring) and adds the slack
    ``tol``; returns ``inf`` if more than ``max_samples`` samples would be needed.
    With ``horizon``, the supremum over ``0 <= t <= horizon`` only.
    """
    a = np.abs(r * p)
    c = np.abs(r / p)
    dc = float(np.real(np.sum(-r / p)))
    best, t, n = 0.0, 0.0, 0
    while np.sum(c * np.exp(p.real * t)) > tol:
        if horizon is not None and t >= horizon:
            return best + tol
        M = float(np.sum(a * np.exp(p.real * t)))
        delta = np.sqrt(8.0 * tol / max(M, 1e-300))
        k = 1000
        tt = t + delta * np.arange(1, k + 1)
        if horizon is not None and tt[-1] >= horizon:
            tt = np.append(tt[tt < horizon], horizon)
        best = max(best, float(np.max(np.abs(_step(p, r, tt)))))
        t = float(tt[-1])
        n += k
        if n > max_samples:
            return float("inf")
    return max(best, abs(dc) + tol) + tol


def split_bound(dT_of_w, w: np.ndarray, dT: np.ndarray, dc: float, w0: float, l1: float,
                integrate, loop_states: int, horizon: float | None = None,
                envelope=None) -> dict:
    """The split bound (module docstring) from samples ``dT`` at nodes ``w`` and ``dT_of_w``.

    ``l1`` is the plain L1 bound (sets the sampling slack); ``integrate(f, atol)`` returns
    the :class:`~._log_quadrature.LogIntegral` of ``f`` (range widened until the tails
    settle); ``loop_states`` is the number of states of the approximated loop;
    ``horizon``: the bound for ``0 <= t <= horizon`` (the ``Re`` / ``Im`` remainder
    integrands get the factors ``min(1, w h)`` / ``min(2, (w h)^2 / 2)`` from
    ``|sin(wt)| <= wt``, ``1 - cos(wt) <= (wt)^2 / 2``); ``envelope = (W, bound)`` (a
    delayed loop): above ``W`` the remainder's integrands are ``bound(w) + |R(jw)| >= |D|``
    in every component, and ``integrate(f, atol, (W, f_env))`` switches to them. Returns
    ``{"y", "rational", "remainder", "order"}`` with ``y = inf`` if the tails did not settle.
    """
    best = None
    order = loop_states + SPLIT_ORDER
    for _ in range(_RETRIES + 1):
        out = _one_split(dT_of_w, w, dT, dc, w0, l1, integrate, min(order, _MAX_ORDER),
                         horizon, envelope)
        if best is None or out["y"] < best["y"]:
            best = out
        # a remainder comparable to the rational part: the fit missed structure, refit
        if out["remainder"] <= _REFIT_SHARE * out["rational"] or order >= _MAX_ORDER:
            break
        order = int(order * 1.6)
    return best


def _factors(ww, horizon):
    """Factors of the ``|Re D|`` and ``|Im D|`` integrands (for all t, or t <= horizon)."""
    if horizon is None:  # dy = (2/pi) int Re D sin(wt)/w = (2/pi) int Im D cos(wt)/w
        return 2.0, 2.0
    # dy = -(2/pi) int Im D (1 - cos(wt))/w
    return (2.0 * np.minimum(1.0, ww * horizon),
            4.0 * np.minimum(1.0, 0.25 * (ww * horizon) ** 2))


def _one_split(dT_of_w, w, dT, dc, w0, l1, integrate, order, horizon, envelope=None):
    p, r = rational_part(w, dT, dc, w0, order)
    tol = _SLACK * l1
    sup_r = step_sup(p, r, tol, horizon=horizon)

    def R(ww):
        s = 1j * ww
        return np.sum(r[:, None] / (s[None, :] - p[:, None]), axis=0)

    def f(ww):
        D = dT_of_w(ww) - R(ww)
        fre, fim = _factors(ww, horizon)
        return np.vstack([np.abs(D) / np.pi, fre * np.abs(D.real) / np.pi,
                          fim * np.abs(D.imag) / np.pi])

    if envelope is None:
        q = integrate(f, _SLACK * l1)
    else:
        W, bound = envelope

        def f_env(ww):
            a = bound(ww) + np.abs(R(ww))  # >= |dT - R| >= |Re D|, |Im D|
            fre, fim = _factors(ww, horizon)
            return np.vstack([a, fre * a, fim * a]) / np.pi

        q = integrate(f, _SLACK * l1, (W, f_env))
    rem = float(np.min(q.upper)) if q.settled else float("inf")
    return {"y": sup_r + rem, "rational": sup_r, "remainder": rem, "order": int(p.size)}


def impulse_sup(p: np.ndarray, r: np.ndarray, t_min: float, tol: float,
                horizon: float | None = None, max_samples: int = 400_000) -> float:
    """Certified ``sup_{t_min <= t <= horizon} |f(t)|`` of ``f = sum r_k exp(p_k t)``.

    Samples from ``t_min`` with steps ``sqrt(8 tol / M(t))``, ``M(t) = sum |r_k p_k^2|
    exp(Re p_k t)`` bounding ``|f''|`` on ``[t, inf)`` (poles stable), until
    ``sum |r_k| exp(Re p_k t) <= tol`` (then ``|f| <= tol`` for all later ``t``) or
    ``horizon``; adds the slack ``tol``. ``inf`` beyond ``max_samples`` samples.
    """
    a2 = np.abs(r * p**2)
    c = np.abs(r)

    def f(tt):
        return np.real(np.exp(np.outer(tt, p)) @ r)

    t = float(t_min)
    best, n = float(abs(f(np.array([t]))[0])), 0
    while np.sum(c * np.exp(p.real * t)) > tol:
        if horizon is not None and t >= horizon:
            return best + tol
        M = float(np.sum(a2 * np.exp(p.real * t)))
        delta = np.sqrt(8.0 * tol / max(M, 1e-300))
        tt = t + delta * np.arange(1, 1001)
        if horizon is not None and tt[-1] >= horizon:
            tt = np.append(tt[tt < horizon], horizon)
        best = max(best, float(np.max(np.abs(f(tt)))))
        t = float(tt[-1])
        n += tt.size
        if n > max_samples:
            return float("inf")
    return max(best, tol) + tol


def u_split(F_of_w, w_fit: np.ndarray, t_min: float, order: int, ibp, tol: float,
            horizon: float | None = None) -> dict:
    """Split bound on ``sup_{t_min <= t <= horizon} |L^-1[F](t)|`` (module docstring).

    ``F_of_w(w)`` returns ``dU(jw)/(jw) - c`` (decaying at both ends); ``w_fit`` the nodes
    of the rational fit (absolute error weighted by ``min(w, 1/t_min)``, the measure of
    the integration-by-parts bound); ``ibp(D_of_w)`` the integration-by-parts bound of a
    remainder given as a function of ``w``; ``tol`` the sampling slack. Returns
    ``{"u", "rational", "remainder", "order"}``.
    """
    idx = np.unique(np.round(np.linspace(0, w_fit.size - 1,
                                         min(_FIT_NODES, w_fit.size))).astype(int))
    wf = w_fit[idx]
    hf = F_of_w(wf)
    s = 1j * wf
    wt = np.minimum(wf, 1.0 / t_min)
    wt = wt / np.max(wt)
    p0 = initial_poles((float(wf[0]) * 10, float(wf[-1]) / 10), order, 3.0)
    poles, _ = relocate_poles(p0, s, hf, wt, vf_iterations=6, lawson_iterations=4)
    basis = PoleBasis(poles)
    M = basis.matrix(s)[:, :-1] * wt[:, None]
    A = np.vstack([M.real, M.imag])
    cs = np.sqrt(np.sum(A**2, axis=0))
    cs[cs == 0] = 1.0
    y = hf * wt
    x = np.linalg.lstsq(A / cs, np.concatenate([y.real, y.imag]), rcond=None)[0] / cs
    p, r, _ = basis.unpack(np.concatenate([x, [0.0]]))

    def D(ww):
        ss = 1j * np.asarray(ww, dtype=float)
        return F_of_w(ww) - np.sum(r[:, None] / (ss[None, :] - p[:, None]), axis=0)

    sup_r = impulse_sup(p, r, t_min, tol, horizon=horizon)
    rem = float(ibp(D))
    return {"u": sup_r + rem, "rational": sup_r, "remainder": rem, "order": int(p.size)}
