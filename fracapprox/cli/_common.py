"""Shared pieces of the command line: the parser class, plant and loop parsing, grids, plots.

No command module imports another; they all import from here.

Building the parser imports no numerical layer (``fracapprox --version`` and
``--help`` answer at once): the numerical imports are in the functions that use them.
"""

from __future__ import annotations

import argparse

__all__ = ["Parser", "pyplot", "progress", "cli_message", "tqdm_iter", "paper_loop", "time_grid",
           "parse_plant", "canceller_from_args"]


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def progress(total: int, desc: str, quiet: bool):
    """Progress of a command: a bar on a terminal, plain lines in a log, nothing with --quiet."""
    from .._shared.progress import Reporter

    return Reporter(not quiet, total, desc)


#: Library phrases (Python keywords) and what a command-line user should read instead.
CLI_TERMS = (
    (r"\(pass complex_zeros='ignore' to skip them\)",
     "(cancel chosen real zeros only: fracapprox fit --zero Z)"),
    (r"start=\{[^}]*\}", "--start KP KD"),
    (r"\(start=\{\.\.\.\}\)", "(--start KP KD)"),
    (r"^start: ", "--start: "),
    (r"^horizon: ", "--horizon: "),
    (r"Check fracapprox\.stability\(\.\.\.\) first, or pass allow_unstable=True to "
     r"compute the growing response anyway", "choose gains (--kp/--ki/--kd) or a degree (--v) "
     "that stabilise the loop"),
    (r"\(e\.g\. a derivative filter tau in pid\(\.\.\., tau=\.\.\.\)\)",
     "(the command line has no derivative filter; use fa.pid(..., tau=...) in Python)"),
    (r"\(pid\(\.\.\., tau=\.\.\.\)\)",
     "(not available from the command line: use fa.pid(..., tau=...) in Python)"),
    (r" or above max_degree", ""),
    (r"\bv_values\b", "--v-values"),
    (r"\bpolish_maxfev\b", "--polish-maxfev"),
    (r"(?<![-\w])maxfev\b", "--maxfev"),
)


def cli_message(text: str) -> str:
    """``text`` with the library's Python-keyword advice replaced by command-line terms."""
    import re

    for pattern, repl in CLI_TERMS:
        text = re.sub(pattern, repl, text)
    return text


def tqdm_iter(items, desc, quiet):
    """Iterate ``items`` with :func:`progress` (a bar on a terminal, plain lines in a log)."""
    items = list(items)
    with progress(len(items), desc, quiet) as rep:
        for x in items:
            yield x
            rep.update(1)


def paper_loop(example: int, v):
    from ..exact import plants
    from ..exact._cancellation import partial_cancel
    from ..exact._controllers import pid

    if example == 1:
        G = plants.example1()
        C2 = pid(0.1, kd=0.5)
    else:
        G = plants.example2()
        C2 = pid(5, kd=2)
    C1, _ = partial_cancel(G, v)
    return G, C1, C2


def time_grid(t_end: float, dt: float):
    import numpy as np

    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"--t-end must be > 0, got {t_end}")
    if not (np.isfinite(dt) and 0 < dt < t_end):
        raise ValueError(f"--dt must be in (0, t_end), got {dt}")
    n = int(round(t_end / dt))
    return np.linspace(0.0, n * dt, n + 1)


def parse_plant(tokens):
    from ..exact._fractf import FracTF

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
    return FracTF(num, den)


def canceller_from_args(args):
    from ..exact._cancellation import canceller, partial_cancel

    if args.plant:
        G = parse_plant(args.plant)
        v = args.v if len(args.v) > 1 else args.v[0]
        zeros = args.zero or None
        C1, _ = partial_cancel(G, v, zeros=zeros)
        return C1, G
    if not args.zero:
        raise ValueError("give the non-minimum-phase zeros with --zero Z (repeatable) or a "
                         "plant with --plant NUM... / DEN...")
    v = args.v if len(args.v) > 1 else args.v[0]
    return canceller(args.zero, v), None
