"""Run every benchmark of ``benchmarks/`` and print one summary (``make bench``).

Each ``benchmarks/*.py`` script other than this one (and files starting with ``_``) is
run alone, one after the other, as ``python <script>`` in a subprocess (so a crash or a
hang in one does not stop the others, and timings are not disturbed by a concurrent
run), with ``MPLBACKEND=Agg``. A progress bar (tqdm) shows which one is running. For each
benchmark the summary gives its status, wall time and the files it wrote into
``benchmarks/results/`` (CSV, PNG, Markdown, text, JSON); the machine (platform, CPU, core count,
Python and numpy versions) is stated once. Every benchmark's full output goes to
``benchmarks/results/logs/<name>.log``; the summary itself to
``benchmarks/results/run_all_summary.csv`` and ``run_all_summary.md``.

``--quick`` sets ``FRACAPPROX_BENCH_QUICK=1`` in the benchmarks' environment and passes
``--quick`` to those that accept it (their source mentions ``--quick``), for smaller
sweeps; ``--skip`` / ``--only`` select benchmarks by name. Timings are reported, never
judged: the exit code is 1 only if a benchmark failed (non-zero exit) or ran past
its hang guard: ``--timeout`` if given, else the script's own ``HANG_GUARD_S = <seconds>``
line (for the long ones, e.g. ``bench_speed``, which runs release 0.1.0's design), else
900 s.

Run: ``python benchmarks/run_all.py [--quick] [--only bench_eval ...]``.
"""

from __future__ import annotations

import argparse
import csv
import os
import pathlib
import platform
import re
import subprocess
import sys
import time

import numpy as np
from tqdm import tqdm

HERE = pathlib.Path(__file__).resolve().parent
RESULTS = HERE / "results"
LOGS = RESULTS / "logs"
OUTPUT_SUFFIXES = (".csv", ".png", ".md", ".txt", ".json")
#: Per-benchmark wall-clock limit (s): a hang guard, not a performance judgement.
DEFAULT_TIMEOUT = 900.0
#: A script declares a longer guard with a top-level line ``HANG_GUARD_S = 3600``.
_GUARD = re.compile(r"^HANG_GUARD_S\s*=\s*([0-9.eE+]+)\s*(?:#.*)?$", re.MULTILINE)


def hang_guard(script: pathlib.Path, timeout: float | None) -> float:
    """The wall-clock limit of ``script``: ``timeout`` if given, else its declared
    ``HANG_GUARD_S``, else :data:`DEFAULT_TIMEOUT`."""
    if timeout is not None:
        return timeout
    m = _GUARD.search(script.read_text())
    return float(m.group(1)) if m else DEFAULT_TIMEOUT


def machine() -> str:
    """One line describing the machine the timings were taken on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{platform.system()} {platform.release()} {platform.machine()}, {cpu}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}")


def discover() -> list[pathlib.Path]:
    """Benchmark scripts: ``benchmarks/*.py`` except this file and ``_*.py``."""
    me = pathlib.Path(__file__).resolve()
    return sorted(p for p in HERE.glob("*.py")
                  if p.resolve() != me and not p.name.startswith("_"))


def _snapshot() -> dict[pathlib.Path, float]:
    if not RESULTS.is_dir():
        return {}
    return {p: p.stat().st_mtime_ns for p in RESULTS.iterdir()
            if p.is_file() and p.suffix in OUTPUT_SUFFIXES}


def run_one(script: pathlib.Path, *, quick: bool, timeout: float) -> dict:
    """Run one benchmark script; return its status, wall time and the outputs it wrote."""
    LOGS.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, str(script)]
    if quick and "--quick" in script.read_text():
        cmd.append("--quick")
    env = dict(os.environ, MPLBACKEND="Agg")
    if quick:
        env["FRACAPPROX_BENCH_QUICK"] = "1"
    before = _snapshot()
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=HERE.parent, env=env, capture_output=True, text=True,
                              timeout=timeout)
        status = "ok" if proc.returncode == 0 else f"failed (exit {proc.returncode})"
        out, err = proc.stdout, proc.stderr
    except subprocess.TimeoutExpired as exc:
        status = f"timeout (> {timeout:g} s)"
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")
    seconds = time.perf_counter() - t0
    after = _snapshot()
    written = sorted(p.name for p, m in after.items() if before.get(p) != m)
    log = LOGS / f"{script.stem}.log"
    log.write_text(f"$ {' '.join(cmd)}\n# {status}, {seconds:.1f} s\n\n{out}\n"
                   f"--- stderr ---\n{err}")
    return {"benchmark": script.stem, "status": status, "seconds": seconds,
            "outputs": written, "log": str(log.relative_to(HERE.parent)),
            "last_line": (err.strip().splitlines() or [""])[-1] if status != "ok" else ""}


def summary_markdown(rows: list[dict], total: float, quick: bool) -> str:
    lines = [f"Machine: {machine()}",
             f"Mode: {'quick' if quick else 'full'}; total wall time {total:.0f} s.", "",
             "| benchmark | status | wall time (s) | outputs in benchmarks/results/ |",
             "|---|---|---|---|"]
    for r in rows:
        outs = ", ".join(r["outputs"]) if r["outputs"] else "(none)"
        lines.append(f"| {r['benchmark']} | {r['status']} | {r['seconds']:.1f} | {outs} |")
    failed = [r for r in rows if r["status"] != "ok"]
    for r in failed:
        lines.append(f"\n{r['benchmark']}: {r['status']}: {r['last_line']} (see {r['log']})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Run every benchmark and print a summary.")
    ap.add_argument("--quick", action="store_true",
                    help="smaller sweeps where a benchmark supports it")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these benchmarks")
    ap.add_argument("--skip", nargs="+", metavar="NAME", default=[],
                    help="do not run these benchmarks")
    ap.add_argument("--timeout", type=float, default=None,
                    help=f"per-benchmark limit in seconds (default: the script's "
                         f"HANG_GUARD_S, else {DEFAULT_TIMEOUT:g})")
    ap.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    args = ap.parse_args(argv)
    if args.timeout is not None and not args.timeout > 0:
        ap.error(f"--timeout must be > 0 seconds, got {args.timeout!r}")
    scripts = discover()
    names = [p.stem for p in scripts]
    for name in (args.only or []) + args.skip:
        if name not in names:
            ap.error(f"unknown benchmark {name!r}; choose from {', '.join(names)}")
    if args.only:
        scripts = [p for p in scripts if p.stem in args.only]
    scripts = [p for p in scripts if p.stem not in args.skip]
    if args.list:
        print("\n".join(p.stem for p in scripts))
        return 0
    print(f"machine: {machine()}")
    RESULTS.mkdir(exist_ok=True)
    rows = []
    t0 = time.perf_counter()
    bar = tqdm(scripts, unit="benchmark", file=sys.stderr)
    for script in bar:
        bar.set_postfix_str(script.stem)
        rows.append(run_one(script, quick=args.quick,
                            timeout=hang_guard(script, args.timeout)))
        bar.write(f"{script.stem}: {rows[-1]['status']} in {rows[-1]['seconds']:.1f} s")
    total = time.perf_counter() - t0
    text = summary_markdown(rows, total, args.quick)
    print()
    print(text)
    (RESULTS / "run_all_summary.md").write_text(text + "\n")
    with open(RESULTS / "run_all_summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["benchmark", "status", "seconds", "outputs", "log",
                                           "machine"])
        w.writeheader()
        for r in rows:
            w.writerow({"benchmark": r["benchmark"], "status": r["status"],
                        "seconds": f"{r['seconds']:.2f}", "outputs": " ".join(r["outputs"]),
                        "log": r["log"], "machine": machine()})
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
