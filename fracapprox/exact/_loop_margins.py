"""Gain and phase margins of a (fractional-order) loop from its exact frequency response.

Method
------
1. **Grid from the system's own scales.** For each pseudo-polynomial
   ``sum_k c_k s**a_k`` (numerator and denominator of ``L``) the "corner"
   frequencies ``|c_k / c_{k+1}|**(1 / (a_{k+1} - a_k))`` of consecutive terms
   (the slopes of its Newton polygon; for an integer polynomial they bracket
   its root moduli, e.g. Example 1's 11.8 rad/s resonance, Example 2's
   coefficients up to 1e15) set the range
   ``[min / 10**EXTRA_DECADES, max * 10**EXTRA_DECADES]`` (clipped to
   ``[w0 / SPAN, w0 * SPAN]``, ``SPAN = 1e12``, around the geometric mean ``w0``
   of the scales, so the range moves with the system: ``L(s/k)`` is scanned
   on ``k`` times the frequencies of ``L(s)``), widened to include one decade beyond the asymptotic
   gain crossovers ``|c_n / c_d|**(-1/r)`` of the low- and high-frequency
   monomials ``(c_n / c_d) s**r`` of ``L``; it is sampled at
   ``points_per_decade`` log-spaced points.
2. **Adaptive refinement.** Every grid interval across which the phase of
   ``L(j omega)`` turns by more than ``MAX_PHASE_STEP_DEG`` or ``log|L|``
   changes by more than ``MAX_LOG_STEP`` is split at its geometric midpoint,
   repeatedly (at most ``MAX_PASSES`` passes). A lightly damped resonance
   turns the phase by ~180 deg between two samples however narrow it is, so
   it is always flagged and resolved (damping 0.015 needs ~6 passes).
3. **Crossings.** A gain crossover is a sign change of ``log|L(j omega)|``; a
   phase crossover (-180 deg mod 360) is a sign change of
   ``sin(arg L) = Im L / |L|`` with ``Re L < 0``. Each is refined by
   :func:`scipy.optimize.brentq` on that (well-scaled) function to
   ``xtol = 4 eps omega``; its residual is recorded. A finite negative DC gain
   ``L(0) < 0`` is also a phase crossover, at ``omega = 0`` (python-control
   counts it too; not when an explicit ``omega_range`` is given).
4. **Margins** follow python-control's ``stability_margins``: at a phase
   crossover ``gm = 1 / |L|`` (reported in dB, ``-20 log10 |L|``), at a gain
   crossover ``pm = (arg L mod 360 deg) - 180 deg``. With several crossings
   the reported margins are the smallest in magnitude (``|gm_db|`` and
   ``|pm_deg|`` minimal; ties: the lowest frequency). With no crossing of a
   kind, that margin is ``inf`` and its frequency ``nan`` (as python-control).

Limits: crossings outside the scanned range (where ``L`` is its asymptotic
monomial to better than ~1 %) cannot occur, except in the degenerate case of a
monomial ``L`` whose phase is exactly -180 deg (``Im L == 0`` identically),
which has no isolated phase crossover and is reported as none.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..exceptions import AccuracyWarning
from ._fracpoly import FracPoly
from ._fractf import FracTF, frac
from ._modulus_margin import stability_margin

__all__ = ["Margins", "Crossing", "margins"]

#: Log-spaced samples per decade before refinement.
POINTS_PER_DECADE = 100
#: Decades scanned beyond the smallest / largest system scale.
EXTRA_DECADES = 3
#: Refinement: split an interval when the phase turns by more than this (deg) ...
MAX_PHASE_STEP_DEG = 5.0
#: ... or when ``|log |L||`` changes by more than this (0.05 ~ 0.43 dB).
MAX_LOG_STEP = 0.05
#: Maximum number of refinement passes (each at most doubles the flagged points).
MAX_PASSES = 40
#: Cap on the number of grid points (refinement stops there).
MAX_POINTS = 400_000
#: Corner-frequency scales are clipped to ``[w0 / SPAN, w0 * SPAN]`` around their geometric
#: mean ``w0`` (relative, so the scan is the same at every time scale; the asymptotic gain
#: crossovers are added even outside it).
SPAN = 1e12
#: With a dead time the default scan stops at ``DELAY_SPAN / tau`` rad/s (the phase
#: ``-omega tau`` needs ``omega tau / 5 deg`` samples; the crossovers beyond, with
#: ``|L|`` below its asymptote there, give larger gain margins).
DELAY_SPAN = 1e4
#: Range scanned for ``L = 0`` (no crossing exists; reported only).
OMEGA_FLOOR, OMEGA_CEIL = 1e-12, 1e12


@dataclass(frozen=True)
class Crossing:
    """One crossover of ``L(j omega)``.

    Attributes
    ----------
    kind : {"gain", "phase"}
        ``"gain"``: ``|L| = 1`` (gives a phase margin); ``"phase"``:
        ``arg L = -180 deg (mod 360)`` (gives a gain margin).
    omega : float
        Crossover frequency (rad/s).
    margin : float
        The margin it implies: phase margin in degrees for a gain crossover,
        gain margin in dB for a phase crossover.
    residual : float
        ``|log |L||`` (gain) or ``|sin arg L|`` (phase) at ``omega``.
    """

    kind: str
    omega: float
    margin: float
    residual: float


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop ``L``; unpacks as ``gm_db, pm_deg, w_pc, w_gc``.

    Attributes
    ----------
    gm_db : float
        Gain margin in dB, ``-20 log10 |L(j w_pc)|``; ``inf`` when there is no
        phase crossover.
    pm_deg : float
        Phase margin in degrees, ``(arg L(j w_gc) mod 360) - 180``; ``inf``
        when there is no gain crossover.
    w_pc : float
        Phase crossover frequency of ``gm_db`` (rad/s; ``nan`` if none).
    w_gc : float
        Gain crossover frequency of ``pm_deg`` (rad/s; ``nan`` if none).
    crossings : tuple of Crossing
        Every crossover found, sorted by frequency.
    omega_range : tuple of float
        The frequency range that was scanned.
    grid_points : int
        Number of frequencies after adaptive refinement.
    resolved : bool
        True when refinement met its phase / magnitude step limits everywhere
        (otherwise an :class:`~fracapprox.AccuracyWarning` was issued).
    sm : float
        Stability (modulus) margin ``min |1 + L(j omega)|`` (python-control's
        ``sm``; ``1 / sm`` is the peak sensitivity), see
        :mod:`fracapprox.exact._modulus_margin`.
    w_sm : float
        Frequency of ``sm`` (rad/s; python-control's ``wms``).
    """

    gm_db: float
    pm_deg: float
    w_pc: float
    w_gc: float
    crossings: tuple[Crossing, ...]
    omega_range: tuple[float, float]
    grid_points: int = 0
    resolved: bool = True
    sm: float = math.nan
    w_sm: float = math.nan

    @property
    def gm(self) -> float:
        """Gain margin as an absolute factor (python-control's ``gm``)."""
        return 10.0 ** (self.gm_db / 20.0)

    @property
    def dm(self) -> float:
        """Delay margin (s): the smallest extra dead time that puts a gain crossover on -1.

        ``min (pm_c mod 360 deg, in rad) / omega_c`` over the gain crossovers (``pm / wc``
        for a loop with one crossover); ``inf`` without a gain crossover. It adds to a dead
        time already in ``L`` (whose phase ``-omega tau`` is in ``pm``).
        """
        gains = [c for c in self.crossings if c.kind == "gain" and c.omega > 0]
        if not gains:
            return math.inf
        return min(math.radians(c.margin % 360.0) / c.omega for c in gains)

    def __iter__(self):
        return iter((self.gm_db, self.pm_deg, self.w_pc, self.w_gc))


#: Largest |ln w| of a scale the scan may use: corners beyond e^700 (about 1e304 rad/s) or
#: below e^-700 come from coefficients whose ratio is not representable (e.g. a subnormal
#: derivative gain kd = 2.2e-311 puts the corner of 0.5 + kd s^0.5 at 5e620 rad/s): they are
#: dropped, as the term they belong to does not act on any representable frequency.
_MAX_LOG_SCALE = 700.0


def _ratio_root(a: float, b: float, r: float) -> float | None:
    """``|a / b| ** (1 / r)`` computed in logarithms (no overflow or underflow of ``a / b``
    for subnormal or huge coefficients); ``None`` when it is not a representable scale."""
    if a == 0 or b == 0 or not (np.isfinite(a) and np.isfinite(b)):
        return None
    lw = (math.log(abs(a)) - math.log(abs(b))) / r
    return math.exp(lw) if abs(lw) <= _MAX_LOG_SCALE else None


def _corner_frequencies(p: FracPoly) -> list[float]:
    out = []
    exps, coefs = p.exponents, p.coefficients
    for k in range(len(exps) - 1):
        w = _ratio_root(float(coefs[k]), float(coefs[k + 1]), float(exps[k + 1] - exps[k]))
        if w is not None:
            out.append(w)
    return out


def _monomial_crossover(cn: float, an, cd: float, ad) -> list[float]:
    r = float(an - ad)
    if r == 0:
        return []
    w = _ratio_root(float(cd), float(cn), r)
    return [] if w is None else [w]


def frequency_range(L: FracTF) -> tuple[float, float]:
    num, den = L.num, L.den
    scales = _corner_frequencies(num) + _corner_frequencies(den)
    low = _monomial_crossover(num.coefficients[0], num.lowest, den.coefficients[0], den.lowest)
    high = _monomial_crossover(num.coefficients[-1], num.degree,
                               den.coefficients[-1], den.degree)
    asymptotic = low + high
    if not scales:
        scales = asymptotic or [1.0]
    # the median corner: one far corner (a tiny kd puts one at 4e299 rad/s) must not drag the
    # window off the loop (the mean did, and missed a phase crossover at 2.7 rad/s)
    w0 = math.exp(float(np.median(np.log(scales))))
    lo = max(min(scales) / 10.0**EXTRA_DECADES, w0 / SPAN)
    hi = min(max(scales) * 10.0**EXTRA_DECADES, w0 * SPAN)
    if not lo < hi:
        lo, hi = w0 / SPAN, w0 * SPAN
    # the asymptotic gain crossovers are always scanned, even beyond the clip
    # (k / s^0.1 with k = 0.06 crosses 0 dB near 1e-12 rad/s): the low-frequency one widens
    # the range downwards, the high-frequency one upwards. The other way round they are not
    # crossings (the high-frequency terms do not dominate below every corner: with a tiny
    # kd, 0.5 + kd s^0.5 over s^2.5 has its top-terms "crossing" at 1e-155 rad/s)
    if low:
        lo = min(lo, low[0] / 10.0)
    if high:
        hi = max(hi, high[0] * 10.0)
    return lo, hi


def _check_range(omega_range) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in omega_range)
    except (TypeError, ValueError):
        raise TypeError(
            f"omega_range must be a pair (omega_min, omega_max) in rad/s, got {omega_range!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ValueError(
            f"omega_range must satisfy 0 < omega_min < omega_max < inf, got {omega_range!r}"
        )
    return lo, hi


def _refine(L: FracTF, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Split intervals where the phase or log-magnitude of ``L(jw)`` jumps.

    Returns the grid, the response and whether every interval met the step limits.
    """
    h = np.asarray(L(1j * w))
    max_phase = math.radians(MAX_PHASE_STEP_DEG)
    for _ in range(MAX_PASSES):
        with np.errstate(all="ignore"):
            ratio = h[1:] / h[:-1]
            dphase = np.abs(np.angle(ratio))
            dlog = np.abs(np.log(np.abs(ratio)))
        finite = np.isfinite(ratio) & (ratio != 0)
        bad = finite & ((dphase > max_phase) | (dlog > MAX_LOG_STEP))
        idx = np.nonzero(bad)[0]
        if idx.size == 0:
            return w, h, True
        if w.size + idx.size > MAX_POINTS:
            break
        mid = np.sqrt(w[idx] * w[idx + 1])
        hm = np.asarray(L(1j * mid))
        w = np.insert(w, idx + 1, mid)
        h = np.insert(h, idx + 1, hm)
    return w, h, False


def _sign_changes(f: np.ndarray) -> np.ndarray:
    """Indices i with a root of f in [w_i, w_{i+1}): a strict sign change, or f_i == 0
    with opposite signs at its neighbours (NaN never counts)."""
    with np.errstate(invalid="ignore"):
        strict = f[:-1] * f[1:] < 0
        exact = np.zeros(f.size - 1, dtype=bool)
        if f.size >= 3:
            exact[1:] = (f[1:-1] == 0) & (f[:-2] * f[2:] < 0)
    return np.nonzero(strict | exact)[0]


def _root(fun, a: float, b: float, fa: float) -> float:
    if fa == 0:
        return a
    return brentq(fun, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=200)


def margins(L, *, omega_range: tuple[float, float] | None = None,
            points_per_decade: int = POINTS_PER_DECADE, modulus_margin: bool = True) -> Margins:
    """Gain and phase margins of the loop ``L`` from its exact frequency response.

    Parameters
    ----------
    L : FracTF, control.TransferFunction or control.StateSpace
        Open-loop transfer function (negative unity feedback around it), possibly with
        a dead time (``L0 exp(-tau s)``: its exact phase ``-omega tau``; phase
        crossovers scanned up to ``DELAY_SPAN / tau``). ``.dm`` is the delay margin.
    omega_range : (float, float), optional
        Frequencies to scan (rad/s). Default: from the system's scales (see
        the module docstring), at least 3 decades beyond them.
    points_per_decade : int
        Initial log-spaced samples per decade (default 100), before adaptive
        refinement.
    modulus_margin : bool
        Compute ``sm`` and ``w_sm`` (default). ``False`` leaves both ``nan`` and skips the
        refinement of the minima of ``|1 + L|``, most of the cost on some loops (callers
        that need only the crossings: the u window, the loop weight, the phase-margin
        constraint of ``design``); the crossings and margins are the same.

    Returns
    -------
    Margins
        ``gm_db``, ``pm_deg``, ``w_pc``, ``w_gc`` (smallest-in-magnitude
        margins, python-control's convention; ``inf``/``nan`` when there is no
        crossing) and every crossing with its residual.

    Raises
    ------
    TypeError, ValueError
        ``L`` not convertible to FracTF, bad ``omega_range`` or
        ``points_per_decade``.

    References
    ----------
    python-control ``control.stability_margins`` (conventions); the exact
    frequency response of :class:`fracapprox.FracTF` (principal branch).
    """
    H = frac(L)
    if isinstance(points_per_decade, (bool, np.bool_)) \
            or not isinstance(points_per_decade, numbers.Integral) or points_per_decade < 2:
        raise ValueError(f"points_per_decade must be an integer >= 2, got {points_per_decade!r}")
    points_per_decade = int(points_per_decade)
    if omega_range is not None:
        lo, hi = _check_range(omega_range)
    elif H.num.is_zero:
        lo, hi = OMEGA_FLOOR, OMEGA_CEIL
    else:
        lo, hi = frequency_range(H)
        if H.delay:  # exp(-j omega tau) turns forever: phase crossovers up to DELAY_SPAN / tau
            hi = max(min(hi, DELAY_SPAN / H.delay), 10.0 * lo)
    if H.num.is_zero:  # L = 0: no crossing of either kind
        return Margins(math.inf, math.inf, math.nan, math.nan, (), (lo, hi),
                       sm=1.0 if modulus_margin else math.nan)
    n = max(int(math.ceil(math.log10(hi / lo) * points_per_decade)) + 1, 2)
    grid = np.geomspace(lo, hi, n)
    if H.delay:  # a step of 2 pi in omega tau would alias to none: steps below 1/(4 tau)
        lin = np.arange(lo, hi, 0.25 / H.delay)
        grid = np.unique(np.concatenate([grid, lin[lin > lo]]))
    w, h, resolved = _refine(H, grid)
    if not resolved:
        warnings.warn(
            f"margins: the frequency grid was not fully resolved ({w.size} points, limits "
            f"MAX_PASSES={MAX_PASSES}, MAX_POINTS={MAX_POINTS}); a crossing may be missed",
            AccuracyWarning, stacklevel=2)

    def logmag(x: float) -> float:
        return float(np.log(np.abs(H(1j * x))))

    def sinarg(x: float) -> float:
        v = complex(H(1j * x))
        return v.imag / abs(v)

    crossings: list[Crossing] = []
    with np.errstate(all="ignore"):
        absh = np.abs(h)
        g = np.log(absh)
        sn = h.imag / absh
    ok = np.isfinite(g)
    g = np.where(ok, g, np.nan)
    for i in _sign_changes(g):
        wc = _root(logmag, w[i], w[i + 1], g[i])
        v = complex(H(1j * wc))
        pm = float(np.remainder(np.degrees(np.angle(v)), 360.0) - 180.0)
        crossings.append(Crossing("gain", float(wc), pm, abs(math.log(abs(v)))))
    sn = np.where(ok, sn, np.nan)
    for i in _sign_changes(sn):
        if not (h[i].real < 0 and h[i + 1].real < 0):
            continue
        wp = _root(sinarg, w[i], w[i + 1], sn[i])
        v = complex(H(1j * wp))
        if v.real >= 0:
            continue
        crossings.append(Crossing("phase", float(wp), float(-20.0 * np.log10(abs(v))),
                                  abs(v.imag) / abs(v)))
    # omega = 0: with a finite negative DC gain L(0) = c_n0 / c_d0 (equal lowest exponents)
    # the Nyquist curve crosses the negative real axis there (it is symmetric about it);
    # python-control's stability_margins counts it as a phase crossover, gm = 1 / |L(0)|.
    # A constant L has no isolated crossing (python-control: none) and is left out.
    constant = len(H.num) == 1 and len(H.den) == 1
    if omega_range is None and H.num.lowest == H.den.lowest and not constant:
        dc = float(H.num.coefficients[0]) / float(H.den.coefficients[0])
        if dc < 0:
            crossings.append(Crossing("phase", 0.0, float(-20.0 * np.log10(-dc)), 0.0))
    crossings.sort(key=lambda c: c.omega)
    gains = [c for c in crossings if c.kind == "gain"]
    phases = [c for c in crossings if c.kind == "phase"]
    if phases:
        best = min(phases, key=lambda c: abs(c.margin))
        gm_db, w_pc = best.margin, best.omega
    else:
        gm_db, w_pc = math.inf, math.nan
    if gains:
        best = min(gains, key=lambda c: abs(c.margin))
        pm_deg, w_gc = best.margin, best.omega
    else:
        pm_deg, w_gc = math.inf, math.nan
    sm, w_sm = stability_margin(H, w, h) if modulus_margin else (math.nan, math.nan)
    return Margins(gm_db, pm_deg, w_pc, w_gc, tuple(crossings), (lo, hi), int(w.size), resolved,
                   sm, w_sm)
