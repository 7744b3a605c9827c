"""Progress of long runs: the one ``progress`` argument of design, choose_order, robustness, sweep.

``progress`` is one of:

* ``False`` or ``None``: silent;
* ``True``: a ``tqdm`` bar on standard error when it is a terminal, and plain
  lines (``design: 120/601 (20%) screened v=5``) when it is not (a log file,
  CI), so a bar never runs into the tables printed on standard output; the
  bar is removed when the run ends (``leave=False``);
* a callable: called after each step with a dict ``{"desc", "done",
  "total", ...}`` plus what the step reports (``choose_order``: the table
  row; ``design``: the stage).

``done`` and ``total`` count the same units for the whole run (objective
evaluations for :func:`fracapprox.design`, items for :func:`fracapprox.sweep`
and :func:`fracapprox.robustness`, orders for :func:`fracapprox.choose_order`),
so 100 % is reached when the function returns, not before. The total is fixed
when the run starts (a bar whose total grows mid-run reads as a run that went
backwards): work whose amount is only found during the run (``design``'s
dissimilar-degree moves) is reported as a stage without units
(``update(0, stage=...)``), and a run that stops early (``choose_order`` once an
order meets ``tol``) reports the units it skips with the reason
(:meth:`Reporter.finish`).
"""

from __future__ import annotations

import sys
from collections.abc import Callable

__all__ = ["Reporter", "check_progress"]


def check_progress(progress, name: str = "progress"):
    """Validate a ``progress`` argument (``True``, ``False``, ``None`` or a callable)."""
    if progress is None or isinstance(progress, bool) or callable(progress):
        return progress
    raise TypeError(f"{name} must be True, False or a callable taking a dict, got "
                    f"{type(progress).__name__}")


class Reporter:
    """Progress of one run (see the module docstring); use as a context manager."""

    def __init__(self, progress, total: int, desc: str, *, stream=None):
        progress = check_progress(progress)
        self.desc, self.total, self.done = desc, int(total), 0
        self.callback: Callable | None = progress if callable(progress) and not isinstance(
            progress, bool) else None
        self.stream = stream if stream is not None else sys.stderr
        self.bar = None
        self.plain = False
        if progress is True:
            isatty = getattr(self.stream, "isatty", None)
            if isatty is not None and isatty():
                from tqdm import tqdm

                self.bar = tqdm(total=self.total, desc=desc, leave=False, file=self.stream)
            else:
                self.plain = True

    @property
    def active(self) -> bool:
        """Whether anything is shown or called (a bar, plain lines or a callable)."""
        return self.bar is not None or self.plain or self.callback is not None

    def finish(self, reason: str, **info) -> None:
        """Skip the units left (the run stops early) and say why: the bar ends at its total."""
        self.update(self.total - self.done, stage=reason, **info)

    def update(self, n: int = 1, **info) -> None:
        """``n`` more units done; ``info`` goes to the callable (and the plain line's tail)."""
        self.done = min(self.done + int(n), self.total)
        if self.bar is not None:
            self.bar.update(int(n))
            if "stage" in info:
                self.bar.set_postfix_str(str(info["stage"]))
        elif self.plain:
            pct = 100.0 * self.done / self.total if self.total else 100.0
            tail = f" {info['stage']}" if "stage" in info else ""
            print(f"{self.desc}: {self.done}/{self.total} ({pct:.0f}%){tail}", file=self.stream,
                  flush=True)
        if self.callback is not None:
            self.callback({"desc": self.desc, "done": self.done, "total": self.total, **info})

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> Reporter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
