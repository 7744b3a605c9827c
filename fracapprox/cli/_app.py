"""Command line entry point: ``fracapprox demo | fit | compare | example | design``.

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

import sys
import warnings

from .._version import __version__
from . import _cmd_compare as cmd_compare
from . import _cmd_demo as cmd_demo
from . import _cmd_design as cmd_design
from . import _cmd_example as cmd_example
from . import _cmd_fit as cmd_fit
from ._common import Parser, cli_message

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommand name -> module with ``add_parser(subparsers)`` and ``run(args)``.
COMMANDS = {"demo": cmd_demo, "fit": cmd_fit, "compare": cmd_compare, "example": cmd_example,
            "design": cmd_design}


def build_parser() -> Parser:
    p = Parser(prog="fracapprox", description="Partial cancellation of NMP zeros: fit, "
               "realise and check the fractional canceller (Merrikh-Bayat and Bayat).")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--version", action="version", version=f"fracapprox {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    for mod in COMMANDS.values():
        mod.add_parser(sub)
    return p


def main(argv=None) -> int:
    """Console-script entry point ``fracapprox``; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return COMMANDS[args.command].run(args)
    except (ValueError, TypeError, OSError, ArithmeticError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"fracapprox: error: {cli_message(msg)}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = shown


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line ``fracapprox: warning: ...`` (no source line, no file path)."""
    text = str(message).splitlines()[0] if str(message) else category.__name__
    text = cli_message(text)
    print(f"fracapprox: warning: {text} ({category.__name__})", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
