"""``fracapprox fit``: fit the canceller of given zeros (or of a plant) and save it."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from ._common import canceller_from_args

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register this subcommand on an argparse ``subparsers`` object."""
    f = subparsers.add_parser("fit", help="fit the canceller and save it (.json or .mat)")
    f.add_argument("--zero", type=float, action="append", help="NMP zero z > 0 (repeatable)")
    f.add_argument("--v", type=int, action="append", required=True,
                   help="cancellation degree (one, or one per zero)")
    f.add_argument("--plant", nargs="+", metavar="COEF",
                   help="plant numerator / denominator coefficients (descending), e.g. "
                        "--plant -4.906 -0.5884 335.17 / 1 0.55437 139.6 27.91 0")
    f.add_argument("--order", type=int, default=11, help="number of states (default 11)")
    f.add_argument("--band", type=float, nargs=2, metavar=("WB", "WH"), help="band in rad/s")
    f.add_argument("--method", default="optimal",
                   choices=["optimal", "minimax", "lsq", "oustaloup", "refined-oustaloup"])
    f.add_argument("--out", required=True,
                   help="output file: .json or .mat (the fit), or .h (C code, needs --dt)")
    f.add_argument("--dt", type=float,
                   help="sample time (s): Tustin discretisation for the C header .h, or a "
                        "discrete state space in .json/.mat")
    return f


def run(args) -> int:
    import numpy as np

    from ..approx import approximate
    from ..exact._cancellation import nmp_zeros
    from ..realize._ccode import export_c
    from ..realize._files import save
    from ..realize._sampling import discretize

    suffix = Path(args.out).suffix.lower()
    if suffix not in (".json", ".mat", ".h"):
        raise ValueError(f"--out: the file name must end in .json, .mat or .h, got {args.out!r}")
    if suffix == ".h" and args.dt is None:
        raise ValueError("--out NAME.h writes C code of the discretised canceller: give the "
                         "sample time with --dt SECONDS")
    if args.dt is not None and not (np.isfinite(args.dt) and args.dt > 0):
        raise ValueError(f"--dt must be a positive sample time (s), got {args.dt}")
    C1, G = canceller_from_args(args)
    band = tuple(args.band) if args.band else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = approximate(C1, method=args.method, order=args.order, band=band)
    zeros = args.zero or nmp_zeros(G).tolist()
    what = f"C1 (zeros {[round(z, 6) for z in zeros]}, v {args.v})"
    if args.dt is None:
        path = save(a, args.out, target=f"canceller {what}")
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            sys_d = discretize(a, args.dt)
        if suffix == ".h":
            name = "".join(ch if ch.isalnum() else "_" for ch in Path(args.out).stem) or "c1"
            name = f"c_{name}" if name[0].isdigit() else name
            path = export_c(sys_d, args.out, name=name)
        else:
            path = save(sys_d, args.out, target=f"canceller {what}, Tustin dt = {args.dt:g} s")
        what += f", discretised (Tustin, dt = {args.dt:g} s)"
    e = a.error
    print(f"{a.method} approximation of {what}: order {a.order}, band "
          f"[{a.band[0]:.4g}, {a.band[1]:.4g}] rad/s, max error {e.max_db:.3g} dB / "
          f"{e.max_deg:.3g} deg, stable {a.is_stable} -> {path}")
    return 0
