"""``fracapprox design``: search v and C2 for a plant and print it next to the paper's design.

Examples::

    fracapprox design --example 1                    # PD, v searched, peak u <= paper's
    fracapprox design --example 2 --controller fopid --v 5
    fracapprox design --example 1 --robustness       # + mis-known zero table (+-5 %, +-10 %)
    fracapprox design --plant -1 2 / 1 3 2 0 --start 0.3 0.05 --horizon 30
    fracapprox design --plant -0.5 1 / 0.5 1.5 1 0 --delay 1 --v 3 --start 0.1 0.05 --horizon 60

For the paper's examples the default constraints are those of issue 7:
undershoot <= 1 % and peak control effort (max |u| over t >= horizon/6000) <= the
paper design's; ``--max-peak-u 0`` removes the effort bound.
"""

from __future__ import annotations

import argparse
import json
import math
from fractions import Fraction
from pathlib import Path

from .._version import __version__
from ._common import parse_plant

__all__ = ["add_parser", "run"]

ZERO_ERRORS = (-0.10, -0.05, 0.05, 0.10)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``design`` subcommand on an argparse ``subparsers`` object."""
    d = subparsers.add_parser("design", help="search v and the controller (beyond the paper)")
    d.add_argument("--example", type=int, choices=[1, 2], help="the paper's Example 1 or 2")
    d.add_argument("--plant", nargs="+", metavar="COEF",
                   help="plant numerator / denominator coefficients instead of --example")
    d.add_argument("--delay", type=float, metavar="TAU",
                   help="dead time of the --plant (s), exp(-TAU s), kept exactly")
    d.add_argument("--controller", choices=["pd", "pid", "fopid"], default="pd")
    d.add_argument("--v", type=int, action="append",
                   help="fix the degree (one, or one per zero, repeatable); default: search")
    d.add_argument("--v-values", type=int, nargs="+", help="uniform degrees to screen")
    d.add_argument("--no-dissimilar", action="store_true", help="uniform degrees only")
    d.add_argument("--objective", choices=["itae", "iae", "settling_time"], default="itae")
    d.add_argument("--max-undershoot", type=float, default=0.01, help="fraction (default 0.01)")
    d.add_argument("--max-overshoot", type=float, help="fraction")
    d.add_argument("--max-peak-u", type=float,
                   help="peak |u| over t >= horizon/6000 (default for the examples: the paper's; "
                        "0 for no bound)")
    d.add_argument("--min-phase-margin", type=float, help="degrees")
    d.add_argument("--horizon", type=float, help="metrics window (s)")
    d.add_argument("--start", type=float, nargs=2, metavar=("KP", "KD"),
                   help="starting PD gains (needed with --plant)")
    d.add_argument("--maxfev", type=int, default=40, help="evaluations per degree tuple")
    d.add_argument("--polish-maxfev", type=int, default=120, help="final polish evaluations")
    d.add_argument("--workers", type=int, default=1, help="processes for the screening")
    d.add_argument("--out", help="write the design (plant, v, C2, exact C1, metrics) to a .json "
                                 "file")
    d.add_argument("--robustness", action="store_true",
                   help="also print stability/undershoot/settling with z off by +-5 %%, +-10 %%")
    return d


def _settling(m, horizon: float) -> str:
    ts = float(m["settling_time"])
    return f"ts={ts:.3g}s" if math.isfinite(ts) else f"ts>{horizon:g}s (not settled)"


def _fmt(label: str, d) -> str:
    m = d.metrics
    return (f"{label:<7} v={str(d.v):<13} "
            f"{', '.join(f'{k}={float(x):.4g}' for k, x in d.params.items()):<40} "
            f"ITAE={m['itae']:<8.4g} IAE={m['iae']:<7.4g} us={100 * m['undershoot']:.2f}% "
            f"os={100 * m['overshoot']:.1f}% {_settling(m, d.horizon)} "
            f"peak_u={m['peak_u']:.4g}")


def _write(d, path: str) -> Path:
    """The design as JSON: plant (its dead time as ``G_delay``, s) and C1 exact (p/q
    exponents), C2 parameters, metrics."""
    from ..realize._exact_files import fractf_dict

    out = Path(path)
    if out.suffix.lower() != ".json":
        raise ValueError(f"--out: the design is written as .json, got {path!r}")

    def num(x):
        x = float(x)
        return x if math.isfinite(x) else str(x)

    data = {"kind": "design", "fracapprox_version": __version__,
            "controller": d.controller, "v": list(d.v), "zeros": [float(z) for z in d.zeros],
            "params": {k: str(x) if isinstance(x, Fraction) else float(x)
                       for k, x in d.params.items()},
            "objective": d.objective, "horizon": float(d.horizon), "feasible": bool(d.feasible),
            "constraints": {k: None if b is None else float(b) for k, b in d.constraints.items()},
            "metrics": {k: num(x) for k, x in d.metrics.items()
                        if isinstance(x, (int, float)) and not isinstance(x, bool)},
            "G": fractf_dict(d.G), "G_delay": float(d.G.delay), "C2": fractf_dict(d.C2),
            "C1": fractf_dict(d.C1)}
    out.write_text(json.dumps(data, indent=1))
    return out


def run(args) -> int:
    """Run ``fracapprox design`` from parsed arguments; returns the exit code."""
    from ..tuning._evaluator import paper_design
    from ..tuning._perturbation import robustness
    from ..tuning._search import design

    if (args.example is None) == (args.plant is None):
        raise ValueError("design: give exactly one of --example {1,2} or --plant NUM... / DEN...")
    delay = getattr(args, "delay", None)
    if delay is not None and args.plant is None:
        raise ValueError("design --delay: the paper's examples have no dead time; give the "
                         "plant with --plant NUM... / DEN... --delay TAU")
    if args.plant is not None:
        missing = [name for name, value in (("--start KP KD", args.start),
                                            ("--horizon SECONDS", args.horizon)) if value is None]
        if missing:
            raise ValueError(f"design --plant needs {' and '.join(missing)} (the paper's start "
                             f"and horizon are the defaults only with --example)")
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    paper = None
    if args.example is not None:
        paper = paper_design(args.example)
        G = paper.G
    else:
        G = parse_plant(args.plant)
        if delay is not None:
            from ..exact._fractf import frac

            try:
                G = frac(G, delay=delay)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"--delay: {exc}") from None
    cons = {"undershoot": args.max_undershoot, "overshoot": args.max_overshoot,
            "phase_margin": args.min_phase_margin}
    if args.max_peak_u is not None:
        cons["peak_u"] = args.max_peak_u or None
    elif paper is not None:
        cons["peak_u"] = paper.metrics["peak_u"]
    kw = {"maxfev": args.maxfev, "polish_maxfev": args.polish_maxfev,
          "dissimilar": not args.no_dissimilar, "horizon": args.horizon,
          "progress": not getattr(args, "quiet", False)}
    if args.v_values:
        kw["v_values"] = tuple(args.v_values)
    if args.start:
        kw["start"] = {"kp": args.start[0], "kd": args.start[1]}
    v = None if not args.v else (args.v[0] if len(args.v) == 1 else tuple(args.v))
    if args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=args.workers) as ex:
            d = design(G, args.controller, v, args.objective, cons, executor=ex, **kw)
    else:
        d = design(G, args.controller, v, args.objective, cons, **kw)
    shown = {k: b for k, b in cons.items() if b is not None}
    print(f"objective {d.objective} on [0, {d.horizon:g}] s; constraints {shown}; "
          f"{len(d.history)} candidates (exact loop, stability first)")
    if paper is not None:
        print(_fmt("paper", paper))
    print(_fmt("found", d) + ("" if d.feasible else "   (INFEASIBLE)"))
    if args.out:
        print(f"design written to {_write(d, args.out)}")
    if args.robustness:
        print("mis-known zero (canceller built with z (1 + delta), plant unchanged):")
        for label, dd in ((("paper", paper),) if paper is not None else ()) + (("found", d),):
            for c in robustness(dd, zero_errors=ZERO_ERRORS):
                if c.stable:
                    m = c.metrics
                    print(f"  {label:<6} {c.label:<8} stable  undershoot "
                          f"{100 * m['undershoot']:.2f}%  settling {m['settling_time']:.3g} s")
                else:
                    what = "decay rate" if dd.G.delay else "Matignon margin"
                    print(f"  {label:<6} {c.label:<8} UNSTABLE ({what} "
                          f"{c.stability_margin:.4f})")
    return 0
