"""Saving and loading approximants and state-space models: ``.json`` and ``.mat`` files.

* :func:`save` / :func:`load`: ``.json`` (every float written with ``repr``,
  which round-trips exactly; complex values as ``[re, im]``) with metadata
  (target, band, method, order, error, library version), and ``.mat``
  (``scipy.io.savemat``) with MATLAB-friendly names ``A, B, C, D`` (and
  ``sos``, ``dt`` for discrete models; ``poles``, ``residues``, ``direct``
  for approximations).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import NamedTuple

import control
import numpy as np
import scipy.io
import scipy.signal

from .._version import __version__
from ..approx._improper_factors import approximant_ss, check_finite_ss
from ..exact._fractf import FracTF
from ..exceptions import FracApproxError
from ._exact_files import FRACTF_FORMAT_VERSION, check_matlab_tf, read_fractf, save_fractf
from ._file_checks import ERROR_FIELDS, LOOP_ERROR_FIELDS, FileFields
from ._matlab_files import is_plain_mat, read_mat, read_matlab_ss
from ._sections import to_sos

__all__ = ["save", "load", "FORMAT_VERSION"]

#: Version of the file layout written by :func:`save`.
FORMAT_VERSION = 1


# ------------------------------------------------------------------- save / load
def _c(a) -> list:
    a = np.asarray(a, dtype=complex).ravel()
    return [[float(x.real), float(x.imag)] for x in a]


def _uc(lst) -> np.ndarray:
    return np.array([complex(re, im) for re, im in lst], dtype=complex)


def _error_dict(err) -> dict | None:
    """The fields of an ``ApproximationError`` (and of a ``LoopFitError``: ``bound_y``,
    ``bound_u``; NaN, "not computed", as ``null``). A ``LoopFitError``'s ``bound`` object
    (integrand, DC error, small-gain figure) is not stored."""
    if err is None:
        return None
    out = {n: float(getattr(err, n)) for n in ERROR_FIELDS if hasattr(err, n)}
    if hasattr(err, "omega"):
        out["omega"] = [float(x) for x in np.asarray(err.omega)]
    for n in LOOP_ERROR_FIELDS:
        if hasattr(err, n):
            v = float(getattr(err, n))
            out[n] = None if np.isnan(v) else v
    return out


def _realisation(obj) -> control.StateSpace:
    """The realisation stored with an approximation: one state per pole, as :func:`load`
    requires. The balanced one when it has full order; otherwise (AB09AD drops states whose
    Hankel singular values are below ``n eps HSV_1``, e.g. Oustaloup fits of Example 1's
    canceller: 29 states for 133 poles) the modal one, block diagonal, whose response
    equals the pole-residue sum to a few eps."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="balanced realisation: ", category=UserWarning)
        sys = approximant_ss(obj)
    if sys.nstates != np.size(obj.poles):
        sys = approximant_ss(obj, form="modal")
    return sys


def _payload(obj, target=None) -> dict:
    if all(hasattr(obj, a) for a in ("poles", "residues", "direct", "band", "method")):
        info = getattr(obj, "info", {}) or {}
        target = target or getattr(obj, "target", None) or info.get("target")
        sys = _realisation(obj)
        return {
            "kind": "approximation",
            "target": None if target is None else str(target),
            "band": [float(obj.band[0]), float(obj.band[1])],
            "method": str(obj.method),
            "order": int(obj.order),
            "error": _error_dict(getattr(obj, "error", None)),
            "poles": _c(obj.poles),
            "residues": _c(obj.residues),
            "direct": float(obj.direct),
            "info": json.loads(json.dumps(dict(info), default=str)),
            "ss": _ss_dict(sys),
        }
    if isinstance(obj, (control.StateSpace, control.TransferFunction)):
        sys = control.ss(obj) if isinstance(obj, control.TransferFunction) else obj
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ValueError(
                f"save: expected a SISO model, got {sys.ninputs} inputs and {sys.noutputs} "
                f"outputs; save each channel separately"
            )
        check_finite_ss(sys, "obj")
        out = {"kind": "statespace", "ss": _ss_dict(sys)}
        if sys.dt not in (0, None) and sys.dt is not True:
            out["sos"] = to_sos(sys).tolist()
        return out
    raise TypeError(
        f"save: expected an Approximation or a control.StateSpace, got {type(obj).__name__}"
    )


def _ss_dict(sys) -> dict:
    dt = sys.dt
    return {
        "A": np.asarray(sys.A, float).tolist(),
        "B": np.asarray(sys.B, float).tolist(),
        "C": np.asarray(sys.C, float).tolist(),
        "D": np.asarray(sys.D, float).tolist(),
        "dt": 0.0 if dt in (None, 0) else float(dt),
    }


def save(obj, path, *, target: str | None = None) -> Path:
    """Write an ``Approximation`` or a ``StateSpace`` to ``.json`` or ``.mat``.

    Parameters
    ----------
    obj : Approximation, control.StateSpace or FracTF
        What to save. A FracTF: .json, exact exponents and its dead time (``delay``); an
        integer-order one also .mat, as MATLAB's ``num``, ``den`` and ``InputDelay``
        (``tf(num, den, 'InputDelay', InputDelay)``). Approximations keep
        poles, residues, direct term, band, method, order, error (a loop-weighted
        fit's ``LoopFitError`` with ``bound_y``, ``bound_u``; its ``bound`` object is
        not stored) and info, plus a realisation with one state per pole: the
        balanced one, or the modal one when balancing would drop states (Hankel
        singular values below ``n eps HSV_1``); discrete models also get their
        second-order sections ``sos``. Whatever is saved loads back bit-exact.
    path : str or Path
        Destination; the suffix ``.json`` or ``.mat`` selects the format.
    target : str, optional
        Description of what was approximated (e.g. ``"C1 = 1/Q(8.2057, 20)"``),
        stored in the metadata (default: ``obj.info["target"]`` if present).

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    if isinstance(obj, FracTF):  # exact exponents and delay (realize/_exact_files.py)
        return save_fractf(obj, path, target)
    suffix = path.suffix.lower()
    if suffix not in (".json", ".mat"):
        raise ValueError(f"path: the file name must end in .json or .mat, got {str(path)!r}")
    data = _payload(obj, target)
    data["format_version"] = FORMAT_VERSION
    data["fracapprox_version"] = __version__
    if suffix == ".json":
        path.write_text(json.dumps(data, indent=1))
        return path
    ss = data["ss"]
    mat = {
        "A": np.asarray(ss["A"], float).reshape(len(ss["A"]), -1) if ss["A"] else np.zeros((0, 0)),
        "B": np.asarray(ss["B"], float).reshape(-1, 1) if ss["B"] else np.zeros((0, 1)),
        "C": np.asarray(ss["C"], float).reshape(1, -1),
        "D": np.asarray(ss["D"], float).reshape(1, 1),
        "dt": ss["dt"],
        "kind": data["kind"],
        "metadata": json.dumps({k: v for k, v in data.items() if k not in ("ss", "sos")}),
    }
    if "sos" in data:
        mat["sos"] = np.asarray(data["sos"], float)
    if data["kind"] == "approximation":
        mat["poles"] = _uc(data["poles"]).reshape(-1, 1)
        mat["residues"] = _uc(data["residues"]).reshape(-1, 1)
        mat["direct"] = data["direct"]
        mat["band"] = np.asarray(data["band"], float).reshape(1, 2)
    scipy.io.savemat(path, mat, oned_as="column")
    return path


class _Layout(NamedTuple):
    """Where a file keeps its fields: prefixes of their names in messages, and the raw
    ``.mat`` variables (``None`` for JSON) whose copies in ``metadata`` must agree."""

    meta: str
    ss: str
    mat: dict | None


def _unreadable(path: Path, exc: BaseException) -> FracApproxError:
    """A ``.json`` file that is not UTF-8 JSON (``.mat`` files: ``matlab_files.read_mat``)."""
    return FileFields(path).error("(file)", f"not a readable fracapprox file "
                                            f"({type(exc).__name__}: {exc}); expected a JSON "
                                            f"file written by fracapprox.save")


def _parse_json(text: str, fields: FileFields, field: str) -> dict:
    try:
        data = json.loads(text)
    except RecursionError:
        raise fields.error(field, "JSON nested too deeply (not a fracapprox file)") from None
    if not isinstance(data, dict):
        raise fields.error(field, f"expected a JSON object, got a {type(data).__name__} "
                                  f"(not a readable fracapprox file)")
    return data


def _read(path: Path, fields: FileFields) -> tuple[dict, _Layout]:
    """The file's fields (unchecked) and their layout, by suffix."""
    suffix = path.suffix.lower()
    if suffix not in (".json", ".mat"):
        raise ValueError(f"path: expected a .json or .mat file, got {str(path)!r}")
    if not path.is_file():
        raise FileNotFoundError(f"path: no such file {str(path)!r}")
    if suffix == ".json":
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise _unreadable(path, exc) from None
        try:
            return _parse_json(text, fields, "(file)"), _Layout("", "ss.", None)
        except ValueError as exc:  # json.JSONDecodeError
            if isinstance(exc, FracApproxError):
                raise
            raise _unreadable(path, exc) from None
    m = read_mat(path)
    if "metadata" not in m:
        # a MATLAB-made file (A, B, C, D, dt only) would be one more branch here
        raise fields.error("metadata", "missing: not a file written by fracapprox.save")
    try:
        meta = _parse_json(fields.text("metadata", m["metadata"]), fields, "metadata")
    except ValueError as exc:
        if isinstance(exc, FracApproxError):
            raise
        raise fields.error("metadata", f"not valid JSON ({exc})") from None
    if "kind" in m and fields.text("kind", m["kind"]) != meta.get("kind"):
        raise fields.error("kind", f"the .mat variable ({fields.text('kind', m['kind'])!r}) "
                                   f"differs from metadata.kind ({meta.get('kind')!r})")
    meta["ss"] = {k: m[k] for k in ("A", "B", "C", "D", "dt") if k in m}
    if "sos" in m:
        meta["sos"] = m["sos"]
    return meta, _Layout("metadata.", "", m)


def _load_approximation(data: dict, fields: FileFields, where: _Layout):
    from ..approx._result import Approximation, ApproximationError

    f, get = where.meta, fields.require
    p, r, d = fields.poles_residues(get(data, "poles", f + "poles"),
                                    get(data, "residues", f + "residues"),
                                    get(data, "direct", f + "direct"), prefix=f)
    band = fields.band(f + "band", get(data, "band", f + "band"))
    method = fields.text(f + "method", get(data, "method", f + "method"))
    if "order" in data:
        fields.order(f + "order", data["order"], p.size)
    err = fields.error_fields(f + "error", data.get("error"))
    info = data.get("info") or {}
    if not isinstance(info, dict):
        raise fields.error(f + "info", f"expected an object, got {type(info).__name__}")
    target = fields.text(f + "target", data.get("target"), optional=True)
    if where.mat is not None:  # the MATLAB variables and their metadata copies agree
        m = where.mat
        for name, value in (("poles", p), ("residues", r)):
            fields.same(name, fields.complex_vector(name, get(m, name)), value)
        fields.same("direct", np.array([fields.real("direct", get(m, "direct"))]), np.array([d]))
        fields.same("band", np.asarray(fields.band("band", get(m, "band"))), np.asarray(band))
    sys = fields.statespace(get(data, "ss", "ss"), where.ss)
    fields.realisation_matches(sys, p, r, d, band, where.ss)
    info = dict(info)
    if target is not None:
        info.setdefault("target", target)  # so that save(load(f)) keeps it
    if err is None:
        error = None
    elif any(k in err for k in LOOP_ERROR_FIELDS):  # a loop-weighted fit's bounds
        from ..approx._result import LoopFitError

        error = LoopFitError(**err)  # (its ``bound`` object is not stored: None)
    else:
        error = ApproximationError(**err)
    return Approximation.from_pole_residue(p, r, d, band=band, method=method, error=error,
                                           info=info)


def _load_statespace(data: dict, fields: FileFields, where: _Layout) -> control.StateSpace:
    sys = fields.statespace(fields.require(data, "ss", "ss"), where.ss)
    if "sos" in data:
        if sys.dt in (0, None):
            raise fields.error("sos", "second-order sections in a continuous-time file")
        fields.sections_match("sos", data["sos"], sys)
    return sys


#: What a file holds (its ``kind``) -> the function that checks and builds it. A new kind of
#: file is one entry here (and one branch in ``_payload`` for :func:`save`).
def _load_fractf(data: dict, fields: FileFields, where: _Layout):
    T = read_fractf(data, fields.path)
    if where.mat is not None:  # MATLAB's num, den, InputDelay equal the metadata's FracTF
        check_matlab_tf(T, where.mat, fields)
    return T


_LOADERS = {"approximation": _load_approximation, "statespace": _load_statespace,
            "fractf": _load_fractf}


def load(path: str | Path):
    """Read a file written by :func:`save`, checking every field.

    Every field is checked before it is used (see
    :mod:`fracapprox.realize._file_checks`): numbers finite and of the documented
    shapes (SISO), ``dt`` 0 or a positive sample time, conjugate pole pairs,
    ``band`` ordered, numeric error fields, integer ``order`` and ``format_version``;
    FracTF files: finite numeric coefficients, exponents ``"p/q"`` within
    ``|p/q| <= 1000``, ``q <= 10000``; MATLAB-style files: real matrices, ``dt``
    (never ``Ts`` alone). Copies must agree: in a ``.mat`` file
    the variables ``poles, residues, direct, band`` equal their copies in
    ``metadata`` bit for bit, and the stored ``A, B, C, D`` have the response of
    the poles and residues (a discrete model's ``sos`` the response of ``A, B,
    C, D``); an edited copy is refused rather than silently overridden.

    Returns
    -------
    Approximation, control.StateSpace or FracTF
        (A FracTF for exact files; a StateSpace for MATLAB's A, B, C, D, dt.)
        An ``Approximation`` (same poles, residues, direct term, band, method,
        error, a ``LoopFitError`` with ``bound_y``, ``bound_u`` for a loop fit, its
        ``bound`` None; info; the saved ``target`` description is in ``info["target"]``,
        so saving it again keeps it) for approximation files, a ``StateSpace``
        otherwise (with ``dt`` for discrete models). Values are bit-exact copies
        of what :func:`save` wrote.

    Raises
    ------
    FileNotFoundError
        Missing file.
    ValueError
        Suffix other than ``.json`` or ``.mat``.
    FracApproxError
        Unreadable content, or a field missing, malformed or inconsistent; the
        message names the file and the field (``ss.A`` in JSON, ``A`` or
        ``metadata.band`` in ``.mat``).
    """
    path = Path(path)
    if is_plain_mat(path):  # MATLAB's A, B, C, D (+ dt), no metadata (realize/_matlab_files.py)
        return read_matlab_ss(path)
    fields = FileFields(path)
    data, where = _read(path, fields)
    kind = fields.text(where.meta + "kind", fields.require(data, "kind", where.meta + "kind"))
    if "format_version" in data:  # files from before the field: the first layout
        fields.format_version(where.meta + "format_version", data["format_version"],
                              FRACTF_FORMAT_VERSION if kind == "fractf" else FORMAT_VERSION)
    if kind not in _LOADERS:
        raise fields.error(where.meta + "kind", f"unknown kind {kind!r}; expected one of "
                                                f"{sorted(_LOADERS)}")
    return _LOADERS[kind](data, fields, where)


# ------------------------------------------------------------------------- C
