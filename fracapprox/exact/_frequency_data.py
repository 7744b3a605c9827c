"""Exact frequency responses as python-control ``FrequencyResponseData``: :func:`frd`.

A ``FracTF`` is evaluated on ``s = j omega`` (principal branch of every
``s**a``, grouped Horner, as :meth:`fracapprox.FracTF.__call__`), so the
result is exact to rounding; python-control's ``bode_plot``,
``nyquist_plot``, ``feedback`` and arithmetic on ``FrequencyResponseData``
then work on the exact response. Anything else callable as ``H(s)`` (an
:class:`~fracapprox.Approximation`, a python-control system, a function)
is sampled the same way.
"""

from __future__ import annotations

import control
import numpy as np

from ._fractf import FracTF

__all__ = ["frd"]


def _check_omega(omega) -> np.ndarray:
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"omega: expected a 1-D array of frequencies in rad/s, got {type(omega).__name__}"
        ) from None
    w = np.atleast_1d(w)
    if w.ndim != 1 or w.size == 0:
        raise ValueError(f"omega: expected a non-empty 1-D array, got shape {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError("omega: frequencies must be finite and >= 0 (rad/s), e.g. "
                         "np.geomspace(1e-2, 1e3, 500)")
    if w.size > 1 and np.any(np.diff(w) <= 0):
        raise ValueError("omega: frequencies must be strictly increasing (np.sort(omega))")
    return w


def frd(H, omega, *, name: str | None = None) -> control.FrequencyResponseData:
    """Frequency response of ``H`` on ``omega`` as a ``control.FrequencyResponseData``.

    Parameters
    ----------
    H : FracTF, Approximation, control.LTI or callable
        The system; a callable must accept an array of complex ``s`` and be
        vectorised. A python-control system is evaluated by
        ``H(1j * omega)`` (its own frequency response).
    omega : array_like
        Angular frequencies (rad/s), finite, ``>= 0``, strictly increasing.
    name : str, optional
        ``sysname`` of the result (legend label in python-control's plots).

    Returns
    -------
    control.FrequencyResponseData
        SISO, ``.omega = omega``, response ``H(j omega)`` (exact for a FracTF).

    Raises
    ------
    TypeError
        ``H`` is not callable, or its values are not one complex number per frequency.
    """
    w = _check_omega(omega)
    if isinstance(H, control.FrequencyResponseData):
        raise TypeError("H: already a FrequencyResponseData; pass the system it came from")
    if isinstance(H, control.LTI):
        if H.ninputs != 1 or H.noutputs != 1:
            raise ValueError(f"H: only SISO systems are supported, got {H.noutputs}x{H.ninputs}")
        values = np.asarray(H(1j * w), dtype=complex).reshape(-1)
    elif callable(H):
        with np.errstate(divide="ignore", invalid="ignore"):
            values = np.asarray(H(1j * w), dtype=complex)
    else:
        raise TypeError(
            f"H: expected a FracTF, an Approximation, a python-control system or a callable "
            f"H(s), got {type(H).__name__}"
        )
    if values.shape != w.shape:
        raise TypeError(f"H: returned shape {values.shape} for {w.size} frequencies; it must "
                        f"be vectorised (one value per s)")
    if name is None:
        name = "exact" if isinstance(H, FracTF) else getattr(H, "name", None)
    kw = {} if name is None else {"name": str(name)}
    return control.FrequencyResponseData(values, w, **kw)
