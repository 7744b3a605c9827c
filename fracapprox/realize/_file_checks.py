"""Checks of every field of a file read by :func:`fracapprox.load`.

A file is untrusted input: it may have been edited by hand, written by another
program, truncated or corrupted. :class:`FileFields` checks each field before
anything is built from it and raises :class:`~fracapprox.FracApproxError` naming
the file and the field (``ss.A`` in a ``.json`` file, the variable ``A`` in a
``.mat`` file) with what is wrong and what is expected:

* numbers are JSON numbers or numeric MATLAB arrays (never strings or booleans),
  finite (the error fields ``max_db``, ``max_deg``, ``max_rel`` may be ``inf``,
  never NaN), of the documented shape: ``A`` n x n, ``B`` n x 1, ``C`` 1 x n,
  ``D`` 1 x 1 (fracapprox files are SISO);
* ``dt`` is 0 (continuous time) or a finite positive sample time;
* complex poles come in conjugate pairs with conjugate residues; a real pole has
  a real residue (the rules of :func:`~fracapprox.ss_from_pole_residue`);
* ``band`` is ``[wb, wh]`` with ``0 < wb < wh``; ``order`` is a JSON integer (not
  ``6.0``) equal to the number of poles; ``format_version`` an integer from 1 to the
  version this fracapprox writes; a loop fit's ``error.bound_y``, ``error.bound_u`` are
  numbers >= 0 (``+inf`` allowed) or ``null``;
* copies agree: an approximation's stored realisation ``A, B, C, D`` must have
  the response of its poles and residues (pointwise relative difference at most
  :data:`RESPONSE_RTOL` on a log grid of its band), the ``.mat`` variables
  ``poles, residues, direct, band`` must equal their copies in ``metadata``
  bit for bit, and a discrete model's ``sos`` must have the response of its
  ``A, B, C, D`` (to :data:`~fracapprox.realize._sections.SOS_RTOL`). An edited
  copy is refused, never silently overridden by the other one.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import scipy.signal

from .._shared.checks import check_band
from ..approx._statespace import split_pairs
from ..exceptions import AccuracyWarning, FracApproxError

__all__ = ["FileFields", "RESPONSE_RTOL", "ERROR_FIELDS", "LOOP_ERROR_FIELDS"]

#: An approximation's stored ``A, B, C, D`` must reproduce its pole-residue form to this
#: pointwise relative difference on 64 log-spaced points of its band (a balanced
#: realisation agrees to 1e-13 .. 1e-10 for fits whose poles span up to eight decades: the
#: dense ``A``'s rounding, ``eps ||A||``, as the slowest poles see it, growing with the span;
#: error analysis in ``tests/test_realize.py``. An edited entry of ``A`` changes it by more).
RESPONSE_RTOL = 1e-6
#: Fields of a saved ``ApproximationError`` (``omega`` is optional).
ERROR_FIELDS = ("max_db", "w_db", "max_deg", "w_deg", "max_rel", "w_rel")
#: Optional fields of a saved loop-weighted fit's ``LoopFitError`` (numbers >= 0, ``+inf``
#: allowed, or ``null`` for a bound that was not computed, NaN in the object).
LOOP_ERROR_FIELDS = ("bound_y", "bound_u")
_NUMBER = (int, float)


def _is_number(x) -> bool:
    return type(x) in _NUMBER or (isinstance(x, np.generic) and x.dtype.kind in "iuf")


class FileFields:
    """Field checks for one file; every failure names ``path`` and the field.

    Parameters
    ----------
    path : pathlib.Path
        The file being read (for the messages).
    """

    def __init__(self, path):
        self.path = path

    def error(self, field: str, problem: str) -> FracApproxError:
        """The exception for a bad ``field`` (raise it)."""
        return FracApproxError(f"load: {str(self.path)!r}, field {field!r}: {problem}")

    def require(self, data: dict, key: str, field: str | None = None):
        """``data[key]``, or an error naming the missing field."""
        if not isinstance(data, dict):
            raise self.error(field or key, f"expected an object holding {key!r}, got "
                                           f"{type(data).__name__}")
        if key not in data:
            raise self.error(field or key, "missing (the file is incomplete)")
        return data[key]

    # ----------------------------------------------------------------- numbers
    def array(self, field: str, value, *, complex_ok: bool = False) -> np.ndarray:
        """A numeric array (JSON nested lists of numbers, or a numeric ``.mat`` array)."""
        kinds = "iufc" if complex_ok else "iuf"
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in kinds:
                raise self.error(field, f"expected a numeric {'' if complex_ok else 'real '}"
                                        f"array, got a MATLAB array of dtype {value.dtype}")
            arr = value.astype(complex if value.dtype.kind == "c" else float)
        else:
            if _is_number(value):
                value = [value]
            try:
                obj = np.array(value, dtype=object)
            except (ValueError, TypeError):
                obj = None
            if obj is None or not all(_is_number(x) for x in obj.ravel()):
                raise self.error(field, f"expected a (nested) list of numbers, got "
                                        f"{_brief(value)}")
            try:
                arr = obj.astype(float)
            except OverflowError:
                raise self.error(field, "an integer too large for a float") from None
        bad = ~np.isfinite(arr)
        if np.any(bad):
            where = tuple(int(i) for i in np.argwhere(bad)[0])
            raise self.error(field, f"entry {where} is {arr[where]}; every entry must be "
                                    f"finite (no NaN or inf)")
        return arr

    def real(self, field: str, value, *, positive: bool = False, allow_inf: bool = False,
             minimum: float | None = None) -> float:
        """One real number (a JSON number or a 1-element numeric ``.mat`` array)."""
        if isinstance(value, np.ndarray) and value.size == 1 and value.dtype.kind in "iuf":
            value = value.ravel()[0]
        if not _is_number(value):
            raise self.error(field, f"expected a number, got {_brief(value)}")
        v = float(value)
        if np.isnan(v) or (np.isinf(v) and not (allow_inf and v > 0)):
            raise self.error(field, f"got {v}; expected a finite number"
                                    + (" (or +inf)" if allow_inf else ""))
        if positive and not v > 0:
            raise self.error(field, f"got {v}; expected a number > 0")
        if minimum is not None and v < minimum:
            raise self.error(field, f"got {v}; expected a number >= {minimum:g}")
        return v

    def text(self, field: str, value, *, optional: bool = False) -> str | None:
        """A string (MATLAB char arrays included); ``None`` allowed if ``optional``."""
        if value is None and optional:
            return None
        if isinstance(value, np.ndarray) and value.dtype.kind == "U" and value.size == 1:
            value = str(value.ravel()[0])
        if not isinstance(value, str):
            raise self.error(field, f"expected a string, got {_brief(value)}")
        return value

    def dt(self, field: str, value) -> float:
        """0 (continuous time) or a finite positive sample time."""
        if isinstance(value, np.ndarray) and value.size == 1 and value.dtype.kind in "iuf":
            value = value.ravel()[0]
        if not _is_number(value):
            raise self.error(field, f"expected a number, got {_brief(value)}")
        v = float(value)
        if not (v == 0 or (np.isfinite(v) and v > 0)):
            raise self.error(field, f"got {value!r}; expected 0 (continuous time) or a "
                                    f"finite sample time > 0 (s)")
        return v

    def complex_vector(self, field: str, value) -> np.ndarray:
        """JSON ``[[re, im], ...]`` or a numeric ``.mat`` vector, as complex."""
        if isinstance(value, np.ndarray):
            arr = self.array(field, value, complex_ok=True)
            if arr.ndim > 2 or (arr.ndim == 2 and min(arr.shape) > 1):
                raise self.error(field, f"expected a vector, got shape {arr.shape}")
            return arr.astype(complex).ravel()
        arr = self.array(field, value) if value != [] else np.zeros((0, 2))
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise self.error(field, f"expected a list of [re, im] pairs, got shape {arr.shape}")
        return arr[:, 0] + 1j * arr[:, 1]

    # -------------------------------------------------------------- composites
    def statespace(self, fields: dict, prefix: str = "") -> control.StateSpace:
        """``A, B, C, D, dt`` (keys of ``fields``) as a SISO python-control model."""
        m = {k: self.array(prefix + k, self.require(fields, k, prefix + k))
             for k in ("A", "B", "C", "D")}
        A = m["A"]
        n = A.shape[0] if A.size else 0
        if A.size == 0:
            A = np.zeros((0, 0))
        elif A.ndim != 2 or A.shape != (n, n):
            raise self.error(prefix + "A", f"expected a square n x n matrix, got shape {A.shape}")
        want = {"B": (n, 1), "C": (1, n), "D": (1, 1)}
        for k, shape in want.items():
            if m[k].size == 0 and 0 in shape:
                m[k] = np.zeros(shape)
            elif m[k].ndim != 2 or m[k].shape != shape:
                raise self.error(prefix + k, f"expected shape {shape[0]} x {shape[1]} (A is "
                                             f"{n} x {n}; fracapprox files are SISO: one input, "
                                             f"one output), got shape {m[k].shape}")
        dt = self.dt(prefix + "dt", self.require(fields, "dt", prefix + "dt"))
        if dt > 0:
            return control.ss(A, m["B"], m["C"], m["D"], dt)
        return control.ss(A, m["B"], m["C"], m["D"])

    def poles_residues(self, poles, residues, direct, prefix: str = ""):
        """Checked ``(poles, residues, direct)``: finite, same length, conjugate-symmetric."""
        p = self.complex_vector(prefix + "poles", poles)
        r = self.complex_vector(prefix + "residues", residues)
        d = self.real(prefix + "direct", direct)
        if p.size != r.size:
            raise self.error(prefix + "residues", f"{r.size} residues for {p.size} poles; "
                                                  f"expected one residue per pole")
        try:
            split_pairs(p, r)
        except ValueError as exc:
            field = str(exc).split(":", 1)[0]
            raise self.error(prefix + field, str(exc).split(":", 1)[1].strip()) from None
        return p, r, d

    def band(self, field: str, value) -> tuple[float, float]:
        """``[wb, wh]``, ``0 < wb < wh`` (rad/s)."""
        arr = self.array(field, value)
        if arr.size != 2:
            raise self.error(field, f"expected [wb, wh], got {arr.size} numbers")
        try:
            return check_band(tuple(arr.ravel()), field)
        except (TypeError, ValueError) as exc:
            raise self.error(field, str(exc).split(":", 1)[-1].strip()) from None

    def error_fields(self, field: str, value) -> dict | None:
        """``None`` or the fields of an ``ApproximationError`` (numbers, ``omega`` optional)."""
        if value is None:
            return None
        if not isinstance(value, dict):
            raise self.error(field, f"expected null or an object with {', '.join(ERROR_FIELDS)}, "
                                    f"got {_brief(value)}")
        out = {}
        for k in ERROR_FIELDS:
            v = self.require(value, k, f"{field}.{k}")
            if k.startswith("max"):
                out[k] = self.real(f"{field}.{k}", v, allow_inf=True, minimum=0.0)
            else:
                out[k] = self.real(f"{field}.{k}", v, positive=True)
        w = self.array(f"{field}.omega", value.get("omega", [])).ravel()
        if np.any(w <= 0):
            raise self.error(f"{field}.omega", "frequencies must be > 0 (rad/s)")
        out["omega"] = w
        for k in LOOP_ERROR_FIELDS:
            if k in value:
                v = value[k]
                out[k] = float("nan") if v is None else self.real(
                    f"{field}.{k}", v, allow_inf=True, minimum=0.0)
        return out

    def order(self, field: str, value, n: int) -> None:
        """``order`` is an integer (as :func:`~fracapprox.save` writes it), the number of poles."""
        if isinstance(value, np.ndarray) and value.size == 1:
            value = value.ravel()[0]
        if not _is_integer(value):
            raise self.error(field, f"got {_brief(value)}; expected an integer (the number "
                                    f"of poles, {n}), not a float or a string")
        if int(value) != n:
            raise self.error(field, f"got {_brief(value)}, but the file has {n} poles; "
                                    f"expected order = number of poles")

    def format_version(self, field: str, value, newest: int) -> int:
        """An integer from 1 to ``newest`` (the layout version this fracapprox writes)."""
        if isinstance(value, np.ndarray) and value.size == 1:
            value = value.ravel()[0]
        if not _is_integer(value) or int(value) < 1:
            raise self.error(field, f"got {_brief(value)}; expected an integer from 1 to "
                                    f"{newest} (the file layout version save writes)")
        if int(value) > newest:
            raise self.error(field, f"{int(value)} is newer than this fracapprox reads "
                                    f"({newest}); upgrade fracapprox")
        return int(value)

    # ------------------------------------------------------------ consistency
    def same(self, field: str, stored: np.ndarray, copy: np.ndarray) -> None:
        """A ``.mat`` variable equals its copy in ``metadata`` bit for bit."""
        a, b = np.asarray(stored).ravel(), np.asarray(copy).ravel()
        if a.shape == b.shape and np.array_equal(a, b):
            return
        where = ("" if a.shape != b.shape else
                 f" (first at entry {int(np.argmax(a != b))}: {a[a != b][0]} vs {b[a != b][0]})")
        raise self.error(field, f"the .mat variable differs from its copy in 'metadata'{where}: "
                                f"the file was edited outside fracapprox, and the band and "
                                f"error in the metadata belong to the saved model. Refused: "
                                f"save the edited model with fracapprox.save")

    def realisation_matches(self, sys: control.StateSpace, poles, residues, direct,
                            band, prefix: str) -> None:
        """The stored ``A, B, C, D`` have the response of the poles and residues."""
        if sys.dt not in (0, None):
            raise self.error(prefix + "dt", f"got {sys.dt}; an approximation is continuous "
                                            f"time (dt = 0)")
        if sys.nstates != poles.size:
            raise self.error(prefix + "A", f"{sys.nstates} states for {poles.size} poles; the "
                                           f"realisation must have one state per pole")
        w = np.geomspace(band[0], band[1], 64)
        s = 1j * w
        ref = direct + np.sum(residues[:, None] / (s[None, :] - poles[:, None]), axis=0)
        with np.errstate(all="ignore"):
            h = np.asarray(sys(s)).ravel()
        floor = 1e-6 * max(float(np.max(np.abs(ref))), 1e-300)
        dev = float(np.max(np.abs(h - ref) / np.maximum(np.abs(ref), floor)))
        if not dev <= RESPONSE_RTOL:
            raise self.error(prefix + "A", f"the stored realisation A, B, C, D deviates from the "
                                           f"poles and residues by {dev:.3g} (relative, on the "
                                           f"band; allowed {RESPONSE_RTOL:g}): one of them was "
                                           f"edited. Refused: save the edited model with "
                                           f"fracapprox.save")

    def sections_match(self, field: str, sos_value, sys: control.StateSpace) -> None:
        """A discrete model's ``sos`` has the response of its ``A, B, C, D``."""
        from ._sections import SOS_RTOL, to_sos

        sos = self.array(field, sos_value)
        if sos.ndim != 2 or sos.shape[1] != 6:
            raise self.error(field, f"expected rows [b0, b1, b2, 1, a1, a2], got shape {sos.shape}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AccuracyWarning)
            ref = to_sos(sys)
        if sos.shape == ref.shape and np.array_equal(sos, ref):
            return
        theta = np.geomspace(1e-6, 3.1, 40)
        h = scipy.signal.sosfreqz(sos, worN=theta)[1]
        h_ref = scipy.signal.sosfreqz(ref, worN=theta)[1]
        floor = 1e-12 * max(float(np.max(np.abs(h_ref))), 1e-300)
        dev = float(np.max(np.abs(h - h_ref) / np.maximum(np.abs(h_ref), floor)))
        if not dev <= SOS_RTOL:
            raise self.error(field, f"the sections deviate from A, B, C, D by {dev:.3g} "
                                    f"(relative, on the unit circle; allowed {SOS_RTOL:g}): one "
                                    f"of them was edited. Refused: save the edited model with "
                                    f"fracapprox.save")


def _is_integer(x) -> bool:
    """A JSON integer or a numpy integer (never a float such as ``6.0``, never a boolean)."""
    return type(x) is int or (isinstance(x, np.generic) and x.dtype.kind in "iu")


def _brief(value) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text[:40]}{'...' if len(text) > 40 else ''}"
