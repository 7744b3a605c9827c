"""Cells of notebooks/03_fit_order_benchmark.ipynb (built by build_notebooks.py)."""

CELLS = [
("md", r"""
# 03 — Error versus order for every approximation method

Targets:

* `s^0.5` on `[1e-3, 1e3]` rad/s (the usual reference case of Oustaloup's filter);
* the canceller of Example 1 (`v = 20`, zero 8.2057) on `[5e-3, 1e3]`, in the loop with
  `C2 = 0.1 + 0.5 s`, step responses on `[0, 40]` s;
* the canceller of Example 2 (`v = 5`, three zeros) on `[0.05, 1e3]`, with `C2 = 5 + 2 s`,
  step responses on `[0, 6]` s.

Methods: Oustaloup and refined Oustaloup (for the cancellers: the peers' term-wise
replacement of every `s^a`), and the whole-function fits `lsq`, `minimax`, `optimal` of
`fa.approximate`. Measured for each method and order: the frequency-domain error (max dB and
max degrees over 1201 log-spaced points of the band), the closed-loop time-domain error
`max |y_approx - y_exact|` (python-control loop versus exact fractional loop, `fa.compare`),
and the fit time. The x axis is always the number of **states**.

Orders and grids are kept modest so that the notebook runs in about a minute; the full
sweep with medians of repeated timings is `benchmarks/bench_fit_order.py`.
"""),
("code", r"""
import os
import pathlib
import platform
import re
import time
import warnings
from fractions import Fraction

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

import fracapprox as fa

FIGDIR = pathlib.Path(os.environ.get("FRACAPPROX_FIGDIR", "."))
FITS = ("lsq", "minimax", "optimal")
TERMWISE = ("oustaloup", "refined-oustaloup")
METHODS = TERMWISE + FITS
FIT_ORDERS = (4, 6, 8, 10, 12, 14, 16)  # states of the whole-function fits
OUSTALOUP_N = (1, 2, 3, 4, 5, 6, 7)      # N: 2N + 1 pole/zero pairs per s^a term
TERMWISE_N = (1, 2, 3)                   # term-wise models of the cancellers (many states)
# timings are medians of REPEAT runs; the test suite, which checks the errors and not the
# times, sets FRACAPPROX_NB_REPEAT=1 (each fit once: the notebook's errors are the same)
REPEAT = int(os.environ.get("FRACAPPROX_NB_REPEAT", "3"))
print(f"{platform.machine()}, {os.cpu_count()} cores, numpy {np.__version__}")
"""),
("code", r"""
def timed(fun, *args, repeat=REPEAT, **kw):
    '''fun(*args, **kw), and the median of ``repeat`` wall times (s): one run is noisy.'''
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fun(*args, **kw)
        times.append(time.perf_counter() - t0)
    return out, float(np.median(times))


def sweep_power(alpha, band):
    H = fa.s ** Fraction(alpha).limit_denominator(1000)
    rows = []
    for N in OUSTALOUP_N:
        for name, fun in (("oustaloup", fa.oustaloup), ("refined-oustaloup", fa.refined_oustaloup)):
            a, sec = timed(fun, alpha, band, N)
            rows.append(dict(method=name, N=N, approx=a, time_s=sec))
    for n in FIT_ORDERS:
        for m in FITS:
            a, sec = timed(fa.approximate, H, m, order=n, band=band)
            rows.append(dict(method=m, N=n, approx=a, time_s=sec))
    for r in rows:
        a = r["approx"]
        r.update(states=a.order, max_db=a.error.max_db, max_deg=a.error.max_deg,
                 stable=a.is_stable)
    return H, rows


H05, power_rows = sweep_power(0.5, (1e-3, 1e3))
print(f"{'method':>18} {'N/order':>7} {'states':>6} {'max dB':>9} {'max deg':>9} {'time s':>7}")
for r in power_rows:
    print(f"{r['method']:>18} {r['N']:7d} {r['states']:6d} {r['max_db']:9.4f} "
          f"{r['max_deg']:9.4f} {r['time_s']:7.3f}")
"""),
("code", r"""
def pick(rows, method, key="N", value=None):
    return next(r for r in rows if r["method"] == method and r[key] == value)


# Independent figures, measured with a separate implementation of the filters' closed-form
# zeros and poles (Oustaloup et al., IEEE TCAS-I 47(1), 2000; the refined filter of Xue,
# Zhao and Chen, Proc. ICMA 2006), not with fracapprox: Oustaloup N = 5 on its own band
# 1.39 dB / 22.5 deg, refined (b = 10, d = 9) 0.46 dB / 4.8 deg; optimised poles + minimax
# with 11 poles 0.25 deg.
o5, r5 = pick(power_rows, "oustaloup", value=5), pick(power_rows, "refined-oustaloup", value=5)
print(f"Oustaloup N = 5: {o5['max_db']:.3f} dB / {o5['max_deg']:.2f} deg (independent: 1.39 / 22.5)")
print(f"refined N = 5:   {r5['max_db']:.3f} dB / {r5['max_deg']:.2f} deg (independent: 0.46 / 4.8)")
assert o5["states"] == 11 and abs(o5["max_deg"] / 22.5 - 1) < 0.05
assert abs(o5["max_db"] / 1.39 - 1) < 0.1
assert r5["states"] == 13 and r5["max_deg"] < 6.0
# check one reported error against an independent evaluation of s^0.5 = sqrt(j w)
w = np.logspace(-3, 3, 3001)
a10 = pick(power_rows, "optimal", value=10)["approx"]
deg = np.abs(np.degrees(np.angle(a10(1j * w) / np.sqrt(1j * w))))
assert np.isclose(deg.max(), a10.error.max_deg, rtol=0.02)
# whole-function fits are stable by construction; 'optimal' decays geometrically with order
assert all(r["stable"] for r in power_rows if r["method"] in FITS)
opt = [pick(power_rows, "optimal", value=n)["max_deg"] for n in FIT_ORDERS]
assert opt[-1] < opt[0] / 100 and pick(power_rows, "optimal", value=12)["max_deg"] < 0.5
# Oustaloup does not improve with order over its own band (set by the band edges)
ous = [pick(power_rows, "oustaloup", value=N)["max_deg"] for N in OUSTALOUP_N[2:]]
assert max(ous) / min(ous) < 1.2
"""),
("md", r"""
## The paper's cancellers: frequency and closed-loop errors
"""),
("code", r"""
CANCELLERS = {
    "C1, Ex. 1 (v = 20)": dict(G=fa.plants.example1(), v=20, C2=fa.pid(0.1, kd=0.5),
                               band=(5e-3, 1e3), t=np.linspace(0.0, 40.0, 2001)),
    "C1, Ex. 2 (v = 5)": dict(G=fa.plants.example2(), v=5, C2=fa.pid(5.0, kd=2.0),
                              band=(0.05, 1e3), t=np.linspace(0.0, 6.0, 1201)),
}


def sweep_canceller(case):
    G, C2, band, t = case["G"], case["C2"], case["band"], case["t"]
    C1, _ = fa.partial_cancel(G, case["v"])
    exact = fa.closed_loop(G, C2 * C1).step(t)  # computed once, reused by every comparison
    rows = []
    todo = [(m, N) for N in TERMWISE_N for m in TERMWISE] + \
           [(m, n) for n in FIT_ORDERS for m in FITS]
    for m, n in todo:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fa.UnstableFitWarning)  # term-wise: reported below
            # term-wise models are far from minimal: their balanced realisation drops the
            # states with negligible Hankel singular values and says so (warnings silenced)
            warnings.simplefilter("ignore", UserWarning)
            a, sec = timed(fa.approximate, C1, m, order=n, band=band)
            cmp = fa.compare(G, C2, C1, a, t, exact=exact)
        rows.append(dict(method=m, N=n, states=a.order, max_db=a.error.max_db,
                         max_deg=a.error.max_deg, stable=a.is_stable,
                         loop_stable=cmp.stable["approx"], err_y=cmp.max_abs_error["y"],
                         err_u=cmp.max_abs_error["u"], time_s=sec))
    return C1, rows


canceller_rows = {}
for name, case in CANCELLERS.items():
    C1, rows = sweep_canceller(case)
    canceller_rows[name] = rows
    print(name, "band", case["band"])
    print(f"{'method':>18} {'N/order':>7} {'states':>6} {'max dB':>9} {'max deg':>9} "
          f"{'max|dy|':>9} {'max|du|':>9} {'loop':>8} {'time s':>7}")
    for r in rows:
        print(f"{r['method']:>18} {r['N']:7d} {r['states']:6d} {r['max_db']:9.4f} "
              f"{r['max_deg']:9.4f} {r['err_y']:9.2e} {r['err_u']:9.2e} "
              f"{'stable' if r['loop_stable'] else 'UNSTABLE':>8} {r['time_s']:7.3f}")
"""),
("code", r"""
for name, rows in canceller_rows.items():
    fits = [r for r in rows if r["method"] in FITS]
    assert all(r["stable"] and r["loop_stable"] for r in fits), name
    # a closed-loop error below 1e-3 with at most 16 states (optimal)
    best = min(r["err_y"] for r in fits if r["method"] == "optimal" and r["states"] <= 16)
    assert best < 1e-3, (name, best)
    # the closed-loop error shrinks with the frequency error (optimal fits)
    o = [r for r in fits if r["method"] == "optimal"]
    assert o[-1]["err_y"] < o[0]["err_y"] / 10 and o[-1]["max_deg"] < o[0]["max_deg"] / 10
    # term-wise models (one filter per fractional term, design band = band) stall above 1 deg
    tw = [r for r in rows if r["method"] in TERMWISE]
    assert min(r["max_deg"] for r in tw) > 1.0
ex1 = canceller_rows["C1, Ex. 1 (v = 20)"]
assert min(r["err_y"] for r in ex1 if r["method"] == "optimal" and r["states"] <= 10) < 1e-3
"""),
("code", r"""
def plot_errors(axes):
    colors = dict(zip(METHODS, ("C0", "C1", "C2", "C3", "C4")))
    panels = [("s^0.5 on [1e-3, 1e3]", power_rows, "max_deg", "max phase error (deg)")]
    for name, rows in canceller_rows.items():
        panels.append((name + ": frequency", rows, "max_deg", "max phase error (deg)"))
    for name, rows in canceller_rows.items():
        panels.append((name + ": closed loop", rows, "err_y", "max |y_a - y| (step)"))
    last = list(canceller_rows)[-1]
    panels.append(("fit time, " + last, canceller_rows[last], "time_s",
                   f"seconds (median of {REPEAT})"))
    for ax, (title, rows, key, ylabel) in zip(axes, panels):
        for m in METHODS:
            rr = [r for r in rows if r["method"] == m]
            x = [r["states"] for r in rr]
            y = [r[key] if np.isfinite(r[key]) else np.nan for r in rr]
            ax.loglog(x, y, "o-", color=colors[m], label=m, ms=4)
        if key != "time_s":
            ax.axhline(0.1 if key == "max_deg" else 1e-3, color="k", ls=":", lw=0.8)
        ax.set(title=title, xlabel="states", ylabel=ylabel)
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)


fig, axes = plt.subplots(2, 3, figsize=(15, 8))
plot_errors(axes.ravel())
plt.tight_layout()
FIGDIR.mkdir(parents=True, exist_ok=True)
fig.savefig(FIGDIR / "nb03_error_vs_order.png", dpi=80)
plt.show()
"""),
("md", r"""
Errors on log scales (bottom right: fit times for Example 2). The dotted lines are the targets of the table below (0.1° and 1e-3).
Term-wise Oustaloup models of the cancellers sit far to the right (one Oustaloup filter per
fractional term of `C1`) and their error is set by the band edges, not by `N`; a missing
point in the closed-loop panels is an unstable approximated loop.
"""),
("code", r"""
fig, ax = plt.subplots(1, 3, figsize=(15, 3.8))
for a, (title, rows) in zip(ax, [("s^0.5", power_rows)] + list(canceller_rows.items())):
    for m in METHODS:
        rr = [r for r in rows if r["method"] == m]
        a.loglog([r["states"] for r in rr], [r["time_s"] for r in rr], "o-", ms=4, label=m)
    a.set(title=f"fit time: {title}", xlabel="states", ylabel=f"seconds (median of {REPEAT})")
    a.grid(alpha=0.3, which="both")
ax[0].legend(fontsize=8)
plt.tight_layout()
plt.show()
"""),
("md", r"""
Fit times, medians of 3 runs on this machine (more repeats in the benchmark): the
Oustaloup closed forms and `lsq` take milliseconds, `minimax` (an SOCP) and `optimal` (pole
relocation, then the minimax step) are the slowest; all are far below a second here.

## States needed for 0.1° (frequency) and 1e-3 (closed-loop step)
"""),
("code", r"""
def needed(rows, method, key, target):
    rr = sorted((r for r in rows if r["method"] == method), key=lambda r: r["states"])
    ok = [r["states"] for r in rr if np.isfinite(r[key]) and r[key] <= target]
    if ok:
        return str(ok[0])
    best = min((r[key] for r in rr if np.isfinite(r[key])), default=float("inf"))
    return f"> {rr[-1]['states']} (best {best:.2g})"


header = ["method", "s^0.5: 0.1 deg"] + [f"{n}: {lab}" for n in canceller_rows
                                         for lab in ("0.1 deg", "1e-3 step")]
table = []
for m in METHODS:
    row = [m, needed(power_rows, m, "max_deg", 0.1)]
    for rows in canceller_rows.values():
        row += [needed(rows, m, "max_deg", 0.1), needed(rows, m, "err_y", 1e-3)]
    table.append(row)
print("| " + " | ".join(header) + " |")
print("|" + "---|" * len(header))
for row in table:
    print("| " + " | ".join(row) + " |")
opt_row = table[METHODS.index("optimal")]
assert all(not x.startswith(">") for x in opt_row[1:])  # optimal meets every target here
"""),
("code", r"""
# The README copy of this table (docs/notebooks.md) must be this notebook's: in a
# checkout, every count of states must match, and every "best" error to 15 % (printed with
# two digits; the minimax solver's last digits vary between runs/machines).
readme_md = pathlib.Path(fa.__file__).resolve().parent.parent / "docs/notebooks.md"


def _cell_values(text):
    m = re.fullmatch(r"(>\s*)?(\d+)(\s*\(best ([-+.\deE]+)\))?", text.strip())
    assert m, f"unreadable table cell {text!r}"
    return bool(m.group(1)), int(m.group(2)), float(m.group(4)) if m.group(4) else None


if readme_md.is_file():
    doc = {}
    for line in readme_md.read_text().splitlines():
        cells = [x.strip() for x in line.strip().strip("|").split("|")]
        if line.startswith("| ") and cells[0] in METHODS:
            doc[cells[0]] = cells[1:]
    assert sorted(doc) == sorted(METHODS), f"{readme_md}: rows {sorted(doc)}"
    for row in table:
        for ours, theirs in zip(row[1:], doc[row[0]], strict=True):
            (g1, n1, b1), (g2, n2, b2) = _cell_values(ours), _cell_values(theirs)
            assert (g1, n1) == (g2, n2) and (b1 is None) == (b2 is None), (row[0], ours, theirs)
            assert b1 is None or abs(b1 / b2 - 1) < 0.15, (row[0], ours, theirs)
    print(f"{readme_md.name}: the README table agrees with this run")
elif (readme_md.parent.parent.parent / "pyproject.toml").is_file():
    raise FileNotFoundError(f"{readme_md} is missing from this checkout")
else:
    print(f"{readme_md} not found (installed outside a checkout): README comparison skipped")
"""),
("md", r"""
**Reading.** Only the whole-function fits reach 0.1° with a modest number of states; the
peers' Oustaloup filters stall at the error set by their band edges (design them wider than
the band of use), and their term-wise models of the cancellers cost one filter per
fractional term. `optimal` meets each target with the fewest states; the closed-loop column
is what matters for a controller: it is the error the user will see in `y(t)`.
"""),
]
