"""Fractional-order transfer functions with exact rational exponents.

``FracTF(num, den)`` is a SISO transfer function ``N(s)/D(s)`` whose numerator
and denominator are :class:`~fracapprox.FracPoly` pseudo-polynomials
(sums of ``c * s**a`` with real ``c`` and exact rational ``a``; principal
branch ``s**a = exp(a log s)``). It is immutable and callable, combines with
numbers, other ``FracTF`` and integer-order ``control.TransferFunction``
through ``+ - * /`` and integer powers, and converts back to python-control
when every exponent is an integer.

A dead time ``exp(-tau s)`` is a factor of the transfer function
(``FracTF(num, den, delay=tau)``, :func:`delay`): ``N(s)/D(s) exp(-tau s)``.
Products add delays; a sum needs equal delays (the common factor); a
reciprocal or a negative power of a delayed system would be a prediction
``exp(+tau s)`` and is refused; its exact frequency response carries the phase
``-omega tau``.

Arithmetic is exact in the exponents and does not cancel common factors
(``(s+1)/(s+1)`` stays as written): poles are the roots of the denominator
as built, which is the internal-stability view of an interconnection.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from fractions import Fraction

import numpy as np

from .._shared.checks import check_delay
from ..exceptions import NotIntegerOrderError, ZeroDenominatorError
from ._exponent import exponent
from ._fracpoly import FracPoly
from ._freqresp import FrequencyResponse

__all__ = ["FracTF", "FrequencyResponse", "frac", "s", "delay"]


def _as_poly(x, name: str, exponent_tol: float | None) -> FracPoly:
    if isinstance(x, FracPoly):
        return x
    if isinstance(x, Mapping):
        return FracPoly(x, exponent_tol=exponent_tol, name=name)
    if isinstance(x, numbers.Number) and not isinstance(x, (bool, np.bool_)):
        return FracPoly({0: x}, name=name)  # names num/den in errors (NaN, inf, complex)
    if isinstance(x, (list, tuple, np.ndarray)):
        arr = np.asarray(x)
        if arr.ndim == 1 and arr.size and all(
            isinstance(v, numbers.Number) for v in arr.tolist()
        ):
            return FracPoly.from_coefficients(arr, name=name)
        return FracPoly(x, exponent_tol=exponent_tol, name=name)
    raise TypeError(
        f"{name}: expected a number, a coefficient list (descending powers), a mapping "
        f"exponent -> coefficient, or a FracPoly; got {type(x).__name__}"
    )


class FracTF:
    """SISO fractional-order transfer function ``N(s)/D(s)``.

    Parameters
    ----------
    num, den : number, sequence, mapping or FracPoly
        A sequence of numbers is an integer-order polynomial in descending
        powers (as in ``control.tf``); a mapping is ``{exponent: coefficient}``
        with exponents given exactly (``Fraction``, ``int``, ``"1/20"``, or a
        short decimal float such as ``0.05``); a sequence of pairs is
        ``(coefficient, exponent)``.
    exponent_tol : float, optional
        Tolerance for float exponents that are not short decimals (see
        :func:`fracapprox.exponent`); by default such exponents are rejected.
    delay : float, optional
        Dead time ``tau >= 0`` in seconds: the system is ``N(s)/D(s) exp(-tau s)``
        (default 0, no delay).

    Examples
    --------
    >>> from fracapprox import s, FracTF
    >>> from fractions import Fraction
    >>> H = 1 / (s**Fraction(1, 2) + 1)
    >>> G = FracTF({Fraction(1, 2): 2.0, 0: 1.0}, [1, 1])   # (2 s^0.5 + 1)/(s + 1)
    >>> P = FracTF(1, [1, 1], delay=0.5)                     # exp(-0.5 s)/(s + 1)
    >>> P.delay
    0.5
    """

    __slots__ = ("_num", "_den", "_delay")
    __array_ufunc__ = None  # let numpy scalars defer to our reflected operators

    def __init__(self, num=1.0, den=1.0, *, exponent_tol: float | None = None,
                 delay: float = 0.0):
        self._num = _as_poly(num, "num", exponent_tol)
        self._den = _as_poly(den, "den", exponent_tol)
        self._delay = check_delay(delay)
        if self._den.is_zero:
            raise ZeroDenominatorError("den: the denominator of a FracTF must not be zero")

    @classmethod
    def _make(cls, num: FracPoly, den: FracPoly, delay: float = 0.0) -> FracTF:
        obj = cls.__new__(cls)
        obj._num, obj._den, obj._delay = num, den, delay
        if den.is_zero:
            raise ZeroDenominatorError("division by a zero transfer function")
        return obj

    @property
    def delay(self) -> float:
        """Dead time ``tau`` in seconds (``N(s)/D(s) exp(-tau s)``; 0 without delay)."""
        return self._delay

    @property
    def has_delay(self) -> bool:
        return self._delay > 0

    def without_delay(self) -> FracTF:
        """The rational part ``N(s)/D(s)`` (this system with its dead time removed)."""
        return self if self._delay == 0 else FracTF._make(self._num, self._den)

    def with_delay(self, tau: float) -> FracTF:
        """The same ``N(s)/D(s)`` with the dead time ``tau`` (replacing the present one)."""
        return FracTF._make(self._num, self._den, check_delay(tau))

    # ------------------------------------------------------------- conversion
    @classmethod
    def from_control(cls, tf) -> FracTF:
        """Convert a SISO continuous-time ``control.TransferFunction`` (or ``StateSpace``)."""
        import control

        if isinstance(tf, control.StateSpace):
            tf = control.ss2tf(tf)
        if not isinstance(tf, control.TransferFunction):
            raise TypeError(f"tf: expected a control.TransferFunction, got {type(tf).__name__}")
        if tf.ninputs != 1 or tf.noutputs != 1:
            raise ValueError(
                f"tf: only SISO systems are supported, got {tf.noutputs}x{tf.ninputs}"
            )
        if tf.dt not in (0, None):
            raise ValueError(f"tf: only continuous-time systems are supported, got dt={tf.dt}")
        num = np.asarray(tf.num[0][0], dtype=float)
        den = np.asarray(tf.den[0][0], dtype=float)
        return cls(
            FracPoly.from_coefficients(num, "tf.num"), FracPoly.from_coefficients(den, "tf.den")
        )

    def to_control(self):
        """Convert to ``control.TransferFunction``; every exponent must be an integer.

        Negative integer exponents are cleared by multiplying numerator and
        denominator by the same power of ``s``.

        Raises
        ------
        NotIntegerOrderError
            If any exponent is fractional (approximate it first with
            :func:`fracapprox.approximate`).
        ValueError
            If the system has a dead time: python-control's ``TransferFunction`` has
            no delay (only the rational ``control.pade`` approximation, whose
            right-half-plane zeros are not the plant's).
        """
        import control

        if self._delay:
            raise ValueError(
                f"this FracTF has the dead time exp(-{self._delay!r} s), which "
                f"control.TransferFunction cannot represent; convert .without_delay() and "
                f"keep the delay apart (fracapprox's step, stability and margins take the "
                f"delayed system exactly), or, knowingly, multiply by a rational "
                f"control.pade({self._delay!r}, n) model (its right-half-plane zeros are not "
                f"the plant's)")

        if not self.is_integer_order:
            bad = sorted({e for e in self.exponents if e.denominator != 1})
            raise NotIntegerOrderError(
                f"this FracTF has fractional exponents {[str(e) for e in bad]}; approximate it "
                f"first with fracapprox.approximate(...) to get an integer-order model"
            )
        low = min(self._num.lowest if not self._num.is_zero else 0, self._den.lowest)
        shift = -low if low < 0 else 0
        num = self._num.shift(shift)
        den = self._den.shift(shift)
        return control.tf(num.descending("num"), den.descending("den"))

    # ------------------------------------------------------------------ access
    @property
    def num(self) -> FracPoly:
        """Numerator pseudo-polynomial."""
        return self._num

    @property
    def den(self) -> FracPoly:
        """Denominator pseudo-polynomial."""
        return self._den

    @property
    def exponents(self) -> tuple[Fraction, ...]:
        """All exponents of numerator and denominator, sorted, distinct."""
        return tuple(sorted(set(self._num.exponents) | set(self._den.exponents)))

    @property
    def is_integer_order(self) -> bool:
        return self._num.is_integer_order and self._den.is_integer_order

    @property
    def commensurate_order(self) -> Fraction:
        """Largest ``q`` such that every exponent is an integer multiple of ``q`` (exact).

        ``q = gcd(numerators) / lcm(denominators)`` over the non-zero exponents;
        1 for a constant.
        """
        return commensurate_order(self.exponents)

    @property
    def is_proper(self) -> bool:
        """``deg N <= deg D`` (largest exponents)."""
        return self._num.is_zero or self._num.degree <= self._den.degree

    @property
    def is_strictly_proper(self) -> bool:
        return self._num.is_zero or self._num.degree < self._den.degree

    @property
    def relative_degree(self) -> Fraction:
        """``deg D - deg N`` (exact; negative for an improper system)."""
        if self._num.is_zero:
            raise ValueError("the zero transfer function has no relative degree")
        return self._den.degree - self._num.degree

    # -------------------------------------------------------------- evaluation
    def __call__(self, s):
        """Evaluate ``N(s)/D(s)`` at complex ``s`` (scalar or array, vectorised)."""
        try:
            s_arr = np.asarray(s, dtype=complex)
        except (TypeError, ValueError):
            raise TypeError(f"s: expected complex numbers (scalar or array), got {s!r}") from None
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self._num._evaluate(s_arr) / self._den._evaluate(s_arr)
            if self._delay:
                out = out * np.exp(-self._delay * s_arr)
        return out[()] if out.ndim == 0 else out

    def frequency_response(self, omega) -> FrequencyResponse:
        """Exact frequency response ``H(j omega)``.

        Parameters
        ----------
        omega : array_like
            Angular frequencies in rad/s (finite, >= 0).

        Returns
        -------
        FrequencyResponse
            With ``.magnitude``, ``.phase`` (degrees, unwrapped), ``.response``.
        """
        try:
            w = np.atleast_1d(np.asarray(omega, dtype=float))
        except (TypeError, ValueError):
            raise TypeError(
                f"omega: expected real frequencies in rad/s (1-D array), got {omega!r}"
            ) from None
        if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ValueError("omega: frequencies must be a 1-D array of finite values >= 0")
        return FrequencyResponse(omega=w, response=np.atleast_1d(self(1j * w)), delay=self._delay)

    # -------------------------------------------------------------- arithmetic
    @staticmethod
    def _coerce(other) -> FracTF | None:
        if isinstance(other, FracTF):
            return other
        if isinstance(other, numbers.Number) and not isinstance(other, (bool, np.bool_)):
            if isinstance(other, numbers.Complex) and not isinstance(other, numbers.Real):
                raise TypeError(f"FracTF coefficients must be real, got {other!r}")
            if not np.isfinite(float(other)):
                raise ValueError(
                    f"operand: a number combined with a FracTF must be finite, got {other!r}"
                )
            return FracTF._make(FracPoly.constant(other) if other != 0 else FracPoly(),
                                FracPoly.constant(1.0))
        try:
            import control
        except ImportError:  # pragma: no cover
            return None
        if isinstance(other, (control.TransferFunction, control.StateSpace)):
            return FracTF.from_control(other)
        return None

    def __add__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        if self._delay != o._delay:
            if o._num.is_zero:
                return self
            if self._num.is_zero:
                return o
            raise ValueError(
                f"operand: a sum of systems with different dead times ({self._delay!r} s and "
                f"{o._delay!r} s) is not a FracTF with one delay; factor the common delay out "
                f"(add the rational parts .without_delay() and multiply by fracapprox.delay), "
                f"or keep the branches apart")
        d = self._delay
        if self._den.same_as(o._den):
            return FracTF._make(self._num + o._num, self._den, d)
        return FracTF._make(self._num * o._den + o._num * self._den, self._den * o._den, d)

    __radd__ = __add__

    def __neg__(self) -> FracTF:
        return FracTF._make(-self._num, self._den, self._delay)

    def __pos__(self) -> FracTF:
        return self

    def __sub__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return self + (-o)

    def __rsub__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return o + (-self)

    def __mul__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        d = self._delay + o._delay  # products add dead times
        one = FracPoly.constant(1.0)
        if len(o._num) == 1 and o._num.exponents[0] == 0 and o._den.same_as(one):
            return FracTF._make(self._num * float(o._num.coefficients[0]), self._den, d)
        if o._den.same_as(one):
            return FracTF._make(self._num * o._num, self._den, d)
        if self._den.same_as(one):
            return FracTF._make(self._num * o._num, o._den, d)
        return FracTF._make(self._num * o._num, self._den * o._den, d)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if isinstance(other, numbers.Real) and not isinstance(other, (bool, np.bool_)):
            if other == 0:
                raise ZeroDenominatorError("division of a FracTF by zero")
            return FracTF._make(self._num * (1.0 / float(other)), self._den, self._delay)
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        if o._delay and o._delay <= self._delay:  # exp(-a s)/exp(-b s) = exp(-(a - b) s)
            return self.with_delay(self._delay - o._delay) * o.without_delay().reciprocal()
        return self * o.reciprocal()

    def __rtruediv__(self, other):
        o = self._coerce(other)
        if o is None:
            return NotImplemented
        return o * self.reciprocal()

    def reciprocal(self) -> FracTF:
        """``D(s)/N(s)``."""
        if self._num.is_zero:
            raise ZeroDenominatorError("cannot invert the zero transfer function")
        if self._delay:
            raise ValueError(
                f"cannot invert a system with the dead time exp(-{self._delay!r} s): its "
                f"inverse exp(+{self._delay!r} s) is a prediction (not causal); invert "
                f".without_delay(), or for a closed loop use fracapprox.closed_loop(G, C), "
                f"which keeps the delayed loop exact")
        return FracTF._make(self._den, self._num)

    def __pow__(self, n):
        if not isinstance(n, (numbers.Integral, bool, np.bool_)) and isinstance(n, numbers.Real):
            a = exponent(n)
            if a.denominator == 1:  # 2.0 or Fraction(2): the integer power, for any FracTF
                n = int(a)
        if isinstance(n, numbers.Integral) and not isinstance(n, (bool, np.bool_)):
            n = int(n)
            if n >= 0:
                return FracTF._make(self._num**n, self._den**n, self._delay * n)
            return self.reciprocal() ** (-n)
        mono = self._monomial() if not self._delay else None
        if mono is not None:
            c, e = mono
            a = exponent(n)
            return FracTF._make(FracPoly({e * a: c ** float(a)}), FracPoly.constant(1.0))
        raise TypeError(
            f"only integer powers of a FracTF are defined (got {n!r}); fractional powers "
            f"are defined for monomials c*s**e with c > 0 and 0 < e <= 1, e.g. "
            f"s**Fraction(1, 20) or (s/8.2057)**Fraction(1, 20)"
        )

    def _monomial(self) -> tuple[float, Fraction] | None:
        """``(c, e)`` when this is ``c s**e`` with ``c > 0`` and ``0 < e <= 1``, else None.

        Only then is ``(c s**e)**a == c**a s**(e a)`` on the principal branch.
        """
        if len(self._num) != 1 or len(self._den) != 1 or self._den.exponents[0] != 0:
            return None
        e = self._num.exponents[0]
        c = float(self._num.coefficients[0]) / float(self._den.coefficients[0])
        if c > 0 and 0 < e <= 1:
            return c, e
        return None

    def is_pure_s(self) -> bool:
        """True when this is exactly the Laplace variable ``s``."""
        return (not self._delay and self._num.same_as(FracPoly({1: 1.0}))
                and self._den.same_as(FracPoly.constant(1.0)))

    def normalized(self) -> FracTF:
        """Same transfer function with the denominator's leading coefficient scaled to 1."""
        lead = self._den.leading_coefficient
        return FracTF._make(self._num * (1.0 / lead), self._den * (1.0 / lead), self._delay)

    # --------------------------------------------------------------- printing
    def __str__(self) -> str:
        n = self._num.to_str()
        d = self._den.to_str()
        e = f" exp(-{self._delay!r} s)" if self._delay else ""  # the dead time, exactly
        if d == "1":
            return f"\n  {e.strip() if e and n == '1' else n + e}\n"
        width = max(len(n), len(d))
        return f"\n  {n.center(width)}\n  {'-' * width}{e}\n  {d.center(width)}\n"

    def __repr__(self) -> str:
        e = f", delay={self._delay!r}" if self._delay else ""
        return f"FracTF({self._num.to_str()!r} / {self._den.to_str()!r}{e})"

    def _repr_latex_(self) -> str:  # pragma: no cover - notebook display
        e = f"\\,e^{{-{self._delay!r} s}}" if self._delay else ""
        return f"$$\\frac{{{self._num.to_str()}}}{{{self._den.to_str()}}}{e}$$"


def commensurate_order(exps) -> Fraction:
    """Largest ``q`` with every exponent in ``exps`` an integer multiple of ``q``."""
    nz = [exponent(e) for e in exps if e != 0]
    if not nz:
        return Fraction(1)
    num = math.gcd(*(e.numerator for e in nz))
    den = math.lcm(*(e.denominator for e in nz))
    return Fraction(num, den)


def frac(sys, delay: float = 0.0) -> FracTF:
    """Convert a number, ``control.TransferFunction``/``StateSpace`` or ``FracTF`` to ``FracTF``.

    ``delay`` multiplies the result by the dead time ``exp(-delay s)`` (added to a
    ``FracTF``'s own delay; python-control systems carry none).
    """
    out = FracTF._coerce(sys)
    if out is None:
        raise TypeError(
            f"sys: cannot convert {type(sys).__name__} to FracTF; expected a number, "
            f"a control.TransferFunction or a FracTF"
        )
    tau = check_delay(delay)
    return out.with_delay(out._delay + tau) if tau else out


def delay(tau: float) -> FracTF:
    """The pure dead time ``exp(-tau s)`` as a :class:`FracTF` (exact, no Pade model).

    Parameters
    ----------
    tau : float
        Dead time in seconds, finite and ``>= 0``.

    Returns
    -------
    FracTF
        ``1 exp(-tau s)``; multiply it into a plant or controller (products add
        dead times). Its frequency response is ``exp(-j omega tau)`` exactly.

    References
    ----------
    R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic
    Press, 1963 (systems with a dead time; their characteristic quasi-polynomials).

    Examples
    --------
    >>> import fracapprox as fa
    >>> G = fa.delay(1.0) / (fa.s + 1)      # FOPDT exp(-s)/(s + 1)
    >>> G.delay
    1.0
    >>> fa.closed_loop(G, 1 + 1 / fa.s).stability.stable     # exact, no Pade model
    True
    """
    return FracTF._make(FracPoly.constant(1.0), FracPoly.constant(1.0), check_delay(tau))


#: The Laplace variable as a FracTF: ``s**Fraction(1, 20)``, ``1/(s+1)`` etc.
s = FracTF._make(FracPoly({1: 1.0}), FracPoly.constant(1.0))
