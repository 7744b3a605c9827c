"""Pseudo-polynomials: finite sums of terms ``c * s**a`` with exact rational ``a``.

:class:`FracPoly` is the building block of :class:`fracapprox.FracTF`. It is
immutable, keeps its exponents as :class:`fractions.Fraction` (ascending,
distinct) and its coefficients as real float64, and evaluates vectorised on
complex arrays with the principal branch ``s**a = exp(a log s)``.

Evaluation method
-----------------
Terms are grouped by the fractional part ``f`` of their exponent; each group
is an ordinary polynomial in ``s`` evaluated by Horner's rule (backward
stable), multiplied by ``s**f`` (``|f| < 1``, so ``exp(f log s)`` loses no
more than a few ulps) and by one common integer power ``s**m``. This keeps
full relative accuracy over many decades of ``|s|`` even for the paper's
Example 2 plant, whose coefficients reach 1e15, where the naive
``sum(c * exp(a log s))`` loses up to ``|a log s|`` ulps per term.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping
from fractions import Fraction

import numpy as np

from ._exponent import exponent

__all__ = ["FracPoly", "MAX_EXPONENT"]

#: Largest ``|a|`` of a term ``c s**a`` (also bounds the degree of products and powers).
#: ``|s|**1000`` overflows float64 above ``|s| = 2.04`` and underflows below 0.49, so a
#: larger exponent cannot be evaluated on any useful band; without the limit
#: ``(s + 1)**10**6`` (a million-term product) and ``1/(s**10**9 + 1)`` (a Horner plan of
#: 1e9 coefficients) ran for ever, and ``stability`` of ``s**(1000001/3)`` failed on NaN.
MAX_EXPONENT = 1000


def _too_large(what: str, value) -> ValueError:
    return ValueError(
        f"{what}: exponent {value} exceeds MAX_EXPONENT = {MAX_EXPONENT} in magnitude "
        f"(fracapprox.exact._fracpoly.MAX_EXPONENT: |s|**{MAX_EXPONENT} already overflows "
        f"float64 for |s| > 2); rescale the variable (s/w0) or lower the order"
    )


def _real_coefficient(c, name: str) -> float:
    if isinstance(c, (str, bytes)):
        raise TypeError(f"{name}: coefficient must be a real number, got the string {c!r}")
    if isinstance(c, (bool, np.bool_)):
        raise TypeError(f"{name}: coefficient must be a real number, got the boolean {c!r}")
    if isinstance(c, numbers.Complex) and not isinstance(c, numbers.Real):
        if complex(c).imag != 0:
            raise TypeError(f"{name}: coefficients must be real, got {c!r}")
        c = complex(c).real
    try:
        value = float(c)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: coefficient must be a real number, got {c!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: coefficients must be finite, got {value!r} (NaN or inf)")
    return value


class FracPoly:
    """An immutable sum of terms ``c_k * s**a_k`` with exact rational exponents.

    Parameters
    ----------
    terms : Mapping[exponent, coefficient] or iterable of (coefficient, exponent)
        Exponents may be ``int``, ``Fraction``, strings such as ``"1/20"`` or
        short-decimal floats (see :func:`fracapprox.exponent`). Terms with
        equal exponents are merged; exact zero coefficients are dropped
        (nothing is rounded).
    exponent_tol : float, optional
        Passed to :func:`fracapprox.exponent` for float exponents.
    name : str
        Used in error messages (the argument this polynomial came from).

    Examples
    --------
    >>> from fractions import Fraction
    >>> p = FracPoly({0: 1.0, Fraction(1, 2): 2.0})   # 1 + 2 s^(1/2)
    >>> complex(p(4.0))
    (5+0j)
    """

    __slots__ = ("_exps", "_coefs", "_plan", "_deriv")

    def __init__(self, terms=(), *, exponent_tol: float | None = None, name: str = "terms"):
        acc: dict[Fraction, float] = {}
        items: Iterable
        if isinstance(terms, Mapping):
            items = ((c, a) for a, c in terms.items())
        else:
            items = terms
        for pair in items:
            try:
                c, a = pair
            except (TypeError, ValueError):
                raise TypeError(
                    f"{name}: expected a mapping exponent -> coefficient or (coefficient, "
                    f"exponent) pairs, got item {pair!r}"
                ) from None
            e = exponent(a, exponent_tol)
            acc[e] = acc.get(e, 0.0) + _real_coefficient(c, name)
        self._set(acc)

    def _set(self, acc: Mapping[Fraction, float]) -> None:
        # sorted by the exact ints n (L / d), L the common denominator (no Fraction compares)
        items = [(k, v) for k, v in acc.items() if v != 0.0]
        for k, _ in items:
            if abs(k) > MAX_EXPONENT:
                raise _too_large("terms", k)
        if items:
            L = math.lcm(*(k.denominator for k, _ in items))
            items.sort(key=lambda kv: kv[0].numerator * (L // kv[0].denominator))
        self._exps = tuple(k for k, _ in items)
        self._coefs = np.array([v for _, v in items], dtype=float)
        self._coefs.setflags(write=False)
        self._plan = self._deriv = None

    def _scaled(self, L: int) -> list[int]:
        """The exponents times ``L`` (a multiple of every denominator), as exact ints."""
        return [e.numerator * (L // e.denominator) for e in self._exps]

    @classmethod
    def _from_scaled(cls, acc: Mapping[int, float], L: int) -> FracPoly:
        """From ``{L * exponent: coefficient}`` with integer keys (exact, no Fraction keys)."""
        obj = cls.__new__(cls)
        keys = sorted(k for k, v in acc.items() if v != 0.0)
        if keys and max(-keys[0], keys[-1]) > MAX_EXPONENT * L:
            big = keys[-1] if keys[-1] >= -keys[0] else keys[0]
            raise _too_large("result", Fraction(big, L))
        obj._exps = tuple(_fraction(k, L) for k in keys)
        obj._coefs = np.array([acc[k] for k in keys], dtype=float)
        obj._coefs.setflags(write=False)
        obj._plan = obj._deriv = None
        return obj

    def _denominator(self) -> int:
        return math.lcm(*(e.denominator for e in self._exps)) if self._exps else 1

    @classmethod
    def _from_dict(cls, acc: Mapping[Fraction, float]) -> FracPoly:
        obj = cls.__new__(cls)
        obj._set(acc)
        return obj

    @classmethod
    def constant(cls, c: float) -> FracPoly:
        """The constant pseudo-polynomial ``c``."""
        return cls._from_dict({Fraction(0): _real_coefficient(c, "constant")})

    @classmethod
    def from_coefficients(cls, coefs, name: str = "coefficients") -> FracPoly:
        """Integer-order polynomial from coefficients in descending powers (numpy/control order)."""
        arr = np.atleast_1d(np.asarray(coefs))
        if arr.ndim != 1:
            raise ValueError(f"{name}: expected a 1-D coefficient sequence, got shape {arr.shape}")
        n = arr.size - 1
        return cls(((c, n - k) for k, c in enumerate(arr.tolist())), name=name)

    # ------------------------------------------------------------------ access
    @property
    def exponents(self) -> tuple[Fraction, ...]:
        """Exponents, ascending, distinct."""
        return self._exps

    @property
    def coefficients(self) -> np.ndarray:
        """Coefficients (read-only float64 array), aligned with :attr:`exponents`."""
        return self._coefs

    def terms(self) -> list[tuple[float, Fraction]]:
        """The terms as ``(coefficient, exponent)`` pairs, ascending exponents."""
        return [(float(c), e) for c, e in zip(self._coefs, self._exps)]

    def as_dict(self) -> dict[Fraction, float]:
        """The terms as ``{exponent: coefficient}``."""
        return {e: float(c) for e, c in zip(self._exps, self._coefs)}

    @property
    def is_zero(self) -> bool:
        return len(self._exps) == 0

    @property
    def degree(self) -> Fraction:
        """Largest exponent (``-inf`` is not representable: raises for the zero polynomial)."""
        if self.is_zero:
            raise ValueError("the zero pseudo-polynomial has no degree")
        return self._exps[-1]

    @property
    def lowest(self) -> Fraction:
        """Smallest exponent."""
        if self.is_zero:
            raise ValueError("the zero pseudo-polynomial has no lowest exponent")
        return self._exps[0]

    @property
    def leading_coefficient(self) -> float:
        return float(self._coefs[-1])

    @property
    def is_integer_order(self) -> bool:
        """True when every exponent is an integer."""
        return all(e.denominator == 1 for e in self._exps)

    def __len__(self) -> int:
        return len(self._exps)

    def descending(self, name: str = "polynomial") -> np.ndarray:
        """Coefficients in descending powers (numpy/python-control order).

        Only for integer orders with non-negative exponents; the zero polynomial
        gives ``[0.0]``.

        Raises
        ------
        NotIntegerOrderError
            If an exponent is fractional or negative (``name`` is used in the message).
        """
        if self.is_zero:
            return np.array([0.0])
        if not self.is_integer_order or self.lowest < 0:
            from ..exceptions import NotIntegerOrderError

            raise NotIntegerOrderError(
                f"{name}: expected an integer-order polynomial, got {self.to_str()}"
            )
        deg = int(self.degree)
        out = np.zeros(deg + 1)
        for e, c in zip(self._exps, self._coefs):
            out[deg - int(e)] = c
        return out

    # -------------------------------------------------------------- evaluation
    def __call__(self, s):
        """Evaluate at complex ``s`` (scalar or array, vectorised; principal branch)."""
        s_arr = np.asarray(s, dtype=complex)
        out = self._evaluate(s_arr)
        return out[()] if out.ndim == 0 else out

    def _evaluate(self, s: np.ndarray) -> np.ndarray:
        if self.is_zero:
            return np.zeros(s.shape, dtype=complex)
        m, plan = self._evaluation_plan()
        total = np.zeros(s.shape, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            logs = None
            for f, desc in plan:
                acc = np.full(s.shape, desc[0], dtype=complex)
                for c in desc[1:]:
                    acc = acc * s + c
                if f != 0:
                    if logs is None:
                        logs = np.log(s)
                    sf = np.exp(float(f) * logs)
                    sf = np.where(s == 0, 0.0, sf)
                    acc = acc * sf
                total = total + acc
            if m != 0:
                total = total * _int_power(s, m)
        return total

    def _evaluation_plan(self) -> tuple[int, list[tuple[float, list[float]]]]:
        """Grouped Horner plan ``(m, [(f, descending coefficients), ...])``, built once.

        ``p(s) = s**m sum_f s**f h_f(s)`` with integer polynomials ``h_f`` per fractional
        part ``f``; cached on the (immutable) polynomial, so that repeated evaluations
        (the contour blocks, Newton steps) do not redo the exact-fraction grouping.
        """
        if self._plan is None:
            # integer arithmetic on (numerator, denominator): floor and fractional part
            # exactly as with Fractions, without their arithmetic and hashing
            e0 = self._exps[0]
            m = e0.numerator // e0.denominator
            groups: dict[tuple[int, int], dict[int, float]] = {}
            for e, c in zip(self._exps, self._coefs):
                n, d = e.numerator, e.denominator
                k = n // d
                groups.setdefault((n - k * d, d), {})[k - m] = float(c)
            plan = []
            for (fn, fd), poly in groups.items():
                deg = max(poly)
                plan.append((fn / fd, [poly.get(k, 0.0) for k in range(deg, -1, -1)]))
            self._plan = (m, plan)
        return self._plan

    def abs_evaluate(self, r) -> np.ndarray:
        """``sum_k |c_k| r**a_k`` at real ``r >= 0`` (the round-off scale of ``p(s)``, ``|s| = r``)
        by the grouped Horner plan on ``|c_k|`` (non-negative terms: no cancellation)."""
        r = np.asarray(r, dtype=float)
        if self.is_zero:
            return np.zeros(r.shape)
        m, plan = self._evaluation_plan()
        total = np.zeros(r.shape)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            logs = np.log(r)
            for f, desc in plan:
                acc = np.full(r.shape, abs(desc[0]))
                for c in desc[1:]:
                    acc = acc * r + abs(c)
                total = total + (acc * np.where(r == 0, 0.0, np.exp(f * logs)) if f else acc)
            return total * r ** float(m) if m else total

    def derivative(self) -> FracPoly:
        """d/ds, term by term: ``c a s**(a-1)`` (built once per polynomial)."""
        if self._deriv is None:
            L = self._denominator()
            self._deriv = FracPoly._from_scaled(
                {k - L: float(c) * (k / L) for k, c in zip(self._scaled(L), self._coefs)
                 if k != 0}, L)
        return self._deriv

    # -------------------------------------------------------------- arithmetic
    def __add__(self, other: FracPoly) -> FracPoly:
        L = math.lcm(self._denominator(), other._denominator())
        acc = {k: float(c) for k, c in zip(self._scaled(L), self._coefs)}
        for k, c in zip(other._scaled(L), other._coefs):
            acc[k] = acc.get(k, 0.0) + float(c)
        return FracPoly._from_scaled(acc, L)

    def __neg__(self) -> FracPoly:
        return FracPoly._from_dict({e: -float(c) for e, c in zip(self._exps, self._coefs)})

    def __sub__(self, other: FracPoly) -> FracPoly:
        return self + (-other)

    def __mul__(self, other: FracPoly | float) -> FracPoly:
        if not isinstance(other, FracPoly):
            c = _real_coefficient(other, "factor")
            return FracPoly._from_dict({e: float(v) * c for e, v in zip(self._exps, self._coefs)})
        L = math.lcm(self._denominator(), other._denominator())
        acc: dict[int, float] = {}
        k2s = list(zip(other._scaled(L), other._coefs.tolist()))
        for k1, c1 in zip(self._scaled(L), self._coefs.tolist()):
            for k2, c2 in k2s:
                k = k1 + k2
                acc[k] = acc.get(k, 0.0) + c1 * c2
        return FracPoly._from_scaled(acc, L)

    __rmul__ = __mul__

    def __pow__(self, n: int) -> FracPoly:
        if not isinstance(n, numbers.Integral) or n < 0:
            raise ValueError(f"FracPoly power must be a non-negative integer, got {n!r}")
        if not self.is_zero and n > 1:  # checked before the (quadratic) products
            top = max(abs(self._exps[0]), abs(self._exps[-1]))
            if top * n > MAX_EXPONENT:
                raise _too_large(f"power {n} of {self.to_str()}", top * n)
        return _by_squaring(self, int(n), FracPoly.constant(1.0))

    def shift(self, a) -> FracPoly:
        """Multiply by ``s**a``."""
        a = exponent(a)
        L = math.lcm(self._denominator(), a.denominator)
        ka = a.numerator * (L // a.denominator)
        return FracPoly._from_scaled(
            {k + ka: float(c) for k, c in zip(self._scaled(L), self._coefs)}, L)

    def scale_variable(self, k: float) -> FracPoly:
        """The pseudo-polynomial ``p(k s)`` for ``k > 0``."""
        if not k > 0:
            raise ValueError(f"scale factor must be positive, got {k!r}")
        return FracPoly._from_dict(
            {e: float(c) * float(k) ** float(e) for e, c in zip(self._exps, self._coefs)}
        )

    def same_as(self, other: FracPoly) -> bool:
        """Exact structural equality (same exponents and bit-identical coefficients)."""
        return self._exps == other._exps and np.array_equal(self._coefs, other._coefs)

    # --------------------------------------------------------------- printing
    def to_str(self, var: str = "s") -> str:
        if self.is_zero:
            return "0"
        parts = []
        for e, c in reversed(list(zip(self._exps, self._coefs))):
            mag = abs(float(c))
            if e == 0:
                body = f"{mag:.4g}"
            else:
                power = var if e == 1 else (f"{var}^{e}" if e.denominator == 1 else f"{var}^({e})")
                body = power if mag == 1 else f"{mag:.4g} {power}"
            sign = "-" if c < 0 else "+"
            parts.append((sign, body))
        first_sign, first = parts[0]
        text = ("-" if first_sign == "-" else "") + first
        for sign, body in parts[1:]:
            text += f" {sign} {body}"
        return text

    def __repr__(self) -> str:
        return f"FracPoly({self.to_str()})"


#: ``Fraction(k, L)`` interned: the same exponents recur in every candidate of a design
_FRACTIONS: dict[tuple[int, int], Fraction] = {}


def _fraction(k: int, L: int) -> Fraction:
    f = _FRACTIONS.get((k, L))
    return f if f is not None else _FRACTIONS.setdefault((k, L), Fraction(k, L))


def _int_power(s: np.ndarray, m: int) -> np.ndarray:
    """``s**m`` for integer m by repeated squaring (exact branch, vectorised)."""
    if m < 0:
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / _int_power(s, -m)
    return _by_squaring(s, m, np.ones(s.shape, dtype=complex))


def _by_squaring(base, n: int, one):
    """``base**n`` (``n >= 0``) by repeated squaring; ``one`` is the unit of ``base``'s type."""
    result = one
    while n:
        if n & 1:
            result = result * base
        n >>= 1
        if n:  # no square beyond the last bit (s**1000 built s**1024 and then dropped it)
            base = base * base
    return result
