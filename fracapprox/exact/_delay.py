"""Loops with a dead time: the delay-free loop ``L0`` and its type (retarded or neutral).

A unity-feedback loop with plant ``G = G0 exp(-tau_G s)`` and controller
``C = C0 exp(-tau_C s)`` has the loop transfer ``L = L0 exp(-tau s)`` with
``L0 = C0 G0`` (nothing cancelled) and ``tau = tau_G + tau_C``: where in the
forward path the delay sits changes ``u`` (delayed by ``tau_C``) but not the
characteristic quasi-polynomial ``D0(s) + N0(s) exp(-tau s)`` (``L0 = N0/D0``).

Its type decides everything downstream (Bellman and Cooke 1963, Ch. 3 and 12):

* **retarded**, ``L0`` strictly proper: the roots form chains with
  ``Re p ~ -(r / tau) ln |Im p|`` (``r`` the relative degree), finitely many in
  any right half-plane;
* **neutral**, ``L0`` biproper with ``c = L0(inf)`` (an ideal PD on a first-order
  plant, ``PD^mu`` with ``mu`` the plant's relative degree): the chain tends to
  ``Re s = ln|c| / tau``; ``|c| >= 1`` is unstable (or not exponentially stable)
  for every delay (Bonnet and Partington 2002);
* **advanced**, ``L0`` improper: infinitely many roots in the right half-plane,
  refused.

References
----------
R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic Press,
1963. C. Bonnet and J. R. Partington, "Analysis of fractional delay systems of
retarded and neutral type", Automatica 38 (2002) 1133-1138.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import ImproperSystemError, UnstableSystemError
from ._fractf import FracTF, frac

__all__ = ["DelayLoop", "LoopTransfer", "delay_loop", "no_delay"]


@dataclass(frozen=True)
class DelayLoop:
    """The loop ``L = L0 exp(-tau s)`` of a delayed unity-feedback loop.

    Attributes
    ----------
    L0 : FracTF
        Delay-free loop transfer ``C0 G0`` (nothing cancelled).
    tau : float
        Total loop delay (s), ``> 0``.
    kind : {"retarded", "neutral"}
        ``L0`` strictly proper or biproper.
    c : float
        ``L0(inf)`` (0 for a retarded loop): each pass around the loop scales the
        step's jump by ``-c``.
    """

    L0: FracTF
    tau: float
    kind: str
    c: float


def delay_loop(G, C=1.0, *, check_neutral: bool = True) -> DelayLoop:
    """Classify the delayed loop of plant ``G`` and controller ``C`` (module docstring).

    Parameters
    ----------
    G, C : FracTF or control.TransferFunction
        Plant and controller; at least one has a delay (``C = 1``: ``G`` is the loop).
    check_neutral : bool
        Raise for a neutral loop with ``|c| >= 1`` (default).

    Returns
    -------
    DelayLoop

    Raises
    ------
    ImproperSystemError
        ``L0`` improper: an advanced-type loop (infinitely many unstable roots).
    UnstableSystemError
        Neutral with ``|L0(inf)| >= 1`` (``check_neutral``): unstable for every delay.
    """
    G, C = frac(G), frac(C)
    tau = G.delay + C.delay
    L0 = G.without_delay() * C.without_delay()
    if L0.num.is_zero:
        return DelayLoop(L0, tau, "retarded", 0.0)
    r = L0.relative_degree
    if r < 0:
        raise ImproperSystemError(
            f"G, C: the delay-free loop C0 G0 is improper (relative degree {r}): with the dead "
            f"time the loop is of advanced type, with infinitely many roots in the right "
            f"half-plane for every delay; filter the derivative action so that C G is proper")
    if r > 0:
        return DelayLoop(L0, tau, "retarded", 0.0)
    c = float(L0.num.leading_coefficient / L0.den.leading_coefficient)
    if check_neutral and abs(c) >= 1:
        raise UnstableSystemError(
            f"G, C: the loop is of neutral type with |L0(inf)| = {abs(c):.6g} >= 1 (the "
            f"high-frequency loop gain, e.g. kd times the plant's high-frequency gain): a chain "
            f"of roots tends to Re s = ln|c|/tau >= 0, so the loop is unstable (or not "
            f"exponentially stable) for every delay. Lower the derivative gain below "
            f"{abs(1 / c) if c else 0:.6g} times its value or filter the derivative "
            f"(Bonnet and Partington, Automatica 38 (2002) 1133-1138)")
    return DelayLoop(L0, tau, "neutral", c)


def no_delay(H: FracTF, name: str, what: str) -> FracTF:
    """``H`` itself when it has no dead time; otherwise a ``ValueError`` that names ``what``.

    For the computations that take only rational systems (approximation,
    realisation, cancellers): the delay would otherwise be dropped silently.
    """
    if H.delay:
        raise ValueError(
            f"{name}: has the dead time exp(-{H.delay!r} s), which {what} does not take (it "
            f"would be dropped silently); pass {name}.without_delay() and keep the delay apart "
            f"(fracapprox.closed_loop, step, stability and margins take it exactly)")
    return H


@dataclass(frozen=True)
class LoopTransfer:
    """One closed-loop transfer of a delayed loop: ``A(s) exp(-a s) / (1 + L0(s) exp(-tau s))``.

    What :func:`fracapprox.gang_of_four` returns for a loop with a dead time (``S``:
    ``A = 1``; ``PS``: ``G0``, ``a = tau_G``; ``CS``: ``C0``, ``a = tau_C``; ``T``: ``L0``,
    ``a = tau``): not a :class:`FracTF` (its poles are the infinitely many roots of a
    quasi-polynomial), but exact to evaluate (callable, ``fa.frd``) and accepted by
    :func:`fracapprox.step`, :func:`fracapprox.impulse`,
    :func:`fracapprox.forced_response` and :func:`fracapprox.stability`.

    Attributes
    ----------
    A : FracTF
        Rational numerator (no delay).
    a : float
        Its dead time, ``0 <= a <= loop.tau``.
    loop : DelayLoop
        ``L0`` and ``tau``.
    name : str
        ``"S"``, ``"PS"``, ``"CS"`` or ``"T"`` (with a ``-`` when negated).

    Examples
    --------
    >>> import fracapprox as fa
    >>> S, PS, CS, T = fa.gang_of_four(fa.delay(1.0) / (fa.s + 1), 1 + 1 / fa.s)
    >>> abs(complex(S(1j)) + complex(T(1j)) - 1) < 1e-15
    True
    """

    A: FracTF
    a: float
    loop: DelayLoop
    name: str = ""

    def __call__(self, s):
        """Exact value at complex ``s`` (vectorised), without overflow left of the axis."""
        s_arr = np.asarray(s, dtype=complex)
        L0, tau = self.loop.L0, self.loop.tau
        with np.errstate(all="ignore"):
            left = s_arr.real < 0
            sl = np.where(left, s_arr, 0)
            sr = np.where(left, 0, s_arr)
            av, lv = self.A.without_delay()(s_arr), L0(s_arr)
            right = av * np.exp(-self.a * sr) / (1 + lv * np.exp(-tau * sr))
            leftv = av * np.exp((tau - self.a) * sl) / (np.exp(tau * sl) + lv)
            out = np.where(left, leftv, right)
        return out[()] if out.ndim == 0 else out

    def __neg__(self) -> LoopTransfer:
        name = self.name[1:] if self.name.startswith("-") else "-" + self.name
        return LoopTransfer(-self.A, self.a, self.loop, name)

    @property
    def num(self):
        """``A``'s numerator (``.num.is_zero``: the zero transfer)."""
        return self.A.num

    @property
    def relative_degree(self):
        """That of ``A`` (``1 + L0 exp(-tau s)`` tends to 1 in ``Re s >= 0``, retarded)."""
        return self.A.relative_degree

    def __repr__(self) -> str:
        return (f"LoopTransfer({self.name or 'X'} = {self.A!r} exp(-{self.a!r} s) / "
                f"(1 + L0 exp(-{self.loop.tau!r} s)))")
