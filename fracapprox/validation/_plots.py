"""Bode plots of exact and approximated systems together: :func:`bode_plot`.

Built on python-control's ``bode_plot`` (magnitude and phase panels, drawn
from :func:`fracapprox.frd` of each system, so a ``FracTF`` is drawn from
its exact response) and matplotlib (a third panel with the relative error
``|H_k(jw) / H_ref(jw) - 1|`` of every system against the reference, and the
fit band shaded on all panels).
"""

from __future__ import annotations

import control
import numpy as np

from ..approx._result import Approximation
from ..exact._fractf import FracTF
from ..exact._frequency_data import frd

__all__ = ["bode_plot", "BODE_POINTS"]

#: Log-spaced frequencies of the default grid.
BODE_POINTS = 600


def _label(H, k: int) -> str:
    if isinstance(H, FracTF):
        return "exact"
    if isinstance(H, Approximation):
        return f"order {H.order} ({H.method})"
    name = getattr(H, "name", None)
    return str(name) if name else f"system {k + 1}"


def _labels(systems, label) -> list[str]:
    """One label per system: ``label`` (python-control's ``label=``: a string for one
    system, a list of strings for several) or the defaults of :func:`_label`, made distinct
    by the position of the system (``order 6 (loop) #2``, ``order 6 (loop) #3``) when two
    defaults coincide."""
    if label is not None:
        names = [label] if isinstance(label, str) else list(label)
        if len(names) != len(systems) or not all(isinstance(x, str) for x in names):
            raise ValueError(f"label: give one string per system ({len(systems)}), "
                             f"got {label!r}")
        return names
    names = [_label(H, k) for k, H in enumerate(systems)]
    return [f"{x} #{k + 1}" if names.count(x) > 1 else x for k, x in enumerate(names)]


def _band(systems, band) -> tuple[float, float] | None:
    if band is not None:
        try:
            lo, hi = (float(x) for x in band)
        except (TypeError, ValueError):
            raise TypeError(f"band must be a pair (w_low, w_high) in rad/s, got {band!r}") from None
        if not 0 < lo < hi < np.inf:
            raise ValueError(f"band must satisfy 0 < w_low < w_high < inf, got {band!r}")
        return lo, hi
    bands = [H.band for H in systems if isinstance(H, Approximation)]
    if not bands:
        return None
    return min(b[0] for b in bands), max(b[1] for b in bands)


def bode_plot(*systems, omega=None, band=None, label=None):
    """Bode plot of exact and approximated systems, with their relative error and the fit band.

    Parameters
    ----------
    *systems : FracTF, Approximation, control.LTI or callable
        Systems to overlay. The first ``FracTF`` is the reference of the error
        panel (the first system if there is none).
    omega : array_like, optional
        Frequencies (rad/s). Default: ``BODE_POINTS`` log-spaced points over
        the band widened by a decade on each side, or ``[1e-3, 1e3]`` without
        a band.
    band : (float, float), optional
        Band to shade (rad/s). Default: the band of the Approximations given
        (their union), none without them.
    label : str or list of str, optional
        Legend labels, one per system (python-control's ``label=`` of
        ``control.bode_plot``). Default: ``"exact"`` for a ``FracTF``,
        ``"order n (method)"`` for an Approximation, the ``name`` of a python-control
        system, ``"system k"`` otherwise; two defaults that coincide (two fits of the
        same order and method) get the position of the system appended (``"order 6
        (loop) #2"``, ``"order 6 (loop) #3"``).

    Returns
    -------
    matplotlib.figure.Figure
        Three axes: magnitude (dB) and phase (deg) from ``control.bode_plot``,
        and ``|H / H_ref - 1|`` (log scale; only with two systems or more).

    Raises
    ------
    ValueError
        ``label`` is not one string per system.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import fracapprox as fa
    >>> G = fa.plants.example1()
    >>> C1 = fa.partial_cancel(G, 20)[0]
    >>> a = fa.approximate(C1, order=6, band=(1e-2, 1e2))
    >>> fig = fa.bode_plot(C1, a, label=["C1", "6 states"])
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['C1', '6 states']
    """
    if not systems:
        raise TypeError("bode_plot: pass at least one system, e.g. bode_plot(C1, approx)")
    import matplotlib.pyplot as plt

    shade = _band(systems, band)
    if omega is None:
        lo, hi = (shade[0] / 10, shade[1] * 10) if shade else (1e-3, 1e3)
        omega = np.geomspace(lo, hi, BODE_POINTS)
    names = _labels(systems, label)
    data = [frd(H, omega, name=name) for H, name in zip(systems, names)]
    w = data[0].omega
    ref = next((k for k, H in enumerate(systems) if isinstance(H, FracTF)), 0)
    with_err = len(systems) > 1
    fig, axs = plt.subplots(3 if with_err else 2, 1, sharex=True, figsize=(8, 8 if with_err else 6),
                            squeeze=False)
    control.bode_plot(data, ax=axs[:2], dB=True, deg=True, title="")
    if with_err:
        axs[1, 0].set_xlabel("")
        href = data[ref].frdata[0, 0]
        ax = axs[2, 0]
        colors = [line.get_color() for line in axs[0, 0].get_lines()]
        for k, d in enumerate(data):
            if k == ref:
                continue
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.abs(d.frdata[0, 0] / href - 1)
            ax.loglog(w, rel, color=colors[k] if k < len(colors) else None, label=d.sysname)
        ax.set_ylabel(f"|H / H_{data[ref].sysname} - 1|")
        ax.set_xlabel("Frequency [rad/sec]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in axs[:, 0]:
        if shade:
            ax.axvspan(shade[0], shade[1], color="0.92", zorder=0)
    axs[0, 0].legend(fontsize=8)
    if shade:
        fig.suptitle(f"shaded: fit band [{shade[0]:.3g}, {shade[1]:.3g}] rad/s", fontsize=9)
    return fig
