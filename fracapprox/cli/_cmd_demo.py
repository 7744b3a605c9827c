"""``fracapprox demo``: the main job on the paper's Example 1, end to end.

Fit the canceller C1 (v = 20) at several orders -- loop-weighted fits of y and u, polished
in time, by default (``fit_in_loop(C1, G, C2, n)``), the 0.1 band fits over the
automatic band
with ``--band-fit`` -- compare the approximated loop with the exact one
(C2 = 0.1 + 0.5 s), export
the smallest order within ``DEMO_TOL`` as ``canceller.json`` / ``canceller.mat``
(and a C header of its Tustin discretisation), print a table and write
``report.txt``, ``step.png`` and ``bode.png``.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from ._common import paper_loop, progress, pyplot, time_grid

__all__ = ["add_parser", "run", "DEMO_ORDERS", "DEMO_TOL", "DEMO_DT"]

DEMO_ORDERS = (6, 8, 10, 12, 14)
#: Orders of the loop-weighted fits, polished in time (they reach the tolerance with fewer
#: states: 7 meet 1e-3 in y and u, 10 meet 1e-4).
DEMO_LOOP_ORDERS = (4, 7, 10)
DEMO_TOL = 1e-4
DEMO_DT = 1e-3


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register this subcommand on an argparse ``subparsers`` object."""
    d = subparsers.add_parser("demo", help="Example 1 end to end: fit, export, compare, plots")
    d.add_argument("--out", default="fracapprox-out", help="output directory")
    d.add_argument("--band-fit", action="store_true",
                   help="0.1 behaviour: band fits over the automatic band instead of "
                        "loop-weighted fits")
    return d


def _table(rows, exact_info, band_columns: bool) -> str:
    """The demo's table; the band error (``max dB``, ``max deg``) only for band fits. A
    polished loop fit is a minimax of the loop's step errors, which leaves directions that
    the loop does not see free: two machines reach the same loop errors (to 1e-5) with band
    errors 30 % apart (Example 1, 10 states: 1.12 dB and 0.81 dB), so that column would
    print rounding, not a property of the fit."""
    band = (f" {'max dB':>9} {'max deg':>9}", " {:>9.2e} {:>9.2e}") if band_columns else ("", "")
    head = (f"{'order':>6}{band[0]} {'max|dy|':>10} {'max|du|':>10} "
            f"{'undershoot':>10} {'settling':>9} {'peak u':>8}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['order']:>6}" + band[1].format(r["max_db"], r["max_deg"])
            + f" {r['err_y']:>10.2e} {r['err_u']:>10.2e} {r['undershoot']:>8.3f} % "
            f"{r['settling_time']:>9.2f} {r['peak_u']:>8.4f}"
        )
    e = exact_info
    blank = f" {'':>9} {'':>9}" if band_columns else ""
    lines.append(
        f"{'exact':>6}{blank} {'':>10} {'':>10} {e['Undershoot']:>8.3f} % "
        f"{e['SettlingTime']:>9.2f} {e['peak_u']:>8.4f}"
    )
    return "\n".join(lines)


def _bode(C1, approxs, band, path: Path):
    from ..validation._plots import bode_plot

    plt = pyplot()
    fig = bode_plot(C1, *approxs, band=band)
    fig.axes[0].set_ylabel("|C1| (dB)")
    fig.suptitle("Canceller C1 (Example 1, v = 20): exact and approximations; shaded: fit band")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    import numpy as np

    from ..approx import approximate
    from ..loopfit import fit_in_loop
    from ..realize._ccode import export_c
    from ..realize._files import load, save
    from ..realize._sampling import discretize
    from ..responses._loop import closed_loop
    from ..validation._comparison import compare, comparison_step_info
    from ..validation._order import loop_band

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    G, C1, C2 = paper_loop(1, 20)
    t = time_grid(40.0, 0.01)
    band = loop_band(G, C2, C1, t)
    band_fit = bool(getattr(args, "band_fit", False))
    orders = DEMO_ORDERS if band_fit else DEMO_LOOP_ORDERS
    bar = progress(len(orders) + 2, "fracapprox demo", args.quiet)
    exact = closed_loop(G, C2 * C1).step(t)
    bar.update(1, stage="exact loop")
    rows, approxs, comps = [], [], []
    for n in orders:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            a = (approximate(C1, order=n, band=band) if band_fit else
                 fit_in_loop(C1, G, C2, n, horizon=float(t[-1])).approximation)
        c = compare(G, C2, C1, a, t, exact=exact)
        info = c.step_info["approx"]
        rows.append({"order": a.order, "max_db": a.error.max_db, "max_deg": a.error.max_deg,
                     "err_y": c.max_abs_error["y"], "err_u": c.max_abs_error["u"],
                     "undershoot": info["Undershoot"], "settling_time": info["SettlingTime"],
                     "peak_u": info["peak_u"]})
        approxs.append(a)
        comps.append(c)
        bar.update(1, stage=f"fit order {n}")
    ok = [i for i, r in enumerate(rows) if r["err_y"] <= DEMO_TOL]
    k = ok[0] if ok else int(np.argmin([r["err_y"] for r in rows]))
    chosen, cmp_ = approxs[k], comps[k]
    target = "C1 = 1/Q_{z,20}(s), z = 8.205744 (paper eq. 8, Example 1)"
    save(chosen, out / "canceller.json", target=target)
    save(chosen, out / "canceller.mat", target=target)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sys_d = discretize(chosen, DEMO_DT)
    export_c(sys_d, out / "canceller.h", name="canceller")
    for f in ("canceller.json", "canceller.mat"):
        load(out / f)  # the outputs load back
    plt = pyplot()
    fig = cmp_.plot()
    fig.savefig(out / "step.png", dpi=110)
    plt.close(fig)
    _bode(C1, [approxs[0], approxs[len(approxs) // 2], approxs[-1]], band, out / "bode.png")
    bar.update(1, stage="export and plots")
    bar.close()
    exact_info = comparison_step_info(t, exact[1], exact[2], cmp_.u_t_min)  # y, u (1-D)
    report = "\n".join([
        "Example 1 (paper eq. 7), v = 20, C2 = 0.1 + 0.5 s; t in [0, 40] s, dt = 0.01 s",
        (f"automatic fit band: [{band[0]:.3g}, {band[1]:.3g}] rad/s; method 'optimal'; "
         if band_fit else "loop-weighted fits of y and u, polished in time "
         "(fit_in_loop(C1, G, C2, n)); ")
        + f"du over t >= {cmp_.u_t_min:g} s",
        _table(rows, exact_info, band_fit),
        f"exported order {chosen.order} (smallest with max|dy| <= {DEMO_TOL:g}): "
        f"{out / 'canceller.json'}, {out / 'canceller.mat'}, {out / 'canceller.h'} "
        f"(Tustin, dt = {DEMO_DT:g} s)",
        f"figures: {out / 'step.png'}, {out / 'bode.png'}",
    ])
    (out / "report.txt").write_text(report + "\n", encoding="utf-8")
    print(report)
    print(f"report: {out / 'report.txt'}")
    return 0
