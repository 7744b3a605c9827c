"""``fracapprox example N``: the paper's Figs. 3, 4 (Example 1) or 5 (Example 2), exact."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import pyplot, tqdm_iter

__all__ = ["add_parser", "run", "FIGS"]


FIGS = {
    1: [("fig3.png", (15, 20, 25), (0.1, 0.5), 40.0),
        ("fig4.png", (2,), (0.05, 0.05), 40.0)],
    2: [("fig5.png", (4, 5, 6), (5.0, 2.0), 6.0)],
}



def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register this subcommand on an argparse ``subparsers`` object."""
    e = subparsers.add_parser("example", help="the paper's Figs. 3, 4 (example 1) or 5 (example 2)")
    e.add_argument("number", type=int, choices=[1, 2])
    e.add_argument("--v", type=int, nargs="+", help="cancellation degrees (Fig. 3 / Fig. 5)")
    e.add_argument("--out", default="fracapprox-out", help="output directory")
    return e


def run(args) -> int:
    import numpy as np

    from ..exact import plants
    from ..exact._cancellation import partial_cancel
    from ..exact._controllers import pid
    from ..responses._loop import closed_loop

    G = plants.example1() if args.number == 1 else plants.example2()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plt = pyplot()
    for k, (name, vs, (kp, kd), t_end) in enumerate(FIGS[args.number]):
        if args.v and k == 0:
            vs = tuple(args.v)
        t = np.linspace(0, t_end, 2001)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for v in tqdm_iter(vs, name, args.quiet):
            C1, _ = partial_cancel(G, v)
            r = closed_loop(G, pid(kp, kd=kd) * C1).step(t)
            ax.plot(t, r.outputs["y"], label=f"v = {v}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("y")
        ax.grid(True, alpha=0.3)
        ax.legend()
        ax.set_title(f"Example {args.number}: unit step, C2 = {kp:g} + {kd:g} s (exact)")
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        print(f"wrote {out / name}")
    return 0
