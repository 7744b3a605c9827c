"""The loop with the approximated canceller when the forward path has a dead time.

``r -> C2 -> C1a -> G0 exp(-tau s) -> y`` (the delay may sit in ``C2`` or ``G``; a delay
of ``C1`` is moved into ``C2``: the product is what acts) cannot be a python-control
``StateSpace`` loop: python-control has no dead time, and a Pade model of it would add
right-half-plane zeros that are not the plant's. The approximated loop is therefore the
delayed loop of :func:`fracapprox.closed_loop` with ``C = C2 * C1a``, the approximant as a
rational :class:`~fracapprox.FracTF`, and its step response is computed as that of any
delayed loop: the series in ``exp(-s tau)`` (exact for bounded ``t``) and, for late times
of a retarded loop, the residues of the characteristic roots
(:mod:`fracapprox.responses._delay_loop`), each with its error estimate. Its stability is
that of the quasi-polynomial ``D0 + N0 exp(-tau s)`` of ``L0a = C2 C1a G0``
(:class:`~fracapprox.exact._delay_roots.DelayStability`: the argument principle, and the
rightmost roots by Newton's method).

The approximant enters as a ratio of polynomials (``A, B, C, D`` of its realisation turned
into ``num / den``). That conversion rounds: :attr:`DelayedApproximatedLoop.polynomial_error`
measures it (the largest relative difference between the polynomial form and the
approximation's own pole-residue sum over the fit band and a decade beyond), and
:func:`delayed_approximated_loop` warns when it exceeds :data:`POLYNOMIAL_TOL`.

References
----------
R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic Press, 1963
(the exponential series of a delayed loop). J. A. C. Weideman and L. N. Trefethen,
"Parabolic and hyperbolic contours for computing the Bromwich integral", Math. Comp. 76
(2007) 1341-1356.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np

from ..approx._improper_factors import approximant_ss
from ..exact._delay_roots import DelayStability
from ..exact._fractf import FracTF, frac
from ..exceptions import AccuracyWarning, NotIntegerOrderError
from ..responses._loop import ClosedLoop, closed_loop
from ..responses._response_data import ClosedLoopResponse

__all__ = ["DelayedApproximatedLoop", "delayed_approximated_loop", "POLYNOMIAL_TOL"]

#: Largest relative difference between the approximant's polynomial form and its realisation
#: (over the band) accepted without an AccuracyWarning.
POLYNOMIAL_TOL = 1e-8


@dataclass(frozen=True)
class DelayedApproximatedLoop:
    """The delayed loop with the approximated canceller (:func:`delayed_approximated_loop`).

    Attributes
    ----------
    loop : ClosedLoop
        ``fracapprox.closed_loop(G, C2 * C1a)``: plant and controller with their delays.
    C1a : FracTF
        The approximant as a rational transfer function (no delay).
    stability : DelayStability
        Stability of the delayed loop (verdict, rightmost roots, loop type).
    polynomial_error : float
        Largest ``|C1a(jw) - a(jw)| / |a(jw)|`` over the fit band and a decade either side,
        ``a`` the approximation's own pole-residue sum (a ``StateSpace`` approximant: its
        frequency response): what turning it into ``num / den`` rounded.
    """

    loop: ClosedLoop
    C1a: FracTF
    stability: DelayStability
    polynomial_error: float

    @property
    def poles(self) -> np.ndarray:
        """The rightmost characteristic roots (``DelayStability.poles``)."""
        return np.asarray(self.stability.poles)

    @property
    def is_stable(self) -> bool:
        """The argument principle's verdict (``DelayStability.stable``)."""
        return bool(self.stability.stable)

    @property
    def unstable_poles(self) -> np.ndarray:
        return np.asarray(self.stability.unstable_poles)

    @property
    def delay(self) -> float:
        """Total loop delay ``tau`` (s)."""
        return float(self.loop.delay)

    @property
    def u_impulse(self) -> float:
        """Weight of the Dirac impulse in the step response of ``u`` at ``t = 0``.

        ``lim U(s)`` as ``s -> +inf`` (``exp(-tau s) -> 0``): ``C0(s)/s`` at infinity for an
        improper ``C0 = C2 C1a`` (an ideal PD with a biproper approximant), 0 otherwise or
        when the controller has its own delay (the impulse is then at ``t = tau_C``).
        """
        C = self.loop.C
        if C.delay or C.num.is_zero or C.relative_degree != -1:
            return 0.0
        return float(C.num.leading_coefficient / C.den.leading_coefficient)

    def step(self, t) -> ClosedLoopResponse:
        """Unit step responses ``y`` and ``u`` with their error estimates (``error_y``,
        ``error_u``); ``impulses_u`` lists the impulses of ``u`` after ``t = 0`` (a neutral
        loop passes the derivative's impulse on at every ``k tau``)."""
        return self.loop.step(t)


def _polynomial_error(approx, c1a_ss: control.StateSpace, C1a: FracTF) -> float:
    """Relative difference between ``C1a`` and the approximant over its band and a decade
    beyond: an ``Approximation``'s own pole-residue sum, else the given realisation."""
    band = getattr(approx, "band", None)
    if band is None:
        poles = np.abs(np.asarray(c1a_ss.poles()))
        poles = poles[poles > 0]
        band = (poles.min(), poles.max()) if poles.size else (1.0, 1.0)
    w = np.geomspace(band[0] / 10, band[1] * 10, 400)
    if isinstance(approx, control.StateSpace) or not callable(approx):
        ref = np.asarray(c1a_ss(1j * w), dtype=complex).ravel()
    else:  # Approximation: sum of r_i / (s - p_i) + d, no polynomial in between
        ref = np.asarray(approx(1j * w), dtype=complex).ravel()
    got = np.asarray(C1a(1j * w), dtype=complex).ravel()
    with np.errstate(all="ignore"):
        rel = np.abs(got - ref) / np.abs(ref)
    return float(np.max(rel[np.isfinite(rel)])) if np.any(np.isfinite(rel)) else float("nan")


def delayed_approximated_loop(G, C2, approx, *, form: str = "balanced"
                              ) -> DelayedApproximatedLoop:
    """The loop ``C2 * C1a * G`` with its dead time exact (module docstring).

    Parameters
    ----------
    G : FracTF
        Integer-order plant, ``G0 exp(-tau_G s)``.
    C2 : FracTF or control.TransferFunction
        Integer-order controller, possibly with its own dead time.
    approx : Approximation or control.StateSpace
        Integer-order approximant of the canceller ``C1``.
    form : str
        Realisation of the approximant turned into ``num / den``.

    Returns
    -------
    DelayedApproximatedLoop

    Warns
    -----
    AccuracyWarning
        When the polynomial form of the approximant differs from its realisation by more
        than :data:`POLYNOMIAL_TOL` (relative) over the band: the response is then that of
        a slightly different approximant (high orders over wide bands; ``polynomial_error``
        says by how much).

    Raises
    ------
    NotIntegerOrderError
        A fractional ``C2`` or ``G``.
    ImproperSystemError
        ``C2 C1a G0`` improper (an advanced-type loop: refused by
        :func:`fracapprox.closed_loop`).

    Examples
    --------
    >>> import fracapprox as fa
    >>> from fracapprox.loopfit import delayed_approximated_loop
    >>> s = fa.s
    >>> G = fa.delay(1.0) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    >>> a = fa.approximate(fa.canceller(2, 2), order=6, band=(1e-2, 1e3))
    >>> loop = delayed_approximated_loop(G, fa.pid(0.3, ki=0.2), a)
    >>> loop.is_stable, loop.stability.kind
    (True, 'retarded')
    """
    G, C2 = frac(G), frac(C2)
    for name, H in (("C2", C2), ("G", G)):
        if not H.without_delay().is_integer_order:
            raise NotIntegerOrderError(
                f"{name}: compare() needs an integer-order {name} (a delay is fine); for a "
                f"fractional one, approximate it too")
    c1a_ss = approximant_ss(approx, form=form)
    C1a = frac(control.tf(c1a_ss))
    perr = _polynomial_error(approx, c1a_ss, C1a)
    if not perr <= POLYNOMIAL_TOL:
        warnings.warn(
            f"approx: its polynomial form num/den, used in the delayed loop (python-control has "
            f"no dead time), differs from its realisation by {perr:.2g} (relative) over the "
            f"band: the approximated response is that of this rounded approximant; a lower "
            f"order or a narrower band converts better", AccuracyWarning, stacklevel=3)
    loop = closed_loop(G, C2 * C1a)
    return DelayedApproximatedLoop(loop, C1a, loop.stability, perr)
