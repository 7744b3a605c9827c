"""The loop fit's public entry point, :func:`fit_in_loop`, and its immutable result.

``fit_in_loop(C1, G, C2, order)`` is the loop-weighted fit of
:func:`fracapprox.loopfit._loop_fit.loop_weighted_fit` (frequency-domain rounds on the
certified bound, then the time-domain polish) with the arguments checked once and the
approximation returned together with its certificate, in a frozen :class:`LoopFit`.
:func:`approximate` is the package's ``fracapprox.approximate``: the band fits and term-wise
models of :func:`fracapprox.approximate`, plus, for one release, the deprecated
``loop=(G, C2)`` path, which calls :func:`fit_in_loop`. It lives in this layer because it
reaches the loop fit; the band-fit layer below it does not.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

from .._shared.checks import check_band, check_order
from ..approx._api import approximate as band_approximate
from ..approx._result import Approximation, LoopFitError
from ._loop_fit import loop_weighted_fit
from ._loop_weight import DEFAULT_U_T_MIN, LoopErrorBound

__all__ = ["LoopFit", "FitProgress", "fit_in_loop", "approximate", "LOOP_OPTION_NAMES",
           "fit_in_loop_options"]

#: ``progress=True``: each frequency-domain round is printed, polish steps at most this
#: often (s).
PRINT_EVERY_S = 2.0


@dataclass(frozen=True)
class FitProgress:
    """One progress report of :func:`fit_in_loop`.

    Attributes
    ----------
    stage : {"frequency fit", "polish"}
        The frequency-domain rounds or the time-domain polish.
    done, total : int
        Rounds (steps) done and the most there can be (the polish usually stops earlier).
    value : float
        The round's certified bound, or the polish's sampled error after the step.
    elapsed_s : float
        Seconds since the fit started.
    """

    stage: str
    done: int
    total: int
    value: float
    elapsed_s: float


@dataclass(frozen=True)
class LoopFit:
    """Result of :func:`fit_in_loop`: the approximation and its certified bound.

    Attributes
    ----------
    approximation : Approximation
        The stable, minimum-phase model of ``C1`` (``method="loop"``); its ``.error`` is a
        :class:`~fracapprox.LoopFitError`, its ``.info`` the fit's record (rounds,
        polish, times).
    bound : LoopErrorBound
        The certified bound on the closed loop's step errors with this model
        (:func:`fracapprox.step_error_bound`).
    outputs : tuple of str
        The outputs whose errors the fit minimised.
    horizon : float or None
        The errors were judged over ``[0, horizon]`` (s); None: all ``t``.
    u_t_min : float
        Start of the window over which ``u`` is judged (s).
    """

    approximation: Approximation
    bound: LoopErrorBound
    outputs: tuple[str, ...]
    horizon: float | None
    u_t_min: float

    @property
    def bound_y(self) -> float:
        """Certified bound on ``sup_t |y_a - y|`` (over ``[0, horizon]``)."""
        return float(self.bound.y)

    @property
    def bound_u(self) -> float:
        """Bound on ``sup |u_a - u|`` for ``t >= u_t_min`` (``inf`` where none holds)."""
        return float(self.bound.u)

    @property
    def polish(self) -> dict | None:
        """The polish's record (``info["polish"]``): errors, steps, why it stopped."""
        return self.approximation.info.get("polish")


def _reporter(progress) -> Callable | None:
    """``progress=`` as a ``(stage, done, total, value)`` callback, or None."""
    if progress is None or progress is False:
        return None
    t0 = time.perf_counter()
    if progress is True:
        last = {"stage": None, "at": -math.inf}

        def show(p: FitProgress) -> None:
            # every round; polish steps at most once per PRINT_EVERY_S seconds
            if (p.stage == "polish" and last["stage"] == "polish"
                    and p.elapsed_s - last["at"] < PRINT_EVERY_S):
                return
            last.update(stage=p.stage, at=p.elapsed_s)
            what = "bound" if p.stage == "frequency fit" else "sampled error"
            print(f"fit_in_loop: {p.stage} {p.done}/{p.total}, {what} {p.value:.3g} "
                  f"({p.elapsed_s:.1f} s)", file=sys.stderr, flush=True)
        sink = show
    elif callable(progress):
        sink = progress
    else:
        raise TypeError(f"progress must be None, True/False or a callable taking a "
                        f"FitProgress, got {progress!r}")
    return lambda stage, done, total, value: sink(
        FitProgress(stage, int(done), int(total), float(value), time.perf_counter() - t0))


def fit_in_loop(C1, G, C2, order: int, *, outputs=("y", "u"), horizon: float | None = None,
                u_t_min: float | None = DEFAULT_U_T_MIN, norm: str = "auto",
                target: float | None = None, polish="auto", progress=None,
                polish_iterations: int = 300, band=None, vf_iterations: int = 10,
                lawson_iterations: int = 40, widen: float = 3.0) -> LoopFit:
    """Loop-weighted, stable, minimum-phase approximation of the canceller ``C1``.

    Fits ``C1`` for the loop ``r -> C2 -> C1 -> G -> y``: the largest certified bound on
    the closed loop's step errors of ``outputs`` is minimised (frequency-domain rounds of
    vector fitting and a second-order-cone residue programme, minimum phase and stable by
    construction), then, with an integer-order ``G`` and ``C2``, the simulated step errors
    are polished in time (sequential quadratic programming with exact derivatives). The
    method, its parameters and its limits: ``docs/loop-weighted-fits.md`` of the
    repository and :mod:`fracapprox.loopfit._loop_fit`.

    Parameters
    ----------
    C1 : FracTF
        The exact canceller (analytic and zero-free in the right half-plane).
    G, C2 : FracTF or control.TransferFunction
        Plant and controller; either may have a dead time ``exp(-tau s)``, kept exact in
        the weights and the certified bound; the time-domain polish is then skipped
        (``info["polish"]["skipped"]``), and a delay in ``C2`` needs ``outputs=("y",)``
        (``u`` has no bound there).
    order : int
        Number of states of the model.
    outputs : tuple of {"y", "u"}
        Outputs whose errors are minimised (``("y",)`` for the output alone).
    horizon : float, optional
        Judge the errors over ``0 <= t <= horizon`` (s); default all ``t``.
    u_t_min : float, optional
        ``u`` is judged for ``t >= u_t_min`` (s); default the loop's own
        ``U_T_MIN_CROSSOVER / wc``, as in :func:`fracapprox.compare`.
    norm : {"auto", "minimax", "l1"}
        Weighted minimax or weighted L1 of the relative error in the frequency-domain
        rounds; ``"auto"`` fits both and keeps the smaller certified bound.
    target : float, optional
        Stop the rounds (and the polish) once the error is ``<= target``.
    polish : {"auto", True, False}
        Polish in time (``"auto"``: when ``G`` and ``C2`` are integer-order).
    progress : None, bool or callable
        ``True`` prints to stderr each frequency-domain round and a polish step every
        ``PRINT_EVERY_S`` seconds; a callable receives a :class:`FitProgress` after each
        round and each step.
    polish_iterations : int
        Most steps of the polish (default 300; it usually stops earlier).
    band, vf_iterations, lawson_iterations, widen
        Band of the reported band error and of the initial poles, and the pole
        relocation's parameters (as ``fracapprox.approximate(method="optimal")``).

    Returns
    -------
    LoopFit
        Frozen: ``.approximation``, ``.bound`` (``.bound_y``, ``.bound_u``), ``.outputs``,
        ``.horizon``, ``.u_t_min``, ``.polish``.

    Raises
    ------
    ValueError
        Bad ``order``, ``outputs``, ``norm``, ``horizon``, ``u_t_min``, ``target`` or
        ``polish``; an unstable exact loop; no stable minimum-phase iterate.
    TypeError
        ``C1`` not a FracTF, ``G``/``C2`` not systems, ``progress`` not callable.

    References
    ----------
    B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by
    vector fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999.
    F. Merrikh-Bayat, F. Bayat, "Method for undershoot-less control of non-minimum phase
    plants based on partial cancellation of the non-minimum phase zero: application to
    flexible-link robots" (the canceller ``C1``).
    J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer, 2006
    (sequential quadratic programming, trust regions).

    Examples
    --------
    >>> import fracapprox as fa
    >>> G = fa.plants.example1()
    >>> C2 = fa.pid(0.1, kd=0.5)
    >>> C1 = fa.partial_cancel(G, 20)[0]
    >>> fit = fa.fit_in_loop(C1, G, C2, 4, outputs=("y",), horizon=40.0, polish=False)
    >>> fit.approximation.order, fit.approximation.is_minimum_phase
    (4, True)
    >>> fit.bound_y < 1e-3
    True
    """
    from ..exact._delay import no_delay
    from ..exact._fractf import FracTF

    if isinstance(C1, FracTF):  # the canceller is what the rational model replaces
        no_delay(C1, "C1", "fit_in_loop (C1 is approximated by a rational model)")
    if not isinstance(C1, FracTF):
        raise TypeError(f"C1 must be the exact canceller as a FracTF, got "
                        f"{type(C1).__name__}")
    report = _reporter(progress)
    if band is not None:
        band = check_band(band)
    widen = float(widen)
    if not (math.isfinite(widen) and widen >= 1.0):
        raise ValueError(f"widen must be a finite number >= 1, got {widen!r}")
    a = loop_weighted_fit(C1, order, (G, C2), outputs=outputs, u_t_min=u_t_min, norm=norm,
                          horizon=horizon, target=target, polish=polish,
                          polish_iterations=check_order(polish_iterations,
                                                        "polish_iterations", 1),
                          band=band, vf_iterations=check_order(vf_iterations,
                                                               "vf_iterations", 0),
                          lawson_iterations=check_order(lawson_iterations,
                                                        "lawson_iterations", 0),
                          widen=widen, progress=report)
    err = a.error
    assert isinstance(err, LoopFitError) and err.bound is not None
    return LoopFit(approximation=a, bound=err.bound, outputs=tuple(a.info["outputs"]),
                   horizon=a.info["horizon"], u_t_min=float(a.info["u_t_min"]))


#: Options of the deprecated ``approximate(..., loop=...)`` path and their defaults.
_LOOP_OPTIONS = {"outputs": ("y", "u"), "u_t_min": DEFAULT_U_T_MIN, "loop_norm": "auto",
                 "loop_target": None, "loop_polish": "auto", "horizon": None,
                 "polish_iterations": None}
#: The deprecated path's names of :func:`fit_in_loop`'s options.
LOOP_OPTION_NAMES = {"loop_norm": "norm", "loop_target": "target", "loop_polish": "polish"}


def fit_in_loop_options(options: dict) -> dict:
    """``options`` under :func:`fit_in_loop`'s names (``loop_norm`` -> ``norm``, ...); a
    ``polish_iterations`` of None (the deprecated path's "default") is left out."""
    return {LOOP_OPTION_NAMES.get(k, k): v for k, v in options.items()
            if not (k == "polish_iterations" and v is None)}


def approximate(H, method: str = "optimal", order: int | None = None, band=None, *,
                loop=None, **options) -> Approximation:
    """Integer-order approximation of ``H``: :func:`fracapprox.approximate`.

    The band fits and term-wise Oustaloup models take every option of
    :func:`fracapprox.approximate`. ``loop=(G, C2)`` (deprecated: use
    :func:`fracapprox.fit_in_loop`) returns ``fit_in_loop(H, G, C2, order, ...)
    .approximation``, with ``outputs``, ``u_t_min``, ``horizon``, ``loop_norm`` (``norm``),
    ``loop_target`` (``target``), ``loop_polish`` (``polish``) and ``polish_iterations``;
    these options without ``loop=`` are refused.

    Examples
    --------
    >>> import fracapprox as fa
    >>> C1 = fa.partial_cancel(fa.plants.example1(), 20)[0]
    >>> a = fa.approximate(C1, order=8, band=(1e-2, 1e3))
    >>> a.order, a.error.max_db < 0.1
    (8, True)

    References
    ----------
    B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by
    vector fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999.
    Y. Nakatsukasa, L. N. Trefethen, "An algorithm for real and complex rational minimax
    approximation", SIAM J. Sci. Comput. 42(5):A3157-A3179, 2020.
    A. Oustaloup, F. Levron, B. Mathieu, F. M. Nanot, "Frequency-band complex noninteger
    differentiator: characterization and synthesis", IEEE Trans. Circuits Syst. I
    47(1):25-39, 2000.
    """
    loop_opts = {k: options.pop(k) for k in list(options) if k in _LOOP_OPTIONS}
    if loop is None:
        used = [k for k, v in loop_opts.items()
                if not (v is _LOOP_OPTIONS[k] or v == _LOOP_OPTIONS[k])]
        if used:
            raise ValueError(f"{', '.join(used)}: options of loop-weighted fits; use "
                             f"fracapprox.fit_in_loop(C1, G, C2, order, ...) (or pass "
                             f"loop=(G, C2)) or drop them")
        # the band fit's warnings are re-issued here so that they name the caller's line
        # (one frame more than the band fit's own stacklevel counts)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = band_approximate(H, method, order, band, **options)
        for w in caught:
            warnings.warn(w.message, w.category, stacklevel=2)
        return result
    warnings.warn("approximate(..., loop=(G, C2)) is deprecated: use "
                  "fracapprox.fit_in_loop(C1, G, C2, order, ...), which returns the "
                  "approximation with its certified bound", DeprecationWarning, stacklevel=2)
    bad = [k for k in options if k not in ("vf_iterations", "lawson_iterations", "widen")]
    if method != "optimal" or bad:
        raise ValueError(
            f"loop=(G, C2): loop-weighted fits use method='optimal' and set their own "
            f"grid, weight and constraints (always minimum phase); got method={method!r}"
            + (f" and {', '.join(bad)}" if bad else "") + "; drop them or drop loop=")
    try:
        G, C2 = loop
    except (TypeError, ValueError):
        raise TypeError(f"loop must be a pair (G, C2) of plant and controller, got "
                        f"{loop!r}") from None
    kw = fit_in_loop_options({**loop_opts, **options})  # missing: fit_in_loop's defaults
    return fit_in_loop(H, G, C2, 11 if order is None else order, band=band,
                       **kw).approximation
