"""Command line: ``fracapprox demo | fit | compare | example``.

``fracapprox demo [--out DIR]`` is the main job on the paper's Example 1
(v = 20, C2 = 0.1 + 0.5 s): fit the canceller C1 at several orders with the
automatic band, compare the approximated loop with the exact one, export the
smallest order within 1e-4 as ``canceller.json`` / ``canceller.mat`` (and a C
header of its Tustin discretisation), print a table and write ``step.png``
and ``bode.png``.

Bad arguments or input give a one-line ``fracapprox: error: ...`` and exit
code 2 (argparse's convention), never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

__all__ = ["main", "build_parser"]

DEMO_ORDERS = (6, 8, 10, 12, 14)
DEMO_TOL = 1e-4
DEMO_DT = 1e-3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _progress(total: int, desc: str, quiet: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=quiet, leave=False, file=sys.stderr)


def _loop(example: int, v):
    from . import pid, plants
    from .canceller import partial_cancel

    if example == 1:
        G = plants.example1()
        C2 = pid(0.1, kd=0.5)
    else:
        G = plants.example2()
        C2 = pid(5, kd=2)
    C1, _ = partial_cancel(G, v)
    return G, C1, C2


def _time_grid(t_end: float, dt: float) -> np.ndarray:
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"--t-end must be > 0, got {t_end}")
    if not (np.isfinite(dt) and 0 < dt < t_end):
        raise ValueError(f"--dt must be in (0, t_end), got {dt}")
    n = int(round(t_end / dt))
    return np.linspace(0.0, n * dt, n + 1)


def _table(rows, exact_info) -> str:
    head = (f"{'order':>6} {'max dB':>9} {'max deg':>9} {'max|dy|':>10} {'max|du|':>10} "
            f"{'undershoot':>10} {'settling':>9} {'peak u':>8}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['order']:>6} {r['max_db']:>9.2e} {r['max_deg']:>9.2e} {r['err_y']:>10.2e} "
            f"{r['err_u']:>10.2e} {r['undershoot']:>10.4f} {r['settling_time']:>9.2f} "
            f"{r['peak_u']:>8.4f}"
        )
    e = exact_info
    lines.append(
        f"{'exact':>6} {'':>9} {'':>9} {'':>10} {'':>10} {e['undershoot']:>10.4f} "
        f"{e['settling_time']:>9.2f} {e['peak_u']:>8.4f}"
    )
    return "\n".join(lines)


def _bode(C1, approxs, band, path: Path):
    plt = _plt()
    w = np.geomspace(band[0] / 10, band[1] * 10, 800)
    ex = C1(1j * w)
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].semilogx(w, 20 * np.log10(np.abs(ex)), "k--", label="exact C1")
    ax[1].semilogx(w, np.degrees(np.unwrap(np.angle(ex))), "k--")
    for a in approxs:
        h = a(1j * w)
        ax[0].semilogx(w, 20 * np.log10(np.abs(h)), label=f"order {a.order}")
        ax[1].semilogx(w, np.degrees(np.unwrap(np.angle(h))))
        ax[2].loglog(w, np.abs(h / ex - 1), label=f"order {a.order}")
    for a in ax:
        a.axvspan(band[0], band[1], color="0.9", zorder=0)
        a.grid(True, which="both", alpha=0.3)
    ax[0].set_ylabel("|C1| (dB)")
    ax[1].set_ylabel("phase (deg)")
    ax[2].set_ylabel("|C1a/C1 - 1|")
    ax[2].set_xlabel("omega (rad/s); shaded: fit band")
    ax[0].legend(fontsize=8)
    fig.suptitle("Canceller C1 (Example 1, v = 20): exact and approximations")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _cmd_demo(args) -> int:
    from . import compare, discretize, export_c, load, save
    from .approx import approximate
    from .choose import loop_band
    from .closedloop import closed_loop
    from .compare import _info

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    G, C1, C2 = _loop(1, 20)
    t = _time_grid(40.0, 0.01)
    band = loop_band(G, C2, C1, t)
    bar = _progress(len(DEMO_ORDERS) + 3, "fracapprox demo", args.quiet)
    bar.set_postfix_str("exact loop")
    exact = closed_loop(G, C2 * C1).step(t)
    bar.update()
    rows, approxs, comps = [], [], []
    for n in DEMO_ORDERS:
        bar.set_postfix_str(f"fit order {n}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            a = approximate(C1, order=n, band=band)
        c = compare(G, C2, C1, a, t, exact=exact)
        info = c.step_info["approx"]
        rows.append({"order": a.order, "max_db": a.error.max_db, "max_deg": a.error.max_deg,
                     "err_y": c.max_abs_error["y"], "err_u": c.max_abs_error["u"],
                     "undershoot": info["undershoot"], "settling_time": info["settling_time"],
                     "peak_u": info["peak_u"]})
        approxs.append(a)
        comps.append(c)
        bar.update()
    ok = [i for i, r in enumerate(rows) if r["err_y"] <= DEMO_TOL]
    k = ok[0] if ok else int(np.argmin([r["err_y"] for r in rows]))
    chosen, cmp_ = approxs[k], comps[k]
    bar.set_postfix_str("export and plots")
    target = "C1 = 1/Q_{z,20}(s), z = 8.205744 (paper eq. 8, Example 1)"
    save(chosen, out / "canceller.json", target=target)
    save(chosen, out / "canceller.mat", target=target)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sys_d = discretize(chosen, DEMO_DT)
    export_c(sys_d, out / "canceller.h", name="canceller")
    for f in ("canceller.json", "canceller.mat"):
        load(out / f)  # the outputs load back
    plt = _plt()
    fig = cmp_.plot()
    fig.savefig(out / "step.png", dpi=110)
    plt.close(fig)
    _bode(C1, [approxs[0], approxs[2], approxs[-1]], band, out / "bode.png")
    bar.update()
    bar.close()
    exact_info = _info(t, exact.y, exact.u, cmp_.u_t_min)
    report = "\n".join([
        "Example 1 (paper eq. 7), v = 20, C2 = 0.1 + 0.5 s; t in [0, 40] s, dt = 0.01 s",
        f"automatic fit band: [{band[0]:.3g}, {band[1]:.3g}] rad/s; method 'optimal'; "
        f"du over t >= {cmp_.u_t_min:g} s",
        _table(rows, exact_info),
        f"exported order {chosen.order} (smallest with max|dy| <= {DEMO_TOL:g}): "
        f"{out / 'canceller.json'}, {out / 'canceller.mat'}, {out / 'canceller.h'} "
        f"(Tustin, dt = {DEMO_DT:g} s)",
        f"figures: {out / 'step.png'}, {out / 'bode.png'}",
    ])
    (out / "report.txt").write_text(report + "\n", encoding="utf-8")
    print(report)
    print(f"report: {out / 'report.txt'}")
    return 0


def _parse_plant(tokens):
    if "/" not in tokens:
        raise ValueError("--plant: give numerator and denominator coefficients separated by "
                         "'/', e.g. --plant -4.906 -0.5884 335.17 / 1 0.55437 139.6 27.91 0")
    i = tokens.index("/")
    try:
        num = [float(x) for x in tokens[:i]]
        den = [float(x) for x in tokens[i + 1:]]
    except ValueError:
        raise ValueError(f"--plant: coefficients must be numbers, got {tokens}") from None
    if not num or not den:
        raise ValueError("--plant: numerator and denominator must both be non-empty")
    from .fractf import FracTF

    return FracTF(num, den)


def _canceller_from_args(args):
    from .canceller import canceller, partial_cancel

    if args.plant:
        G = _parse_plant(args.plant)
        v = args.v if len(args.v) > 1 else args.v[0]
        zeros = args.zero or None
        C1, _ = partial_cancel(G, v, zeros=zeros)
        return C1, G
    if not args.zero:
        raise ValueError("give the non-minimum-phase zeros with --zero Z (repeatable) or a "
                         "plant with --plant NUM... / DEN...")
    v = args.v if len(args.v) > 1 else args.v[0]
    return canceller(args.zero, v), None


def _cmd_fit(args) -> int:
    from . import save
    from .approx import approximate

    C1, G = _canceller_from_args(args)
    band = tuple(args.band) if args.band else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = approximate(C1, method=args.method, order=args.order, band=band)
    from .canceller import nmp_zeros

    zeros = args.zero or nmp_zeros(G).tolist()
    what = f"C1 (zeros {[round(z, 6) for z in zeros]}, v {args.v})"
    path = save(a, args.out, target=f"canceller {what}")
    e = a.error
    print(f"{a.method} approximation of {what}: order {a.order}, band "
          f"[{a.band[0]:.4g}, {a.band[1]:.4g}] rad/s, max error {e.max_db:.3g} dB / "
          f"{e.max_deg:.3g} deg, stable {a.is_stable} -> {path}")
    return 0


def _cmd_compare(args) -> int:
    from . import load, pid
    from .choose import choose_order
    from .compare import compare

    if args.plant:
        G = _parse_plant(args.plant)
        from .canceller import partial_cancel

        C1, _ = partial_cancel(G, args.v if len(args.v) > 1 else args.v[0])
        C2 = pid(args.kp if args.kp is not None else 0.1, kd=args.kd if args.kd is not None
                 else 0.5)
    else:
        G, C1, C2 = _loop(args.example, args.v if len(args.v) > 1 else args.v[0])
        if args.kp is not None or args.kd is not None:
            # a gain not given keeps the paper's value for this example (not 0)
            kp0, kd0 = (0.1, 0.5) if args.example == 1 else (5.0, 2.0)
            C2 = pid(kp0 if args.kp is None else args.kp, kd=kd0 if args.kd is None else args.kd)
    t_end = args.t_end if args.t_end is not None else (40.0 if args.example == 1 else 6.0)
    dt = args.dt if args.dt is not None else t_end / 4000
    t = _time_grid(t_end, dt)
    if args.approx:
        a = load(args.approx)
        c = compare(G, C2, C1, a, t)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            r = choose_order(G, C2, C1, t, args.tol, band=tuple(args.band) if args.band else None,
                             progress=None)
        c = r.comparison
        print(f"choose_order: band [{r.band[0]:.3g}, {r.band[1]:.3g}] rad/s, tol {args.tol:g}, "
              f"met {r.met}")
        for row in r.table:
            print(f"  order {row['order']:>3}: max|dy| {row['err_y']:.2e}, "
                  f"max|du| {row['err_u']:.2e}, {row['max_db']:.2e} dB")
    print(f"order {c.order}: max|dy| = {c.max_abs_error['y']:.3e}, max|du| (t >= "
          f"{c.u_t_min:g} s) = {c.max_abs_error['u']:.3e}, approximated loop stable "
          f"{c.stable['approx']}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        plt = _plt()
        fig = c.plot()
        fig.savefig(out / "compare.png", dpi=110)
        plt.close(fig)
        print(f"figure: {out / 'compare.png'}")
    return 0


FIGS = {
    1: [("fig3.png", (15, 20, 25), (0.1, 0.5), 40.0),
        ("fig4.png", (2,), (0.05, 0.05), 40.0)],
    2: [("fig5.png", (4, 5, 6), (5.0, 2.0), 6.0)],
}


def _cmd_example(args) -> int:
    from . import pid, plants
    from .canceller import partial_cancel
    from .closedloop import closed_loop

    G = plants.example1() if args.number == 1 else plants.example2()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plt = _plt()
    for k, (name, vs, (kp, kd), t_end) in enumerate(FIGS[args.number]):
        if args.v and k == 0:
            vs = tuple(args.v)
        t = np.linspace(0, t_end, 2001)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for v in tqdm_iter(vs, name, args.quiet):
            C1, _ = partial_cancel(G, v)
            r = closed_loop(G, pid(kp, kd=kd) * C1).step(t)
            ax.plot(t, r.y, label=f"v = {v}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("y")
        ax.grid(True, alpha=0.3)
        ax.legend()
        ax.set_title(f"Example {args.number}: unit step, C2 = {kp:g} + {kd:g} s (exact)")
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        print(f"wrote {out / name}")
    return 0


def tqdm_iter(items, desc, quiet):
    from tqdm import tqdm

    return tqdm(items, desc=desc, disable=quiet, leave=False, file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fracapprox", description="Partial cancellation of NMP zeros: fit, "
                "realise and check the fractional canceller (Merrikh-Bayat and Bayat).")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    d = sub.add_parser("demo", help="Example 1 end to end: fit, export, compare, plots")
    d.add_argument("--out", default="fracapprox-out", help="output directory")

    f = sub.add_parser("fit", help="fit the canceller and save it (.json or .mat)")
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
    f.add_argument("--out", required=True, help="output file (.json or .mat)")

    c = sub.add_parser("compare", help="exact vs approximated closed loop")
    c.add_argument("--example", type=int, choices=[1, 2], default=1)
    c.add_argument("--plant", nargs="+", metavar="COEF", help="plant NUM... / DEN...")
    c.add_argument("--v", type=int, action="append", default=None)
    c.add_argument("--kp", type=float,
                   help="PD proportional gain (default: the paper's, 0.1 / 5 for Example 1 / 2)")
    c.add_argument("--kd", type=float,
                   help="PD derivative gain (default: the paper's, 0.5 / 2 for Example 1 / 2)")
    c.add_argument("--approx", help="saved approximation (.json/.mat); default: choose_order")
    c.add_argument("--tol", type=float, default=1e-3, help="max |dy| for choose_order")
    c.add_argument("--band", type=float, nargs=2, metavar=("WB", "WH"))
    c.add_argument("--t-end", type=float)
    c.add_argument("--dt", type=float)
    c.add_argument("--out", help="directory for compare.png")

    e = sub.add_parser("example", help="the paper's Figs. 3, 4 (example 1) or 5 (example 2)")
    e.add_argument("number", type=int, choices=[1, 2])
    e.add_argument("--v", type=int, nargs="+", help="cancellation degrees (Fig. 3 / Fig. 5)")
    e.add_argument("--out", default="fracapprox-out", help="output directory")

    from .cli_design import add_parser as _add_design  # issue 7: fracapprox design

    _add_design(sub)
    return p


def main(argv=None) -> int:
    """Console-script entry point ``fracapprox``; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "compare" and args.v is None:
        args.v = [20] if args.example == 1 else [5]
    handlers = {"demo": _cmd_demo, "fit": _cmd_fit, "compare": _cmd_compare,
                "example": _cmd_example}
    from .cli_design import run as _run_design

    handlers["design"] = _run_design
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return handlers[args.command](args)
    except (ValueError, TypeError, OSError, ArithmeticError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"fracapprox: error: {msg}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = shown


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line ``fracapprox: warning: ...`` (no source line, no file path)."""
    text = str(message).splitlines()[0] if str(message) else category.__name__
    print(f"fracapprox: warning: {text} ({category.__name__})", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
