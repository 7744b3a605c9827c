"""Export of approximants: second-order sections, JSON / MAT files, a C header.

* :func:`to_sos`: a discrete ``StateSpace`` as scipy second-order sections
  (``scipy.signal.zpk2sos``, zeros from python-control / SLICOT, poles from
  ``eig(A)``, gain matched at one point of the unit circle) - the form that
  stays usable in single precision.
* :func:`save` / :func:`load`: ``.json`` (every float written with ``repr``,
  which round-trips exactly; complex values as ``[re, im]``) with metadata
  (target, band, method, order, error, library version), and ``.mat``
  (``scipy.io.savemat``) with MATLAB-friendly names ``A, B, C, D`` (and
  ``sos``, ``dt`` for discrete models; ``poles``, ``residues``, ``direct``
  for approximations).
* :func:`export_c`: a self-contained C99 header with the SOS coefficients
  (``%.17g``, exact in double) and a transposed direct-form II filter.
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import control
import numpy as np
import scipy.io
import scipy.signal

from .exceptions import AccuracyWarning, FracApproxError
from .improper import approximant_ss, check_finite_ss

__all__ = ["to_sos", "save", "load", "export_c", "FORMAT_VERSION"]

#: Version of the file layout written by :func:`save`.
FORMAT_VERSION = 1


def _lib_version() -> str:
    from . import __version__

    return __version__


def _discrete_ss(sys_d) -> control.StateSpace:
    if isinstance(sys_d, control.TransferFunction):
        sys_d = control.ss(sys_d)
    if not isinstance(sys_d, control.StateSpace):
        raise TypeError(
            f"sys_d: expected a discrete control.StateSpace (see fracapprox.discretize), "
            f"got {type(sys_d).__name__}"
        )
    if sys_d.ninputs != 1 or sys_d.noutputs != 1:
        raise ValueError(
            f"sys_d must be SISO (one input, one output), got {sys_d.ninputs} inputs and "
            f"{sys_d.noutputs} outputs; export each channel separately"
        )
    if sys_d.dt in (0, None) or sys_d.dt is True:
        raise ValueError(
            "sys_d must be discrete-time with a numeric dt; discretise first with "
            "fracapprox.discretize(sys, dt)"
        )
    return sys_d


def _split(roots: np.ndarray):
    roots = np.asarray(roots, dtype=complex)
    tol = 1e-10 * np.maximum(1.0, np.abs(roots))
    real = list(roots[np.abs(roots.imag) <= tol].real)
    upper = list(roots[roots.imag > tol])
    return real, upper


def _take_nearest(pool: list, target) -> complex | None:
    if not pool:
        return None
    j = int(np.argmin([abs(x - target) for x in pool]))
    return pool.pop(j)


def _sections_from_zpk(z, p, k) -> np.ndarray:
    """Sections with first-order factors for real poles, second-order for conjugate pairs.

    Real poles are not combined in pairs (unlike ``scipy.signal.zpk2sos``): with a
    small ``dt`` the poles crowd near ``z = 1`` and the pair polynomial
    ``1 - (p1 + p2) z^-1 + p1 p2 z^-2`` loses ``eps / |p1 - p2|`` of relative
    accuracy in its roots (measured: 0.5 % at low frequency for a 14-pole
    canceller at ``dt = 1e-4``), while a first-order factor ``1 - p z^-1`` keeps
    ``1 - p`` to ``eps / (1 - p)``. Each pole takes the nearest remaining zero.
    """
    rp, cp = _split(p)
    rz, cz = _split(z)
    # poles closest to the unit circle first (scipy's convention)
    cp.sort(key=lambda x: -abs(x))
    rp.sort(key=lambda x: -abs(x))
    rows = []
    for pk in cp:
        den = [1.0, -2 * pk.real, abs(pk) ** 2]
        zk = _take_nearest(cz, pk)
        if zk is not None:
            num = [1.0, -2 * zk.real, abs(zk) ** 2]
        else:
            z1 = _take_nearest(rz, pk.real)
            z2 = _take_nearest(rz, pk.real)
            num = np.real(np.poly([x for x in (z1, z2) if x is not None])).tolist()
            # fewer zeros than poles: (z - z1) / (z^2 + ...) = (z^-1 - z1 z^-2) / (1 + ...)
            num = [0.0] * (3 - len(num)) + num
        rows.append(list(num) + den)
    while rp:
        pk = rp.pop(0)
        zk = _take_nearest(rz, pk)
        if zk is None and cz and rp:
            zc = cz.pop(0)
            p2 = rp.pop(0)
            rows.append([1.0, -2 * zc.real, abs(zc) ** 2, 1.0, -(pk + p2), pk * p2])
            continue
        # (z - zk) / (z - pk) = (1 - zk z^-1) / (1 - pk z^-1); 1 / (z - pk) = z^-1 / (1 - pk z^-1)
        num = [1.0, -zk, 0.0] if zk is not None else [0.0, 1.0, 0.0]
        rows.append(num + [1.0, -pk, 0.0])
    if rz or cz:
        raise FracApproxError(
            f"sys_d has more zeros ({len(z)}) than poles ({len(p)}): not causal"
        )
    if not rows:
        rows.append([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    sos = np.array(rows, dtype=float)
    sos[0, :3] *= k
    return sos


def to_sos(sys_d) -> np.ndarray:
    """Second-order sections of a discrete SISO model.

    Parameters
    ----------
    sys_d : control.StateSpace
        Discrete-time model (``dt > 0``).

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        Rows ``[b0, b1, b2, 1, a1, a2]`` as in ``scipy.signal.sosfilt``:
        one section per conjugate pole pair and one first-order section
        (``b2 = a2 = 0``) per real pole (see :func:`_sections_from_zpk` for
        why real poles are not paired), gain in the first section.

    Notes
    -----
    Poles are ``eig(A)``, zeros the invariant zeros (python-control
    ``zeros``, SLICOT AB08ND), the gain is matched to the state-space
    response at a point of the unit circle away from poles and zeros.

    Warns
    -----
    AccuracyWarning
        If the SOS response deviates from ``sys_d`` by more than ``SOS_RTOL``
        (relative, 40 log-spaced points of the unit circle, checked on every call).
    """
    sys_d = _discrete_ss(sys_d)
    check_finite_ss(sys_d, "sys_d")
    A = np.asarray(sys_d.A, dtype=float)
    p = np.linalg.eigvals(A) if A.size else np.zeros(0, dtype=complex)
    z = np.asarray(control.zeros(sys_d), dtype=complex) if A.size else np.zeros(0, dtype=complex)
    z = z[np.isfinite(z)]
    best = None
    for theta in np.linspace(0.3, 2.8, 11):
        z0 = np.exp(1j * theta)
        dist = min(np.min(np.abs(z0 - p)) if p.size else 1, np.min(np.abs(z0 - z)) if z.size else 1)
        if best is None or dist > best[0]:
            best = (dist, z0)
    z0 = best[1]
    h0 = complex(np.asarray(sys_d(z0)).ravel()[0])
    # H(z) = k prod(z - z_i) / prod(z - p_i); in z^-1 sections the extra z^(n_p - n_z) is a delay
    ratio = np.exp(np.sum(np.log(z0 - z)) - np.sum(np.log(z0 - p)))
    k = (h0 / ratio).real
    sos = _sections_from_zpk(z, p, k)
    _check_sos(sos, sys_d)
    return sos


#: :func:`to_sos` warns when its sections deviate from the state space by more than this
#: (pointwise relative error on the unit circle; measured 2e-12 .. 7e-9 for canceller fits of
#: order 6 .. 20 at dt = 1e-2 .. 1e-5).
SOS_RTOL = 1e-6


def _check_sos(sos: np.ndarray, sys_d) -> float:
    """Max relative deviation of the SOS response from ``sys_d`` on 40 points of the unit circle."""
    theta = np.geomspace(1e-6, 3.1, 40)
    _, h = scipy.signal.sosfreqz(sos, worN=theta)
    ref = np.asarray(sys_d(np.exp(1j * theta))).ravel()
    floor = 1e-12 * max(float(np.max(np.abs(ref))), 1e-300)
    err = float(np.max(np.abs(h - ref) / np.maximum(np.abs(ref), floor)))
    if not err <= SOS_RTOL:
        warnings.warn(
            f"to_sos: the second-order sections deviate from the state space by {err:.2e} "
            f"(relative, on the unit circle); the zeros/poles of sys_d are ill-conditioned "
            f"(check its minimality, e.g. fracapprox.reduce before discretising)",
            AccuracyWarning,
            stacklevel=3,
        )
    return err


# ------------------------------------------------------------------- save / load
def _c(a) -> list:
    a = np.asarray(a, dtype=complex).ravel()
    return [[float(x.real), float(x.imag)] for x in a]


def _uc(lst) -> np.ndarray:
    return np.array([complex(re, im) for re, im in lst], dtype=complex)


def _error_dict(err):
    if err is None:
        return None
    names = ("max_db", "w_db", "max_deg", "w_deg", "max_rel", "w_rel")
    out = {n: float(getattr(err, n)) for n in names if hasattr(err, n)}
    if hasattr(err, "omega"):
        out["omega"] = [float(x) for x in np.asarray(err.omega)]
    return out


def _error_obj(d):
    if d is None:
        return None
    try:
        from .approx.result import ApproximationError

        return ApproximationError(
            d["max_db"], d["w_db"], d["max_deg"], d["w_deg"], d["max_rel"], d["w_rel"],
            np.asarray(d.get("omega", []), dtype=float),
        )
    except (ImportError, KeyError, TypeError):
        return d


def _payload(obj, target=None) -> dict:
    if all(hasattr(obj, a) for a in ("poles", "residues", "direct", "band", "method")):
        info = getattr(obj, "info", {}) or {}
        target = target or getattr(obj, "target", None) or info.get("target")
        sys = approximant_ss(obj)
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
            "info": json.loads(json.dumps(info, default=str)),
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


def _ss_from(d) -> control.StateSpace:
    n = len(d["A"])
    A = np.asarray(d["A"], float).reshape(n, n)
    B = np.asarray(d["B"], float).reshape(n, -1) if n else np.zeros((0, 1))
    C = np.asarray(d["C"], float).reshape(-1, n) if n else np.zeros((1, 0))
    D = np.atleast_2d(np.asarray(d["D"], float))
    dt = float(d.get("dt", 0.0))
    return control.ss(A, B, C, D, dt) if dt > 0 else control.ss(A, B, C, D)


def save(obj, path, *, target: str | None = None) -> Path:
    """Write an ``Approximation`` or a ``StateSpace`` to ``.json`` or ``.mat``.

    Parameters
    ----------
    obj : Approximation or control.StateSpace
        What to save. Approximations keep poles, residues, direct term, band,
        method, order, error and info, plus their balanced realisation;
        discrete models also get their second-order sections ``sos``.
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
    suffix = path.suffix.lower()
    if suffix not in (".json", ".mat"):
        raise ValueError(f"path: the file name must end in .json or .mat, got {str(path)!r}")
    data = _payload(obj, target)
    data["format_version"] = FORMAT_VERSION
    data["fracapprox_version"] = _lib_version()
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


def _read(path: Path) -> dict:
    suffix = path.suffix.lower()
    if suffix not in (".json", ".mat"):
        raise ValueError(f"path: expected a .json or .mat file, got {str(path)!r}")
    if not path.is_file():
        raise FileNotFoundError(f"path: no such file {str(path)!r}")
    try:
        if suffix == ".json":
            data = json.loads(path.read_text())
            if not isinstance(data, dict):
                raise TypeError(f"expected a JSON object, got a {type(data).__name__}")
            return data
        m = scipy.io.loadmat(path, squeeze_me=False)
        meta = json.loads(str(np.asarray(m["metadata"]).ravel()[0]))
        A = np.asarray(m["A"], float)
        n = A.shape[0] if A.size else 0
        meta["ss"] = {
            "A": A.reshape(n, n).tolist(),
            "B": np.asarray(m["B"], float).reshape(n, 1).tolist(),
            "C": np.asarray(m["C"], float).reshape(1, n).tolist(),
            "D": np.asarray(m["D"], float).reshape(1, 1).tolist(),
            "dt": float(np.asarray(m["dt"]).ravel()[0]),
        }
        if "sos" in m:
            meta["sos"] = np.asarray(m["sos"], float).tolist()
        return meta
    except (OSError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise FracApproxError(
            f"path: {str(path)!r} is not a readable fracapprox file ({type(exc).__name__}: {exc})"
        ) from None


def load(path: str | Path):
    """Read a file written by :func:`save`.

    Returns
    -------
    Approximation or control.StateSpace
        An ``Approximation`` (same poles, residues, direct term, band, method,
        error, info; the saved ``target`` description is in ``info["target"]``,
        so saving it again keeps it) for approximation files, a ``StateSpace``
        otherwise (with ``dt`` for discrete models).

    Raises
    ------
    FileNotFoundError
        Missing file.
    FracApproxError
        Wrong suffix or unreadable content.
    """
    path = Path(path)
    data = _read(path)
    kind = data.get("kind")
    try:
        if kind == "approximation":
            from .approx.result import Approximation

            info = dict(data.get("info") or {})
            if data.get("target") is not None:
                info.setdefault("target", data["target"])  # so that save(load(f)) keeps it
            return Approximation.from_pole_residue(
                _uc(data["poles"]), _uc(data["residues"]), float(data["direct"]),
                band=tuple(data["band"]), method=data["method"],
                error=_error_obj(data.get("error")), info=info,
            )
        if kind == "statespace":
            return _ss_from(data["ss"])
    except (KeyError, TypeError, ValueError) as exc:
        raise FracApproxError(
            f"path: {str(path)!r} is missing or has bad fields ({type(exc).__name__}: {exc})"
        ) from None
    raise FracApproxError(f"path: {str(path)!r} has unknown kind {kind!r}")


# ------------------------------------------------------------------------- C
def export_c(sys_d, path, name: str = "canceller") -> Path:
    """Write a C99 header with the second-order sections of a discrete model.

    Parameters
    ----------
    sys_d : control.StateSpace or numpy.ndarray
        Discrete model (converted with :func:`to_sos`) or an SOS array.
    path : str or Path
        Header file to write (``.h``).
    name : str
        C identifier prefix (letters, digits, underscore).

    Returns
    -------
    pathlib.Path

    Notes
    -----
    The header defines ``<NAME>_NSECTIONS``, ``<NAME>_DT`` (when known),
    ``static const double <name>_sos[N][6]`` and, for each call,
    ``double <name>_step(<name>_state *st, double x)`` (transposed
    direct-form II per section, as ``scipy.signal.sosfilt``) plus
    ``<name>_reset``. Coefficients are printed with ``%.17g``: exact in double.
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ValueError(f"name must be a C identifier (letters, digits, _), got {name!r}")
    dt = None
    if isinstance(sys_d, np.ndarray):
        sos = np.atleast_2d(np.asarray(sys_d, dtype=float))
        if sos.ndim != 2 or sos.shape[1] != 6:
            raise ValueError(f"sos: expected an (n, 6) array, got shape {sos.shape}")
        if np.all(np.isfinite(sos)) and not np.all(sos[:, 3] == 1.0):
            raise ValueError("sos: every row must be normalised with a0 = 1 (column 3), "
                             "as scipy.signal.zpk2sos / fracapprox.to_sos return them")
    else:
        sys_d = _discrete_ss(sys_d)
        dt = float(sys_d.dt)
        sos = to_sos(sys_d)
    if not np.all(np.isfinite(sos)):
        raise ValueError(
            "sos: coefficients must be finite (NaN or inf found); check the discretisation "
            "(fracapprox.discretize) of a stable model"
        )
    up = name.upper()
    rows = ",\n".join(
        "    {" + ", ".join(f"{v:.17g}" for v in row) + "}" for row in sos
    )
    n = sos.shape[0]
    text = f"""/* {name}: discrete-time filter as {n} second-order sections.
 * Generated by fracapprox {_lib_version()}. Rows: b0 b1 b2 a0 a1 a2 (a0 = 1),
 * y = H(z) x with H = prod (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
 * Transposed direct form II per section (as scipy.signal.sosfilt). */
#ifndef {up}_H
#define {up}_H

#define {up}_NSECTIONS {n}
{f"#define {up}_DT {dt:.17g}" if dt is not None else ""}

static const double {name}_sos[{up}_NSECTIONS][6] = {{
{rows}
}};

typedef struct {{
    double z[{up}_NSECTIONS][2];
}} {name}_state;

static inline void {name}_reset({name}_state *st)
{{
    for (int i = 0; i < {up}_NSECTIONS; ++i) {{
        st->z[i][0] = 0.0;
        st->z[i][1] = 0.0;
    }}
}}

static inline double {name}_step({name}_state *st, double x)
{{
    for (int i = 0; i < {up}_NSECTIONS; ++i) {{
        const double *c = {name}_sos[i];
        double y = c[0] * x + st->z[i][0];
        st->z[i][0] = c[1] * x - c[4] * y + st->z[i][1];
        st->z[i][1] = c[2] * x - c[5] * y;
        x = y;
    }}
    return x;
}}

#endif /* {up}_H */
"""
    path = Path(path)
    path.write_text(text)
    return path

