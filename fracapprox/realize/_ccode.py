"""A self-contained C99 header with the second-order sections: :func:`export_c`.

Coefficients are written with ``%.17g`` (exact in double; ``%.9g`` of the float
values, exact in float, with ``precision="float"``) and each section runs as a
transposed direct-form II filter, as ``scipy.signal.sosfilt``. The sections, run in the
header's precision, are measured against the double model (:class:`PrecisionError`):
the result carries it, the header states it, and an ``AccuracyWarning`` says when it
exceeds the fit's own error.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from .._version import __version__
from ..exceptions import AccuracyWarning
from ._discrete_error import (
    FREQ_POINTS,
    PrecisionError,
    error_band,
    rel_error,
    ss_freq,
    ss_step,
    step_error,
    step_window,
)
from ._sections import _discrete_ss, to_sos

__all__ = ["export_c", "HeaderPath", "PRECISIONS", "precision_error"]

#: Precision of the header -> (C type, numpy type, digits that print it exactly, suffix).
PRECISIONS = {"double": ("double", np.float64, 17, ""), "float": ("float", np.float32, 9, "f")}


class HeaderPath(type(Path())):
    """The path of the written header, with its :class:`PrecisionError` as
    ``precision_error`` (a ``pathlib.Path`` otherwise)."""

    precision_error: PrecisionError | None = None


def _literal(v: float, digits: int, suffix: str) -> str:
    """A C floating literal (``1.0f``, never ``1f``) printing ``v`` exactly."""
    text = f"{v:.{digits}g}"
    if suffix and not any(ch in text for ch in ".en"):
        text += ".0"
    return text + suffix


def precision_error(sos: np.ndarray, sys_d=None, precision: str = "double", band=None,
                    fit_error: float | None = None) -> PrecisionError:
    """:class:`PrecisionError` of the sections ``sos`` run in ``precision``.

    The sections (coefficients rounded to ``precision``, arithmetic in it: numpy
    ``float32`` runs ``scipy.signal.sosfilt`` in single precision, the loop of the C code)
    against the double discrete state space ``sys_d`` (the double sections when it is not
    given: an SOS array).
    """
    import scipy.signal

    real = PRECISIONS[precision][1]
    sos_p = sos.astype(real)
    if sys_d is not None:
        dt = float(sys_d.dt)
        A, B, C, D = (np.asarray(x, dtype=float) for x in (sys_d.A, sys_d.B, sys_d.C, sys_d.D))
        poles_z = np.linalg.eigvals(A) if A.size else np.zeros(0)
    else:  # per sample: dt = 1, the poles of the sections
        dt = 1.0
        poles_z = np.concatenate([np.roots(r[3:]) for r in sos]) if len(sos) else np.zeros(0)
    n = step_window(poles_z, dt)
    y_p = scipy.signal.sosfilt(sos_p, np.ones(n, dtype=real))
    y_ref = (ss_step(A, B, C, D, n) if sys_d is not None
             else scipy.signal.sosfilt(sos, np.ones(n)))
    step_abs, step_rel = step_error(y_p, y_ref)
    poles_s = np.log(np.asarray(poles_z, dtype=complex)[poles_z != 0]) / dt  # real z < 0 too
    wb, wh = error_band(band, poles_s, dt)
    w = np.geomspace(wb, wh, FREQ_POINTS)
    z = np.exp(1j * w * dt)
    _, h_p = scipy.signal.sosfreqz(sos_p.astype(float), worN=w * dt)
    h_ref = (ss_freq(A, B, C, D, z) if sys_d is not None
             else scipy.signal.sosfreqz(sos, worN=w * dt)[1])
    q, w_q = rel_error(h_p, h_ref, w)
    return PrecisionError(precision, step_max_abs=step_abs, step_rel=step_rel,
                          t_end=(n - 1) * dt, freq_max_rel=q, w_rel=w_q, band=(wb, wh),
                          fit_error=fit_error)


def export_c(sys_d, path, name: str = "canceller", *, precision: str = "double",
             fit_error: float | None = None) -> HeaderPath:
    """Write a C99 header with the second-order sections of a discrete model.

    Parameters
    ----------
    sys_d : control.StateSpace or numpy.ndarray
        Discrete model (converted with :func:`to_sos`) or an SOS array.
    path : str or Path
        Header file to write (``.h``).
    name : str
        C identifier prefix (letters, digits, underscore).
    precision : {"double", "float"}
        C type of the coefficients, the state and the arithmetic. ``"float"`` is for
        targets without a double FPU; its sections are measured against the double
        model (``precision_error`` of the result).
    fit_error : float, optional
        The error the model already carries, relative (the fit's
        ``Approximation.error.max_rel``); default: the one :func:`fracapprox.discretize`
        recorded (``sys_d.discretization_error.fit_error``), if any.

    Returns
    -------
    HeaderPath
        The header's path (a ``pathlib.Path``) with ``precision_error``
        (:class:`~fracapprox.realize._discrete_error.PrecisionError`): step response
        (max abs and relative difference over ``[0, t_end]``) and frequency response
        (max relative difference over the band) of the sections in ``precision``
        against the double model. The header's first comment states it too.

    Raises
    ------
    ValueError
        A bad name or precision, non-finite or unnormalised sections, coefficients
        beyond the range of ``float``.

    Warns
    -----
    AccuracyWarning
        If the precision error (``max_rel``, the larger relative step or frequency
        error) exceeds ``fit_error``: the header is less accurate than the fit.

    Notes
    -----
    The header defines ``<NAME>_NSECTIONS``, ``<NAME>_DT`` (when known),
    ``static const double <name>_sos[N][6]`` and, for each call,
    ``double <name>_step(<name>_state *st, double x)`` (transposed
    direct-form II per section, as ``scipy.signal.sosfilt``) plus
    ``<name>_reset`` (``float`` throughout with ``precision="float"``).
    Coefficients are printed with ``%.17g``: exact in double (``%.9g`` of the
    ``float`` values: exact in float). Rounding in float (unit roundoff ``2^-24``,
    about ``6e-8``) is amplified by the sections' sensitivity, largest for poles near
    ``z = 1`` (a slow band edge at a fast rate): Example 1's canceller, 7 states at
    1 kHz, is 1.5e-4 off in its step response (Higham, below, ch. 2-3).

    References
    ----------
    N. J. Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., SIAM,
    2002, ch. 2 (floating point arithmetic) and 3 (error analysis of sums and products).
    A. V. Oppenheim and R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed.,
    Pearson, 2010, sec. 6.8-6.9 (coefficient quantisation of cascade sections).

    Examples
    --------
    >>> import warnings, fracapprox as fa
    >>> a = fa.approximate(fa.partial_cancel(fa.plants.example1(), 20)[0], order=7)
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", fa.SamplingWarning)
    ...     sys_d = fa.discretize(a, 1e-3)
    >>> h = fa.export_c(sys_d, "c1_float.h", precision="float")
    >>> e = h.precision_error
    >>> print(f"step {e.step_max_abs:.1e}, frequency {e.freq_max_rel:.1e}")
    step 1.5e-04, frequency 5.6e-04
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ValueError(f"name must be a C identifier (letters, digits, _), got {name!r}")
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {tuple(PRECISIONS)}, got {precision!r}")
    if fit_error is not None and not (isinstance(fit_error, (int, float, np.floating))
                                      and not isinstance(fit_error, bool)
                                      and math.isfinite(fit_error) and fit_error >= 0):
        raise ValueError(f"fit_error must be a relative error >= 0, got {fit_error!r}")
    dt = None
    model = None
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
        model = sys_d
    if not np.all(np.isfinite(sos)):
        raise ValueError(
            "sos: coefficients must be finite (NaN or inf found); check the discretisation "
            "(fracapprox.discretize) of a stable model"
        )
    ctype, real, digits, suffix = PRECISIONS[precision]
    with np.errstate(over="ignore"):
        sos_p = sos.astype(real)
    if not np.all(np.isfinite(sos_p)):
        raise ValueError(f"sos: coefficients beyond the range of {ctype} "
                         f"(up to {np.max(np.abs(sos)):.3g}); export in double")
    recorded = getattr(model, "discretization_error", None)
    if fit_error is None and recorded is not None:
        fit_error = recorded.fit_error
    err = precision_error(sos, model, precision,
                          band=recorded.band if recorded is not None else None,
                          fit_error=None if fit_error is None else float(fit_error))
    if fit_error is not None and err.max_rel > fit_error:
        warnings.warn(
            f"export_c({precision!r}): the sections in {ctype} differ from the double model "
            f"by up to {err.step_rel:.2g} in the step response (relative, {err.step_max_abs:.2g}"
            f" abs) and {err.freq_max_rel:.2g} in the frequency response, more than the fit's "
            f"own error {fit_error:.2g}; export in double or fit fewer, faster states",
            AccuracyWarning, stacklevel=2)
    up = name.upper()
    rows = ",\n".join(
        "    {" + ", ".join(_literal(v, digits, suffix) for v in row) + "}" for row in sos_p
    )
    zero = _literal(0.0, digits, suffix)
    unit = "s" if dt is not None else "samples"
    wunit = "rad/s" if dt is not None else "rad/sample"
    n = sos.shape[0]
    text = f"""/* {name}: discrete-time filter as {n} second-order sections, in {ctype}.
 * Generated by fracapprox {__version__}. Rows: b0 b1 b2 a0 a1 a2 (a0 = 1),
 * y = H(z) x with H = prod (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
 * Transposed direct form II per section (as scipy.signal.sosfilt).
 * In {ctype}, against the double model: step response within {err.step_max_abs:.2e}
 * ({err.step_rel:.2e} of its peak) over [0, {err.t_end:g}] {unit}, frequency response
 * within {err.freq_max_rel:.2e} (relative) over [{err.band[0]:.3g}, {err.band[1]:.3g}] {wunit}. */
#ifndef {up}_H
#define {up}_H

#define {up}_NSECTIONS {n}
{f"#define {up}_DT {dt:.17g}" if dt is not None else ""}

static const {ctype} {name}_sos[{up}_NSECTIONS][6] = {{
{rows}
}};

typedef struct {{
    {ctype} z[{up}_NSECTIONS][2];
}} {name}_state;

static inline void {name}_reset({name}_state *st)
{{
    for (int i = 0; i < {up}_NSECTIONS; ++i) {{
        st->z[i][0] = {zero};
        st->z[i][1] = {zero};
    }}
}}

static inline {ctype} {name}_step({name}_state *st, {ctype} x)
{{
    for (int i = 0; i < {up}_NSECTIONS; ++i) {{
        const {ctype} *c = {name}_sos[i];
        {ctype} y = c[0] * x + st->z[i][0];
        st->z[i][0] = c[1] * x - c[4] * y + st->z[i][1];
        st->z[i][1] = c[2] * x - c[5] * y;
        x = y;
    }}
    return x;
}}

#endif /* {up}_H */
"""
    out = HeaderPath(path)
    out.write_text(text)
    out.precision_error = err
    return out

