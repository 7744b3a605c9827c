"""How the paper's loop weighs the canceller's error, and the certified bound it gives.

For the loop ``r -> C2 -> C1 -> G -> y`` (unity negative feedback) with the
canceller ``C1`` replaced by an approximant ``C1a`` and the relative error
``eps = C1a / C1 - 1``:

    dT = T_a - T = T S_a eps,     dU = U_a - U = U S_a eps,
    S_a = 1 / (1 + C2 C1a G),

(``T``, ``U``, ``S`` of the exact loop). For a stable ``dT`` with ``dT(0) = 0``
the step-error ``dy(t) = y_a(t) - y(t)`` is the inverse Fourier transform of
``dT(jw) / (jw)``, hence for every ``t >= 0``

    |dy(t)| <= (1/pi) int_0^inf |dT(jw)| d(ln w)                 (B_abs)
    |dy(t)| <= (2/pi) int_0^inf |Re dT(jw)| d(ln w)              (B_re)
    |dy(t)| <= (2/pi) int_0^inf |Im dT(jw)| d(ln w)              (B_im)

(B_re and B_im from the causal representations ``dy(t) = (2/pi) int Re dT(jw)
sin(wt)/w dw = dT(0) + (2/pi) int Im dT(jw) cos(wt)/w dw``). The bound is the
smallest of the three. If ``dT(0) = dc != 0`` (a loop without integrator), the
part ``dc w0/(s + w0)`` (step response between 0 and ``dc``) is split off and
``|dc|`` is added. The integrals are evaluated by
:func:`~fracapprox.loopfit._log_quadrature.log_integral` and the bound includes
its quadrature error and tails.

For ``u`` after a window ``t >= t_u`` the same representation with
``F = dU(jw)/(jw) - c`` (``c`` the weight of an impulse at ``t = 0``, which does
not act for ``t > 0``) and one integration by parts above a split frequency
``W`` give

    |du(t)| <= (1/pi) [ int_0^W |F| dw + (|F(W)| + TV_[W, inf) F) / t_u ],

minimised over ``W`` (total variation from a dense grid, checked by halving
it); ``inf`` when ``F`` does not vanish at high frequency. Alone it is 5-90x the
true ``du``; :func:`._step_split.u_split` splits ``F`` into a rational part whose
time function is sampled exactly and a remainder that gets this bound (1.00-1.6x
the simulated ``du`` on the paper's y+u fits), and the smaller of the two is used.

Assumptions, checked by the callers: both loops stable; ``C1`` and ``C1a``
have no poles in the closed right half-plane. A sufficient, grid-checked test
of the approximated loop's stability given the exact one is the small-gain
condition ``max_w |T eps| < 1`` (``(1 + L_a)/(1 + L) = 1 + T eps`` then cannot
encircle the origin); :func:`loop_error_bound` reports it.

References
----------
G. Doetsch, Introduction to the Theory and Application of the Laplace Transformation,
Springer, 1974 (the complex inversion integral on the imaginary axis).
K. Zhou, J. C. Doyle, K. Glover, Robust and Optimal Control, Prentice-Hall, 1996, ch. 9
(small-gain theorem).
F. Merrikh-Bayat, F. Bayat, "Method for undershoot-less control of non-minimum phase
plants based on partial cancellation of the non-minimum phase zero: application to
flexible-link robots" (the loops and the canceller ``C1``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..exact._fractf import frac
from ._delay_u_bound import delayed_u_bound
from ._log_quadrature import LogIntegral, _whole_count, log_integral
from ._step_split import SPLIT_ORDER, split_bound, u_split
from ._u_window import highest_crossover, loop_frequency, u_window_start

__all__ = ["LoopData", "LoopErrorBound", "loop_error_bound", "u_error_bound",
           "crossover_frequency", "DEFAULT_U_T_MIN"]

#: Start of the window after which ``u`` is judged: ``None`` means the loop's own
#: ``U_T_MIN_CROSSOVER / wc`` (:mod:`fracapprox.loopfit._u_window`, the rule of
#: :func:`fracapprox.compare`), so that a fit and its comparison use the same window by default.
DEFAULT_U_T_MIN = None
#: Quadrature range of the bound: decades either side of the crossover frequency, widened
#: (by ``_WIDEN_STEP`` decades up to ``_MAX_DECADES``) until both tails are power laws.
_DECADES, _WIDEN_STEP, _MAX_DECADES = 6.0, 3.0, 15.0
#: Relative accuracy of the quadrature (its error estimate is added to the bound anyway).
BOUND_RTOL = 1e-3
#: Grid density (points per decade) of the u bound's total-variation sums.
_U_POINTS_PER_DECADE = 400
#: Time-sampling slack of the u split bound relative to the integration-by-parts bound.
_U_SLACK = 1e-3
#: A delayed loop: above the frequency from which the delay-free loop gains ``|L0|`` and
#: ``|La0|`` stay below this, the integrands use the delay-free envelope of ``|dT|``
#: (:meth:`LoopData.envelope`; at most ``1 / (1 - 0.25)^2 = 1.78`` times ``|L0 eps|``) instead
#: of ``|dT|`` itself, whose ripple (period ``2 pi / tau`` in ``w``) no quadrature on a log
#: grid resolves at high frequency; the grid that finds it (points per decade).
ENVELOPE_GAIN, _ENVELOPE_PPD = 0.25, 20
#: Panels per decade of :func:`._log_quadrature.log_integral` (the envelope's start is moved
#: up to a panel edge, so that no panel straddles the switch).
_PANELS_PER_DECADE = 20
#: Periods of the ripple ``exp(-j w tau)`` per initial panel up to which the exact integrand
#: is integrated (Gauss-Kronrod 15 integrates one period accurately, and its ``|K15 - G7|``
#: estimate sees it; the bisection refines further where it does not).
_RESOLVED_PERIODS = 1.0


def crossover_frequency(L, omega_range=None, points: int | None = None) -> float | None:
    """Deprecated name of :func:`fracapprox.loopfit.highest_crossover` (one crossover).

    The highest gain crossover of :func:`fracapprox.margins`, whose scan is set by the
    system's own scales. ``omega_range`` and ``points`` (a fixed log grid and a second
    bisection, as in release 0.1) are no longer used: they are refused rather than
    silently ignored.
    """
    import warnings

    if omega_range is not None or points is not None:
        raise TypeError("crossover_frequency: omega_range and points are gone (the scan "
                        "follows the system's own scales); call "
                        "fracapprox.loopfit.highest_crossover(L)")
    warnings.warn("crossover_frequency is deprecated: use fracapprox.loopfit.highest_crossover "
                  "(the same function)", DeprecationWarning, stacklevel=2)
    return highest_crossover(L)


class LoopData:
    """The exact loop of plant ``G``, controller ``C2`` and canceller ``C1``, evaluated on ``jw``.

    Attributes
    ----------
    G, C2, C1 : FracTF
    C2G : FracTF
        ``C2 G``, the loop without the canceller.
    wc : float
        Highest gain-crossover frequency of ``L = C2 C1 G`` (the loop's frequency
        scale; if ``|L|`` never crosses 1, the closed loop's bandwidth:
        :func:`fracapprox.loopfit._u_window.loop_frequency`, the rule ``compare`` uses too).
    """

    def __init__(self, G, C2, C1):
        self.G, self.C2, self.C1 = frac(G), frac(C2), frac(C1)
        if self.C1.delay:
            raise ValueError(f"C1: has the dead time exp(-{self.C1.delay!r} s); the canceller "
                             f"is approximated by a rational model, so it must be delay-free "
                             f"(keep the delay in G or C2)")
        self.C2G = self.C2 * self.G
        #: dead time of the loop (s; 0 without one) and ``C2 G`` without it
        self.tau = float(self.C2G.delay)
        self.C2G0 = self.C2G.without_delay()
        wc = loop_frequency(self.C2G * self.C1)  # the bandwidth if |L| never crosses 1
        self.wc = float(wc)
        #: states of C2 G (the approximated loop has these plus the approximant's)
        self.states = int(np.ceil(float(max(self.C2G.den.degree, self.C2G.num.degree))))

    def exact(self, w: np.ndarray) -> dict:
        """``C1``, ``C2 G``, ``T``, ``U``, ``S`` of the exact loop at ``s = jw``."""
        s = 1j * np.asarray(w, dtype=float)
        c1 = np.asarray(self.C1(s), dtype=complex)
        c2g = np.asarray(self.C2G(s), dtype=complex)
        c2 = np.asarray(self.C2(s), dtype=complex)
        L = c2g * c1
        with np.errstate(all="ignore"):
            S = 1.0 / (1.0 + L)
            T = np.where(np.isfinite(L), L * S, 1.0)
            S = np.where(np.isfinite(L), S, 0.0)
        return {"C1": c1, "C2G": c2g, "C2": c2, "T": T, "U": c2 * c1 * S, "S": S}

    def sensitivity_weights(self, w: np.ndarray, approx=None) -> tuple[np.ndarray, np.ndarray]:
        """``(T S_a, U S_a)`` at ``jw`` (``S_a`` with ``approx``; the exact ``S`` if None)."""
        ex = self.exact(w)
        if approx is None:
            Sa = ex["S"]
        else:
            with np.errstate(all="ignore"):
                Sa = 1.0 / (1.0 + ex["C2G"] * np.asarray(approx(1j * np.asarray(w)), complex))
        return ex["T"] * Sa, ex["U"] * Sa

    def errors(self, w: np.ndarray, approx) -> dict:
        """``eps``, ``dT`` and ``dU`` at ``jw`` for the approximant ``approx`` (callable of s)."""
        ex = self.exact(w)
        a = np.asarray(approx(1j * np.asarray(w, dtype=float)), dtype=complex)
        with np.errstate(all="ignore"):
            eps = a / ex["C1"] - 1.0
            Sa = 1.0 / (1.0 + ex["C2G"] * a)
            Sa = np.where(np.isfinite(Sa), Sa, 0.0)
        return {"eps": eps, "dT": ex["T"] * Sa * eps, "dU": ex["U"] * Sa * eps, "T": ex["T"]}

    def envelope(self, w: np.ndarray, approx) -> np.ndarray:
        """Delay-free upper bound on ``|dT(jw)|``: ``|L0| |eps| / ((1 - |L0|) (1 - |La0|))``.

        ``L0 = C2 G0 C1`` and ``La0 = C2 G0 C1a`` are the loops without the dead time;
        ``|T| = |L0| / |1 + L0 e^{-jw tau}| <= |L0| / (1 - |L0|)`` and likewise
        ``|S_a| <= 1 / (1 - |La0|)`` wherever ``|L0|, |La0| < 1`` (``inf`` elsewhere). It is
        smooth (no ``e^{-jw tau}``), so it integrates and extrapolates like a delay-free
        integrand.
        """
        s = 1j * np.asarray(w, dtype=float)
        c1 = np.asarray(self.C1(s), dtype=complex)
        c2g0 = np.asarray(self.C2G0(s), dtype=complex)
        a = np.asarray(approx(s), dtype=complex)
        with np.errstate(all="ignore"):
            l0, la0 = np.abs(c2g0 * c1), np.abs(c2g0 * a)
            env = l0 * np.abs(a / c1 - 1.0) / ((1.0 - l0) * (1.0 - la0))
        return np.where((l0 < 1.0) & (la0 < 1.0) & np.isfinite(env), env, np.inf)

    def envelope_start(self, approx) -> float:
        """First frequency (on a grid of ``_ENVELOPE_PPD`` per decade above ``wc``) from which
        on ``|L0|`` and ``|La0|`` stay below ``ENVELOPE_GAIN`` (``inf`` if they never do
        within ``_MAX_DECADES`` decades)."""
        n = _whole_count(_ENVELOPE_PPD * _MAX_DECADES) + 1
        w = self.wc * np.geomspace(1.0, 10.0**_MAX_DECADES, n)
        s = 1j * w
        c2g0 = np.asarray(self.C2G0(s), dtype=complex)
        with np.errstate(all="ignore"):
            m = np.maximum(np.abs(c2g0 * np.asarray(self.C1(s), dtype=complex)),
                           np.abs(c2g0 * np.asarray(approx(s), dtype=complex)))
        high = np.nonzero(~(m <= ENVELOPE_GAIN))[0]
        if high.size == 0:
            return float(w[0])
        return float("inf") if high[-1] == w.size - 1 else float(w[high[-1] + 1])

    def dc_error(self, approx) -> float:
        """``dT(0) = T_a(0) - T(0)``: 0 when the loop has an integrator (``|L(0)| = inf``)."""
        with np.errstate(all="ignore"):
            c2g0 = complex(np.asarray(self.C2G(np.array([0j])))[0])
            c10 = complex(np.asarray(self.C1(np.array([0j])))[0])
            a0 = complex(np.asarray(approx(np.array([0j])))[0])
        if not np.isfinite(c2g0):
            return 0.0
        t_exact = c2g0 * c10 / (1 + c2g0 * c10)
        t_a = c2g0 * a0 / (1 + c2g0 * a0)
        return float(np.real(t_a - t_exact))


@dataclass(frozen=True)
class LoopErrorBound:
    """Bound on the step errors of the loop with an approximated canceller.

    Attributes
    ----------
    y : float
        Upper bound on ``sup_{t >= 0} |y_a(t) - y(t)|`` (unit step reference): the
        smaller of ``|dc| + min(B_abs, B_re, B_im)`` and the split bound of
        :mod:`._step_split`, quadrature errors and tails included.
    y_parts : dict
        ``{"abs": B_abs, "re": B_re, "im": B_im}`` (each a valid bound without ``|dc|``),
        ``"split"`` (the split bound) and ``"rational"`` / ``"remainder"`` (its parts);
        for u, ``"u_ibp"`` (integration by parts) and, when split, ``"u_split"``,
        ``"u_rational"``, ``"u_remainder"`` (:func:`._step_split.u_split`).
    dc : float
        ``dT(0)``, the steady-state error of the approximated loop (0 with an integrator).
    u : float
        Upper bound on ``sup_{t >= u_t_min} |u_a(t) - u(t)|``; ``inf`` if not finite.
    u_t_min : float
    u_impulse : float
        Weight ``c`` of the impulse in ``du`` at ``t = 0`` that the u bound leaves out.
    small_gain : float
        ``max |T eps|`` on the quadrature nodes: below 1, the approximated loop is
        stable whenever the exact one is.
    integral : LogIntegral
        The quadrature (nodes ``omega`` and integrand ``|dT|/pi``, ``2|Re dT|/pi``,
        ``2|Im dT|/pi`` in ``integrand``), for plotting.
    settled : bool
        The tails were measured in their power-law regime.
    horizon : float or None
        ``y`` bounds ``sup |dy|`` over ``0 <= t <= horizon`` (None: all ``t >= 0``).
    notes : tuple of str
        What a dead time changed: from which frequency the integrands took the delay-free
        envelope of ``|dT|``, and that ``u`` has no bound (empty without a delay).
    """

    y: float
    y_parts: dict
    dc: float
    u: float
    u_t_min: float
    u_impulse: float
    small_gain: float
    integral: LogIntegral = field(repr=False)
    settled: bool = True
    horizon: float | None = None
    notes: tuple[str, ...] = ()

    def __float__(self) -> float:
        return float(self.y)

    @property
    def integrand(self) -> tuple[np.ndarray, np.ndarray]:
        """``(omega, |dT(j omega)| / pi)``: the L1 integrand in ``d(ln w)``, for plotting."""
        return self.integral.omega, self.integral.integrand[0]


def _hf_limit(loop: LoopData, approx) -> float:
    """``dT(inf) = T_a(inf) - T(inf)`` from the asymptotes ``C2 G ~ k2 s^-r2``, ``C1 ~ k1
    s^-rho``, ``C1a -> d``: ``L_a(inf) = k2 d`` if ``r2 = 0`` (else 0), ``L(inf) = k2 k1`` if
    ``r2 + rho = 0`` (0 above, ``T -> 1`` below); ``T = L / (1 + L)``."""
    d = getattr(approx, "direct", None)
    c2g = loop.C2G
    r2 = float(c2g.relative_degree)
    if d is None or r2 < 0:
        return 0.0
    k2 = float(c2g.num.leading_coefficient / c2g.den.leading_coefficient) if r2 == 0 else 0.0
    la = k2 * float(d)
    ta = la / (1.0 + la)
    rho = float(loop.C1.relative_degree)
    if r2 + rho > 0:
        t = 0.0
    elif r2 + rho < 0:
        t = 1.0
    else:
        k1 = float(loop.C1.num.leading_coefficient / loop.C1.den.leading_coefficient)
        t = k2 * k1 / (1.0 + k2 * k1)
    return float(ta - t)


def _y_integral(dT_of, w0: float, dc: float, rtol: float, envelope=None):
    """L1 bounds for all t (the Im variant from ``dy = dc + (2/pi) int Im dT cos(wt)/w``).

    ``envelope = (W, bound)``: above ``W`` the integrands are ``bound(w)`` (``>= |dT|``)
    plus the split-off DC part's modulus, in all three components (``|Re|, |Im| <= |.|``).
    """

    def f(w):
        dT = dT_of(w)
        if dc:
            dT = dT - dc * w0 / (1j * w + w0)
        return np.vstack([np.abs(dT) / np.pi, 2 * np.abs(dT.real) / np.pi,
                          2 * np.abs(dT.imag) / np.pi])

    env = None
    if envelope is not None:
        W, bound = envelope

        def f_env(w):
            a = bound(w) + (abs(dc) * w0 / np.abs(1j * w + w0) if dc else 0.0)
            return np.vstack([a, 2 * a, 2 * a]) / np.pi

        env = (W, f_env)
    return _integrate(w0, f, rtol, 0.0, env)


def _piecewise(f, f_env, W: float, w_lo: float, w_hi: float):
    """``f`` below ``W`` (moved up to the next edge of log_integral's first panels on
    ``[w_lo, w_hi]``, so that no panel straddles the switch), ``f_env`` from there on."""
    xa, xb = np.log(w_lo), np.log(w_hi)
    n0 = max(4, _whole_count(_PANELS_PER_DECADE * (xb - xa) / np.log(10.0)))
    edges = np.linspace(xa, xb, n0 + 1)
    k = int(np.searchsorted(edges, np.log(W)))
    Ws = float(np.exp(edges[min(k, n0)]))

    def g(w):
        w = np.asarray(w, dtype=float)
        low = w < Ws
        if np.all(low):
            return f(w)
        out = np.asarray(f_env(w[~low]), dtype=float)
        if np.any(low):
            full = np.empty((out.shape[0], w.size))
            full[:, low] = f(w[low])
            full[:, ~low] = out
            return full
        return out

    return g, Ws


def _integrate(wc: float, f, rtol: float, atol: float, envelope=None) -> LogIntegral:
    """``log_integral`` of ``f`` around ``wc``, widened until both tails are power laws.

    ``envelope = ((W_gain, W_res), f_env)`` (a delayed loop, :meth:`LoopData.envelope`):
    ``f_env >= f`` is used from ``min(max(W_gain, W_res), w_hi / 10)`` on, ``W_gain``
    where it becomes valid, ``W_res`` the highest frequency where the initial panels still
    resolve the ripple of ``exp(-j w tau)``; the range is widened until its top is at least
    a decade above ``W_gain``, so that the upper tail is measured on the envelope alone.
    """
    dec = _DECADES
    while True:
        lo, hi = wc * 10**-dec, wc * 10**dec
        g, ok = f, True
        if envelope is not None:
            (w_gain, w_res), f_env = envelope
            ok = w_gain <= hi / 10
            g, _ = _piecewise(f, f_env, min(max(w_gain, w_res), hi / 10), lo, hi)
        r = log_integral(g, lo, hi, rtol=rtol, atol=atol, panels_per_decade=_PANELS_PER_DECADE,
                         tail_components=(0,))
        if not ok:
            r = replace(r, settled=False)
        if (r.settled and ok) or dec >= _MAX_DECADES:
            return r
        dec += _WIDEN_STEP


def _ibp(F_of_w, w_lo: float, w_hi: float, u_t_min: float) -> float:
    """Integration-by-parts bound on ``sup_{t >= u_t_min} |L^-1[F]|`` (module docstring).

    ``F_of_w`` decays at both ends (the impulse weight already removed); evaluated on two
    log grids, the finer bound plus the difference of the two (the finer grid's total
    variation is larger; the difference estimates what is missing). Below ``w_lo``,
    ``int_0^w_lo |F| dw <= w_lo max(|F|)`` over ``w_lo / 100 .. w_lo`` (``|F|`` flat or
    falling toward 0); above ``w_hi`` ``|F|`` decays monotonically (a power law).
    """
    w_below = w_lo * np.array([1e-2, 1e-1])
    f_below = float(np.max(np.abs(F_of_w(w_below))))
    out = []
    for ppd in (_U_POINTS_PER_DECADE // 2, _U_POINTS_PER_DECADE):
        n = _whole_count(ppd * np.log10(w_hi / w_lo)) + 1
        w = np.geomspace(w_lo, w_hi, n)
        F = F_of_w(w)
        G = np.abs(F)
        low = np.concatenate([[0.0], np.cumsum(0.5 * (G[1:] + G[:-1]) * np.diff(w))])
        low += max(G[0], f_below) * w[0]
        tv = np.concatenate([np.cumsum(np.abs(np.diff(F))[::-1])[::-1], [0.0]])
        tv += abs(F[-1])
        out.append(float(np.min(low + (G + tv) / u_t_min)) / np.pi)
    return out[1] + abs(out[1] - out[0])


def u_error_bound(loop: LoopData, approx, u_t_min: float, w_lo: float, w_hi: float,
             horizon: float | None = None, split: bool = True):
    """(bound, impulse weight, parts) for ``sup_{u_t_min <= t <= horizon} |du|``.

    The integration-by-parts bound of ``F = dU/(jw) - c`` (module docstring) and, with
    ``split``, the sharper split bound of :func:`._step_split.u_split` (exact rational
    part plus the integration-by-parts bound of the remainder); the smaller is returned.
    A plant with a dead time: :func:`._delay_u_bound.delayed_u_bound` (the total variation
    of ``F`` above the band from delay-free envelopes; no split), ``parts["delay"] = tau``;
    a dead time in ``C2`` gets ``inf`` (``U`` then keeps ``e^{-jw tau_C}`` at every
    frequency).
    """
    if loop.tau:
        if loop.C2.delay:
            return float("inf"), float("nan"), {"delay": loop.tau}
        return delayed_u_bound(loop, approx, u_t_min, w_lo, w_hi, _U_POINTS_PER_DECADE,
                               loop.envelope_start(approx))
    w_top = np.array([w_hi * 1e3, w_hi * 1e4])
    Ft = loop.errors(w_top, approx)["dU"] / (1j * w_top)
    c = complex(Ft[-1])
    # F settles above the band: to c (within 1e-3 of it), or to 0 below 1e-12 of F's own size
    # on the band. (An absolute 1e-12 made it scale-dependent, F scaling as 1/k for L(s/k): a
    # PI loop's F ~ 1/w got u = inf for k <= 1e-3 and a finite u for k >= 1.)
    w_band = np.geomspace(w_lo, w_hi, 61)
    f_band = float(np.max(np.abs(loop.errors(w_band, approx)["dU"] / w_band)))
    if (not (np.all(np.isfinite(Ft)) and np.isfinite(f_band))
            or abs(Ft[0] - Ft[1]) > 1e-3 * abs(Ft[1]) + 1e-12 * f_band):
        return float("inf"), float("nan"), {}

    def F(w):
        w = np.asarray(w, dtype=float)
        return loop.errors(w, approx)["dU"] / (1j * w) - c

    plain = _ibp(F, w_lo, w_hi, u_t_min)
    parts = {"ibp": plain}
    u = plain
    if split and np.isfinite(plain) and plain > 0:
        w_fit = np.geomspace(w_lo, w_hi, 2000)
        sp = u_split(F, w_fit, u_t_min, loop.states + int(getattr(approx, "order", 0))
                     + SPLIT_ORDER, lambda D: _ibp(D, w_lo, w_hi, u_t_min),
                     _U_SLACK * plain, horizon=horizon)
        parts.update(split=sp["u"], rational=sp["rational"], remainder=sp["remainder"])
        u = min(u, sp["u"])
    return u, float(np.real(c)), parts


def loop_error_bound(loop: LoopData, approx, *, u_t_min: float | None = DEFAULT_U_T_MIN,
                     rtol: float = BOUND_RTOL, with_u: bool = True,
                     split: bool = True, horizon: float | None = None) -> LoopErrorBound:
    """Step-error bounds of the loop with ``approx`` in place of ``C1`` (module docstring).

    Parameters
    ----------
    loop : LoopData
        The exact loop.
    approx : callable
        The approximant ``C1a(s)`` (an :class:`~fracapprox.Approximation`).
    u_t_min : float, optional
        Start (s) of the window over which ``u`` is bounded. Default
        ``U_T_MIN_CROSSOVER / loop.wc`` (:func:`fracapprox.loopfit._u_window.u_window_start`:
        0.00998 s on Example 1; ``L(s/k)`` gets ``u_t_min / k``).
    rtol : float
        Relative accuracy of the quadrature (its error estimate is added to the bound).
    with_u : bool
        Also compute the ``u`` bound (a dense-grid computation).
    split : bool
        Also compute the sharper split bound (:mod:`._step_split`).
    horizon : float, optional
        Bound ``sup |dy|`` over ``0 <= t <= horizon`` only (the split bound's time
        sampling stops there and its remainder gets the factors of
        :func:`._step_split.split_bound`);
        default all ``t >= 0``.

    Notes
    -----
    Stability of both loops is an assumption here; :func:`fracapprox.step_error_bound`
    checks it (Matignon's theorem for the exact loop, python-control poles for the
    approximated one) before calling this function.
    """
    if u_t_min is None:
        u_t_min = u_window_start(loop.wc)
    dc = loop.dc_error(approx)
    # a biproper loop (L(inf) finite): dT -> d_inf, whose L1 integral diverges; the part
    # h = d_inf s / (s + wc) (step response d_inf exp(-wc t), at most |d_inf|) is split off
    d_inf = _hf_limit(loop, approx)
    w0 = loop.wc

    def dT_of(w):
        dT = loop.errors(w, approx)["dT"]
        return dT - d_inf * (1j * w) / (1j * w + w0) if d_inf else dT

    envelope, notes = None, []
    if loop.tau:
        # |dT| ripples with period 2 pi / tau in w; above W its delay-free envelope is used
        W = loop.envelope_start(approx)
        if d_inf or not np.isfinite(W):
            notes.append(f"dead time {loop.tau:g} s: the loop gain does not fall below "
                         f"{ENVELOPE_GAIN:g} at high frequency (a neutral loop), so dT does "
                         f"not decay and no L1 bound exists (y = inf)")
            W = float(loop.wc) * 10.0**_MAX_DECADES
        # the initial panels (width ln(10) / _PANELS_PER_DECADE in ln w) hold at most
        # _RESOLVED_PERIODS periods of the ripple below w_res
        w_res = _RESOLVED_PERIODS * 2 * np.pi * _PANELS_PER_DECADE / (np.log(10.0) * loop.tau)
        envelope = ((W, w_res), lambda w: loop.envelope(w, approx))
    r = _y_integral(dT_of, w0, dc, rtol, envelope)
    ub = r.upper
    parts = {"abs": float(ub[0]), "re": float(ub[1]), "im": float(ub[2]), "hf": d_inf}
    y = abs(dc) + min(parts[k] for k in ("abs", "re", "im"))
    if envelope is not None:
        w_env = float(min(max(envelope[0]), float(r.omega[-1]) * 10**-1))
        parts["envelope_w"] = w_env
        notes.append(f"dead time {loop.tau:g} s: above about w = {w_env:.4g} rad/s the "
                     f"integrands are the delay-free envelope |L0 eps| / ((1 - |L0|)(1 - "
                     f"|La0|)) >= |dT| (the ripple of exp(-j w tau) is not resolved there)")
    if not r.settled or notes and "no L1 bound" in notes[0]:
        y = float("inf")
    elif split:
        sp = split_bound(dT_of, r.omega, dT_of(r.omega), dc, loop.wc, y,
                         lambda f, atol, env=None: _integrate(loop.wc, f, rtol, atol, env),
                         loop.states + int(getattr(approx, "order", 0)), horizon=horizon,
                         envelope=envelope)
        parts.update(split=sp["y"], rational=sp["rational"], remainder=sp["remainder"])
        y = min(y, sp["y"])
    y += abs(d_inf)
    e = loop.errors(r.omega, approx)
    small_gain = float(np.max(np.abs(e["T"] * e["eps"])))
    u, c = (float("nan"), float("nan"))
    if with_u:
        u, c, u_parts = u_error_bound(loop, approx, u_t_min, float(r.omega[0]),
                                 float(r.omega[-1]), horizon=horizon, split=split)
        parts.update({f"u_{k}": v for k, v in u_parts.items()})
    if loop.tau and with_u:
        notes.append(f"dead time {loop.tau:g} s: " + (
            "u has no certified bound (u = inf)" if not np.isfinite(u) else
            f"u bounded by integration by parts, the ripple's total variation above "
            f"w = {parts.get('u_envelope_w', float('nan')):.4g} rad/s from delay-free "
            f"envelopes (no rational split)"))
    return LoopErrorBound(y=float(y), y_parts=parts, dc=dc, u=u, u_t_min=float(u_t_min),
                          u_impulse=c, small_gain=small_gain, integral=r, settled=r.settled,
                          horizon=horizon, notes=tuple(notes))
