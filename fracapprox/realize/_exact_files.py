"""Exact fractional transfer functions in ``.json`` files (read and written by ``save``/``load``).

Layout (``"kind": "fractf"``)::

    {"kind": "fractf", "format_version": 2, "fracapprox_version": "...",
     "target": "...",
     "num": [[coefficient, "p/q"], ...], "den": [[coefficient, "p/q"], ...],
     "delay": tau}

``delay`` is the dead time ``tau`` of ``N(s)/D(s) exp(-tau s)`` in seconds (a JSON float
written with ``repr``). A file with a delay is layout 2, so that a release that does not
know the field refuses it ("newer than this fracapprox reads") instead of dropping the
delay; a file without one is written as layout 1, as before (no ``delay`` field), and
layout-1 files load with no delay.

An integer-order ``FracTF`` may also be saved as ``.mat`` for MATLAB: the variables
``num`` and ``den`` (descending powers of ``s``, ``tf(num, den)``) and ``InputDelay``
(seconds, MATLAB's property of that name: ``tf(num, den, 'InputDelay', InputDelay)``),
next to ``kind`` and ``metadata``, the JSON layout above (which :func:`fracapprox.load`
reads; the MATLAB variables must equal it bit for bit).

Each term is a coefficient (a JSON float written with ``repr``, which
round-trips exactly) and its exponent as the exact fraction ``"p/q"`` (a
string, so ``19/20`` stays ``19/20``, never ``0.95``). Loading gives back the
same ``FracTF`` term by term. Coefficients are finite JSON numbers; exponents are
limited to ``|p/q| <= MAX_EXPONENT = 1000`` and ``q <= MAX_EXPONENT_DENOMINATOR =
10000`` (every canceller :func:`~fracapprox.canceller` builds fits), so that a loaded
model is evaluated in milliseconds; a file outside them is refused naming the term.
"""

from __future__ import annotations

import json
import math
import re
from fractions import Fraction
from pathlib import Path

import numpy as np

from .._version import __version__
from ..exact._fracpoly import FracPoly
from ..exact._fractf import FracTF
from ._file_checks import FileFields, _brief

__all__ = ["save_fractf", "read_fractf", "fractf_dict", "FRACTF_FORMAT_VERSION", "MAX_EXPONENT",
           "MAX_EXPONENT_DENOMINATOR", "matlab_tf", "check_matlab_tf"]

#: Newest version of the ``"fractf"`` layout (2: the ``delay`` field).
FRACTF_FORMAT_VERSION = 2
#: Largest ``|exponent|`` a file may hold (far above any plant or canceller; ``"1e1000"``
#: made ``T(1j)`` run for minutes and ``stability`` raise ``OverflowError``).
MAX_EXPONENT = 1000
#: Largest exponent denominator a file may hold: a canceller of several zeros has
#: denominators up to ``prod(v_i) <= MAX_CANCELLER_TERMS = 10000`` (two zeros at ``v = 100,
#: 99``: 9900), the limit of :func:`~fracapprox.canceller`; also ``_exponent.MAX_DENOMINATOR``.
MAX_EXPONENT_DENOMINATOR = 10_000
#: What an exponent string may look like: an integer, ``p/q`` or a short decimal (no
#: ``e`` notation, whose parse would build ``10**n``).
_EXPONENT_TEXT = re.compile(r"^\s*[+-]?(\d+(/\d+)?|\d*\.\d+)\s*$")


def _terms(p: FracPoly) -> list:
    return [[float(c), f"{e.numerator}/{e.denominator}"] for e, c in sorted(p.as_dict().items())]


def _coefficient(fields: FileFields, field: str, c) -> float:
    """A JSON number (never a string or a boolean), finite."""
    if type(c) not in (int, float):
        raise fields.error(field, f"coefficient {c!r} is a {type(c).__name__}; expected a JSON "
                                  f"number (e.g. 1.5, as save writes it), not a string or "
                                  f"a boolean")
    try:
        v = float(c)
    except OverflowError:
        raise fields.error(field, f"coefficient {c} is too large for a float; expected a "
                                  f"finite number") from None
    if not math.isfinite(v):
        raise fields.error(field, f"coefficient {v} is not finite; expected a finite number "
                                  f"(no NaN or inf)")
    return v


def _exponent(fields: FileFields, field: str, e) -> Fraction:
    """An exact fraction ``"p/q"``: ``|p/q| <= MAX_EXPONENT``, ``q <= MAX_EXPONENT_DENOMINATOR``."""
    expected = (f"expected an exact fraction \"p/q\" (a string, as save writes it, e.g. "
                f"\"19/20\") with |p/q| <= {MAX_EXPONENT} and q <= {MAX_EXPONENT_DENOMINATOR}")
    # the pattern first: Fraction("1e100000000") would compute 10**100000000
    if not isinstance(e, str) or len(e) > 40 or not _EXPONENT_TEXT.match(e):
        raise fields.error(field, f"exponent {_brief(e)}: {expected}")
    try:
        x = Fraction(e.strip())
    except (ValueError, ZeroDivisionError):
        raise fields.error(field, f"exponent {e!r} (zero denominator): {expected}") from None
    if abs(x) > MAX_EXPONENT or x.denominator > MAX_EXPONENT_DENOMINATOR:
        raise fields.error(field, f"exponent {e!r} is outside the limits: {expected}")
    return x


def _poly(terms, fields: FileFields, field: str) -> FracPoly:
    if not isinstance(terms, list) or not terms:
        raise fields.error(field, f"got {_brief(terms)}; expected a non-empty list of "
                                  f"[coefficient, \"p/q\"]")
    out: dict[Fraction, float] = {}
    for i, term in enumerate(terms):
        where = f"{field}[{i}]"
        if not isinstance(term, list) or len(term) != 2:
            raise fields.error(where, f"bad term {_brief(term)}; expected [coefficient, \"p/q\"]")
        c = _coefficient(fields, where, term[0])
        e = _exponent(fields, where, term[1])
        if e in out:
            raise fields.error(where, f"exponent {e} appears twice; expected each exponent once")
        out[e] = c
    return FracPoly(out)


def fractf_dict(T: FracTF) -> dict:
    """``{"num": [[c, "p/q"], ...], "den": [...]}``: the exact terms of ``T`` (JSON-ready)."""
    return {"num": _terms(T.num), "den": _terms(T.den)}


def matlab_tf(T: FracTF) -> tuple[np.ndarray, np.ndarray]:
    """``num`` and ``den`` of an integer-order ``T`` in descending powers of ``s`` (MATLAB's
    ``tf``), of equal length; negative powers are cleared by one common factor ``s**k``."""
    terms = [{int(e): float(c) for e, c in p.as_dict().items()} for p in (T.num, T.den)]
    low = min(0, *(min(d) for d in terms if d))
    deg = max(max(d) for d in terms if d) - low
    rows = []
    for d in terms:
        row = np.zeros(deg + 1)
        for e, c in d.items():
            row[deg - (e - low)] = c
        rows.append(row)
    return rows[0], rows[1]


def _layout(T: FracTF, target: str | None) -> dict:
    data = {"kind": "fractf", "format_version": 2 if T.delay else 1,
            "fracapprox_version": __version__,
            "target": None if target is None else str(target),
            "num": _terms(T.num), "den": _terms(T.den)}
    if T.delay:
        data["delay"] = float(T.delay)
    return data


def save_fractf(T: FracTF, path: Path, target: str | None = None) -> Path:
    """Write ``T`` to a ``.json`` file with exact exponents and its delay, or an integer-order
    ``T`` to a ``.mat`` file for MATLAB (module docstring)."""
    suffix = path.suffix.lower()
    if suffix not in (".json", ".mat") or (suffix == ".mat" and not T.is_integer_order):
        raise ValueError(f"path: an exact FracTF is saved as .json (exact fractional "
                         f"exponents; an integer-order one also as .mat), got {str(path)!r}")
    big = [e for e in T.exponents
           if abs(e) > MAX_EXPONENT or e.denominator > MAX_EXPONENT_DENOMINATOR]
    if big:  # load would refuse the file: refuse it here, before writing
        raise ValueError(f"obj: exponent {big[0]} is outside what a file holds (|exponent| <= "
                         f"{MAX_EXPONENT}, denominator <= {MAX_EXPONENT_DENOMINATOR}); "
                         f"approximate the FracTF and save the approximation")
    data = _layout(T, target)
    if suffix == ".json":
        path.write_text(json.dumps(data, indent=1))
        return path
    import scipy.io

    num, den = matlab_tf(T)
    scipy.io.savemat(path, {"num": num.reshape(1, -1), "den": den.reshape(1, -1),
                            "InputDelay": float(T.delay), "kind": "fractf",
                            "metadata": json.dumps(data)}, oned_as="row")
    return path


def check_matlab_tf(T: FracTF, mat: dict, fields: FileFields) -> None:
    """The ``.mat`` variables ``num``, ``den``, ``InputDelay`` equal the metadata's ``T``."""
    num, den = matlab_tf(T)
    for name, value in (("num", num), ("den", den), ("InputDelay", np.array([T.delay]))):
        stored = fields.array(name, fields.require(mat, name))
        fields.same(name, stored, value)


def _delay(fields: FileFields, value) -> float:
    """A JSON number, finite and ``>= 0`` (seconds)."""
    if type(value) not in (int, float) or not math.isfinite(float(value)) or value < 0:
        raise fields.error("delay", f"got {_brief(value)}; expected the dead time in seconds, "
                                    f"a finite JSON number >= 0")
    return float(value)


def read_fractf(data: dict, path: Path) -> FracTF:
    """The ``FracTF`` of a parsed ``"kind": "fractf"`` file.

    Each coefficient must be a finite JSON number, each exponent a string ``"p/q"`` with
    ``|p/q| <=`` :data:`MAX_EXPONENT` and ``q <=`` :data:`MAX_EXPONENT_DENOMINATOR`, the
    optional ``delay`` a finite JSON number ``>= 0``; otherwise a ``FracApproxError`` names
    the file and the term (``den[1]``).
    """
    fields = FileFields(path)
    num = _poly(fields.require(data, "num"), fields, "num")
    den = _poly(fields.require(data, "den"), fields, "den")
    tau = _delay(fields, data["delay"]) if "delay" in data else 0.0
    try:
        return FracTF(num, den, delay=tau)
    except ValueError as exc:  # e.g. a zero denominator
        raise fields.error("den", f"{exc}; expected a non-zero denominator") from None
