"""``fracapprox compare``: exact versus approximated closed loop.

With ``--example 1`` or ``2`` (the default is Example 1) the paper's loop is
the default (v = 20, C2 = 0.1 + 0.5 s, 40 s; v = 5, C2 = 5 + 2 s, 6 s) and
any of ``--v``, ``--kp``, ``--ki``, ``--kd``, ``--t-end`` overrides it. With
``--plant`` nothing is assumed: ``--v``, ``--kp``, ``--kd`` and ``--t-end``
are required (all missing ones are named in one message). The loop that runs
is printed first.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from ._common import paper_loop, parse_plant, pyplot, time_grid

__all__ = ["add_parser", "run", "PAPER_LOOPS", "TARGET_MISMATCH"]

#: The paper's loops: example -> (v, kp, kd, t_end).
PAPER_LOOPS = {1: (20, 0.1, 0.5, 40.0), 2: (5, 5.0, 2.0, 6.0)}
#: A loaded approximation whose relative difference from this loop's C1 over its band exceeds
#: this (and ten times its recorded error) approximates another canceller: warn.
TARGET_MISMATCH = 0.05


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register this subcommand on an argparse ``subparsers`` object."""
    c = subparsers.add_parser("compare", help="exact vs approximated closed loop")
    c.add_argument("--example", type=int, choices=[1, 2],
                   help="the paper's Example 1 or 2 and its loop as defaults (default: 1)")
    c.add_argument("--plant", nargs="+", metavar="COEF",
                   help="plant NUM... / DEN... (then --v, --kp, --kd, --t-end are required)")
    c.add_argument("--v", type=int, action="append", default=None,
                   help="cancellation degree (one, or one per zero)")
    c.add_argument("--kp", type=float, help="proportional gain of C2")
    c.add_argument("--ki", type=float, help="integral gain of C2 (PID; default 0)")
    c.add_argument("--kd", type=float, help="derivative gain of C2 (ideal derivative)")
    c.add_argument("--approx", help="saved approximation (.json/.mat); default: choose_order")
    c.add_argument("--tol", type=float, default=1e-3, help="max |dy| for choose_order")
    c.add_argument("--band", type=float, nargs=2, metavar=("WB", "WH"))
    c.add_argument("--t-end", type=float, help="end of the time window (s)")
    c.add_argument("--dt", type=float, help="time step (default t_end / 4000)")
    c.add_argument("--out", help="directory for compare.png")
    return c


def _loop(args):
    from ..exact._cancellation import partial_cancel
    from ..exact._controllers import pid

    if args.plant and args.example:
        raise ValueError("compare: give one of --example {1,2} or --plant NUM... / DEN..., "
                         "not both")
    if args.plant:
        missing = [name for name, value in (("--v V", args.v), ("--kp KP", args.kp),
                                            ("--kd KD", args.kd), ("--t-end SECONDS", args.t_end))
                   if value is None]
        if missing:
            raise ValueError(f"compare --plant needs {', '.join(missing)} (the paper's loop is "
                             f"the default only with --example)")
        G = parse_plant(args.plant)
        v = args.v if len(args.v) > 1 else args.v[0]
        C1, _ = partial_cancel(G, v)
        what = f"plant ({G.num}) / ({G.den})"
        kp, kd, t_end = args.kp, args.kd, args.t_end
    else:
        ex = args.example or 1
        v0, kp0, kd0, t0 = PAPER_LOOPS[ex]
        v = v0 if args.v is None else (args.v if len(args.v) > 1 else args.v[0])
        G, C1, _ = paper_loop(ex, v)
        what = f"Example {ex} plant (paper)"
        kp = kp0 if args.kp is None else args.kp
        kd = kd0 if args.kd is None else args.kd
        t_end = t0 if args.t_end is None else args.t_end
    ki = 0.0 if args.ki is None else args.ki
    C2 = pid(kp, ki=ki, kd=kd)
    return G, C1, C2, v, (kp, ki, kd), t_end, what


def _c2_text(kp: float, ki: float, kd: float) -> str:
    parts = [f"{kp:g}"] + ([f"{ki:g}/s"] if ki else []) + [f"{kd:g} s"]
    return " + ".join(parts)


def _check_target(a, C1, path: str) -> None:
    import numpy as np

    band = getattr(a, "band", None)
    if band is None:
        return
    w = np.geomspace(band[0], band[1], 200)
    with np.errstate(all="ignore"):
        diff = float(np.max(np.abs(a(1j * w) / C1(1j * w) - 1)))
    own = getattr(getattr(a, "error", None), "max_rel", 0.0) or 0.0
    if not diff <= max(TARGET_MISMATCH, 10 * own):
        target = (getattr(a, "info", None) or {}).get("target")
        rec = f"; the file records target {target!r}" if target else ""
        warnings.warn(
            f"--approx {path}: it is not an approximation of this loop's canceller C1 "
            f"(relative difference up to {diff:.3g} over its band [{band[0]:.3g}, "
            f"{band[1]:.3g}] rad/s{rec}); the comparison measures the wrong canceller",
            UserWarning, stacklevel=2)


def _row_text(row: dict) -> str:
    """A choose_order row: its simulated errors, or why it was not simulated (no bare nan)."""
    import math

    bound = (f", bound on |dy| {row['bound_y']:.2e}"
             if math.isfinite(row.get("bound_y", math.nan)) else "")
    db = f", {row['max_db']:.2e} dB" if math.isfinite(row["max_db"]) else ""
    if math.isfinite(row["err_y"]) and math.isfinite(row["err_u"]):
        return f"max|dy| {row['err_y']:.2e}, max|du| {row['err_u']:.2e}{db}{bound}"
    db = f" (band error {row['max_db']:.2e} dB)" if math.isfinite(row["max_db"]) else ""
    return f"{row.get('note', 'not simulated')}{db}"


def run(args) -> int:
    from ..exact._cancellation import nmp_zeros
    from ..realize._files import load
    from ..validation._comparison import compare
    from ..validation._order import choose_order

    G, C1, C2, v, (kp, ki, kd), t_end, what = _loop(args)
    dt = args.dt if args.dt is not None else t_end / 4000
    t = time_grid(t_end, dt)
    zeros = [round(float(z), 6) for z in nmp_zeros(G)]
    print(f"loop: {what}; C1 cancels zeros {zeros} with v = {v}; C2 = {_c2_text(kp, ki, kd)}; "
          f"t in [0, {t[-1]:g}] s, dt = {dt:g} s")
    if args.approx:
        a = load(args.approx)
        _check_target(a, C1, args.approx)
        c = compare(G, C2, C1, a, t)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            r = choose_order(G, C2, C1, t, args.tol, band=tuple(args.band) if args.band else None,
                             progress=not args.quiet)
        c = r.comparison
        print(f"choose_order: band [{r.band[0]:.3g}, {r.band[1]:.3g}] rad/s, tol {args.tol:g}, "
              f"met {r.met}")
        for row in r.table:
            print(f"  order {row['order']:>3}: {_row_text(row)}")
    print(f"order {c.order}: max|dy| = {c.max_abs_error['y']:.3e}, max|du| (t >= "
          f"{c.u_t_min:g} s) = {c.max_abs_error['u']:.3e}, approximated loop stable "
          f"{c.stable['approx']}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        plt = pyplot()
        fig = c.plot()
        fig.savefig(out / "compare.png", dpi=110)
        plt.close(fig)
        print(f"figure: {out / 'compare.png'}")
    return 0
