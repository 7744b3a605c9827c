"""Paper versus searched designs (Examples 1 and 2) and robustness to a mis-known zero.

Runs :func:`fracapprox.design` on the paper's plants with the constraints
undershoot <= 1 % and peak control effort (max |u| over t >= 0.01 s) <= the
paper's design's, minimising ITAE on the paper's horizon (60 s / 10 s); the
screening of uniform degrees runs through a ``ProcessPoolExecutor`` of
``--workers`` processes. Then the robustness of Example 1 (paper and found
designs) when the canceller is built with ``z_hat = z (1 + delta)``,
``delta = +-5 %, +-10 %``, and when the flexible mode's frequency or damping is
off by +-20 %.

Writes ``benchmarks/results/design_table.csv``,
``benchmarks/results/design_robustness.csv`` and the README section
``docs/design.md``; prints the tables. Timing is printed, never checked.

Run: ``.venv/bin/python benchmarks/design_table.py [--workers 2] [--quick]``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import fracapprox as fa
from fracapprox.tuning._objectives import time_grid

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE.parent / "docs" / "design.md"
COLS = ("itae", "iae", "undershoot", "overshoot", "settling_time", "peak_u")
LATE_T = 0.1  # start of the window of peak_u_late (s)


def _row(example, label, d):
    m = d.metrics
    return {
        "example": example, "design": label, "v": "(" + ", ".join(map(str, d.v)) + ")",
        "controller": d.controller,
        # 6 digits: enough to rebuild the design (4 digits moved Example 2's undershoot from
        # 0.99999 % to 1.0008 %, across the bound)
        "params": ", ".join(f"{k}={float(x):.6g}" for k, x in d.params.items()),
        **{k: m[k] for k in COLS}, "peak_u_time": m["peak_u_time"],
        "peak_u_late": _peak_late(d), "feasible": d.feasible, "horizon": d.horizon,
        "evaluations": len(d.history),
    }


def _peak_late(d):
    """max |u(t)| over t >= LATE_T (exact response on the design's grid): the effort after the
    initial 1/t^(1/v) spike, which a peak at the window edge t = 0.01 s does not describe."""
    t, _ = time_grid(d.horizon, integer_order=d.loop().is_integer_order)
    return fa.peak_effort(t, d.loop().step(t).outputs["u"], t_min=LATE_T)[0]


def _md_design(rows):
    out = ["| example | design | v | C2 | ITAE | IAE | undershoot | overshoot | settling (2 %) "
           "| peak u (t >= 0.01 s) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(
            f"| {r['example']} | {r['design']} | {r['v']} | {r['controller']} {r['params']} "
            f"| {r['itae']:.4g} | {r['iae']:.4g} | {100 * r['undershoot']:.3f} % "
            f"| {100 * r['overshoot']:.1f} % | {r['settling_time']:.3g} s "
            f"| {r['peak_u']:.4g} (t = {r['peak_u_time']:.3g} s) |")
    return "\n".join(out)


def _md_robust(rows):
    out = ["| design | perturbation | stable (Matignon margin) | undershoot | overshoot "
           "| settling (2 %) | ITAE |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["stable"]:
            out.append(f"| {r['design']} | {r['perturbation']} | yes ({r['margin']:.4f}) "
                       f"| {100 * r['undershoot']:.3f} % | {100 * r['overshoot']:.1f} % "
                       f"| {r['settling_time']:.3g} s | {r['itae']:.4g} |")
        else:
            out.append(f"| {r['design']} | {r['perturbation']} | **no** ({r['margin']:.4f}) "
                       f"| - | - | - | - |")
    return "\n".join(out)


def _best_of(d, keep):
    pool = [c for c in d.history if c.status == "ok" and c.feasible and keep(c.v)]
    return min(pool, key=lambda c: c.value) if pool else None


def _best_uniform(d):
    return _best_of(d, lambda v: len(set(v)) == 1)


def _best_dissimilar(d):
    return _best_of(d, lambda v: len(set(v)) > 1)


def _best_at(d, v):
    return _best_of(d, lambda w: w == v)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="processes for the v screening")
    ap.add_argument("--quick", action="store_true", help="small budget (smoke run)")
    ap.add_argument("--readme-only", action="store_true",
                    help="rebuild the tables and docs/design.md from the saved results")
    args = ap.parse_args(argv)
    RESULTS.mkdir(exist_ok=True)
    if args.readme_only:
        rows, rob = _load(RESULTS / "design_table.csv"), _load(RESULTS / "design_robustness.csv")
        meta = json.loads((RESULTS / "design_timings.json").read_text())
        README.write_text(_readme(_md_design(rows), _md_robust(rob), meta["timings"],
                                  meta["workers"], meta["machine"], rows, rob))
        print(f"wrote {README}")
        return
    budget = dict(maxfev=15, polish_maxfev=20, v_values=(2, 5, 20)) if args.quick else {}
    machine = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} logical cores, "
               f"Python {platform.python_version()}, {platform.system()}")
    rows, timings = [], {}
    with ProcessPoolExecutor(max_workers=args.workers) as ex:
        found = {}
        for example in (1, 2):
            paper = fa.paper_design(example)
            rows.append(_row(example, "paper", paper))
            t0 = time.perf_counter()
            d = fa.design(paper.G, "pd", constraints={"undershoot": 0.01,
                                                      "peak_u": paper.metrics["peak_u"]},
                          executor=ex, **budget)
            timings[str(example)] = time.perf_counter() - t0
            found[example] = d
            cons = {"undershoot": 0.01, "peak_u": paper.metrics["peak_u"]}
            if example == 2:
                at5 = _best_at(d, paper.v)
                if at5 is not None:
                    rows.append(_row(example, "search, PD retuned at the paper's v",
                                     fa.evaluate_design(paper.G, at5.v, at5.params)))
                bu = _best_uniform(d)
                if bu is not None:
                    rows.append(_row(example, "search, best uniform v",
                                     fa.evaluate_design(paper.G, bu.v, bu.params)))
                bd = _best_dissimilar(d)
                if bd is not None:
                    rows.append(_row(example, "search, best dissimilar v tried",
                                     fa.evaluate_design(paper.G, bd.v, bd.params)))
                rows.append(_row(example, "search result (PD)", d))
            else:
                rows.append(_row(example, "search (PD)", d))
            t0 = time.perf_counter()
            # seeded from the PD found (ki = kp/100, lam = mu = 1 added), not the paper's PD
            fo = fa.design(paper.G, "fopid", d.v, constraints=cons, start=dict(d.params), **{
                k: x for k, x in budget.items() if k != "v_values"})
            timings[f"fopid{example}"] = time.perf_counter() - t0
            rows.append(_row(example, "search (FOPID at the PD's v)", fo))
        # robustness, Example 1 (paper and found) and Example 2 (found)
        G1 = found[1].G
        plant_cases = {f"flexible-mode wn {100 * (a - 1):+.0f} %": fa.perturb_mode(G1, wn_scale=a)
                       for a in (0.8, 1.2)}
        plant_cases.update({f"flexible-mode zeta {100 * (a - 1):+.0f} %":
                            fa.perturb_mode(G1, zeta_scale=a) for a in (0.8, 1.2)})
        rob = []
        deltas = (-0.10, -0.05, 0.0, 0.05, 0.10)
        for label, d, cases in (("Ex. 1 paper", fa.paper_design(1), plant_cases),
                                ("Ex. 1 found", found[1], plant_cases),
                                ("Ex. 2 found", found[2], None)):
            for c in fa.robustness(d, cases, zero_errors=deltas, executor=ex):
                m = c.metrics or {}
                rob.append({"design": label, "perturbation": c.label, "stable": c.stable,
                            "margin": c.stability_margin, **{k: m.get(k, float("nan"))
                                                             for k in COLS}})
    with open(RESULTS / "design_table.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(RESULTS / "design_robustness.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rob[0]))
        w.writeheader()
        w.writerows(rob)
    if not args.quick:
        (RESULTS / "design_timings.json").write_text(json.dumps(
            {"timings": {str(k): x for k, x in timings.items()}, "workers": args.workers,
             "machine": machine}, indent=1))
    t1, t2 = _md_design(rows), _md_robust(rob)
    print(t1, "\n")
    print(t2, "\n")
    print(f"search time: Example 1 {timings['1']:.0f} s, Example 2 {timings['2']:.0f} s "
          f"({args.workers} workers; {machine})")
    if not args.quick:
        README.parent.mkdir(parents=True, exist_ok=True)
        README.write_text(_readme(t1, t2, timings, args.workers, machine, rows, rob))
        print(f"wrote {README}")


def _load(path):
    """Rows of a saved CSV with numbers and booleans restored."""
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k, x in r.items():
                if x in ("True", "False"):
                    r[k] = x == "True"
                elif k in COLS or k in ("margin", "horizon", "evaluations", "example",
                                        "peak_u_time", "peak_u_late"):
                    r[k] = int(x) if k in ("example", "evaluations") else float(x)
            out.append(r)
    return out


def _findings(rows, rob) -> str:
    def get(example, label):
        return next(r for r in rows if r["example"] == example and r["design"] == label)

    out = []
    for ex, found in ((1, "search (PD)"), (2, "search result (PD)")):
        p, f = get(ex, "paper"), get(ex, found)
        fo = get(ex, "search (FOPID at the PD's v)")
        out.append(
            f"- Example {ex}: the PD found (v = {f['v']}) lowers ITAE by "
            f"{100 * (1 - f['itae'] / p['itae']):.0f} % and the settling time from "
            f"{p['settling_time']:.3g} s to {f['settling_time']:.3g} s with undershoot "
            f"{100 * f['undershoot']:.2f} % (paper: {100 * p['undershoot']:.2f} %) and peak u "
            f"{f['peak_u']:.4g} <= {p['peak_u']:.4g}; the FOPID at the same v reaches ITAE "
            f"{fo['itae']:.4g}, settling {fo['settling_time']:.3g} s.")
    edge = [ex for ex, found in ((1, "search (PD)"), (2, "search result (PD)"))
            if get(ex, "paper")["peak_u_time"] == get(ex, found)["peak_u_time"] == 0.01]
    if edge:
        late = "; ".join(
            f"{get(ex, 'paper')['peak_u_late']:.4g} (paper) vs "
            f"{get(ex, 'search (PD)' if ex == 1 else 'search result (PD)')['peak_u_late']:.4g}"
            f" (found)" + (f" in Example {ex}" if len(edge) > 1 else "") for ex in edge)
        out.append(f"- Peak effort, Example {', '.join(map(str, edge))}: the peaks of the paper's "
                   "and the found PD are both at the window edge t = 0.01 s (|u| decreases "
                   "from +inf at 0+), so the bound compares |u(0.01 s)| only; max |u| over "
                   f"t >= {LATE_T:g} s: {late}.")
    f1 = get(1, "search (PD)")
    if f1["v"] == "(25)":
        out.append("- Example 1: the best v is the largest screened (25); ITAE falls slowly with "
                   "v there, larger v were not screened (each step of v adds ~5 to the Matignon "
                   "degree).")
    bu, bd = get(2, "search, best uniform v"), get(2, "search, best dissimilar v tried")
    at5 = get(2, "search, PD retuned at the paper's v")
    out.append(f"- Example 2, dissimilar degrees: the best dissimilar tuple tried, {bd['v']}, "
               f"has ITAE {bd['itae']:.4g} and settling {bd['settling_time']:.3g} s against "
               f"{bu['itae']:.4g} and {bu['settling_time']:.3g} s for the best uniform "
               f"{bu['v']}: with these constraints, +-1 moves around the best uniform v did "
               f"{'not ' if bd['itae'] >= bu['itae'] else ''}improve. At the paper's v = 5 the "
               f"best PD found under undershoot <= 1 % has ITAE {at5['itae']:.4g} (worse than "
               "the paper's, whose undershoot is 4.7 %); the search beats the paper by "
               "lowering v and nearly removing the derivative action (see kd above).")
    stable = sum(r["stable"] for r in rob)
    zero = [r for r in rob if r["perturbation"].startswith("z ") and r["stable"]]
    nominal = {r["design"]: r for r in rob if r["perturbation"] == "nominal"}
    dus = max(abs(r["undershoot"] - nominal[r["design"]]["undershoot"]) for r in zero)
    dts = max(abs(r["settling_time"] - nominal[r["design"]]["settling_time"]) for r in zero)
    out.append(f"- Robustness: {stable} of {len(rob)} perturbed loops are stable (exact test); "
               f"a zero off by up to +-10 % moves the undershoot by at most "
               f"{100 * dus:.2f} percentage point and the settling time by at most {dts:.2g} s "
               "(the canceller's factors (s/z)^(k/v) change by only (1 + delta)^(-k/v)). A "
               "design that sits on the undershoot bound crosses it slightly when z is "
               "over-estimated (Example 2, last rows).")
    return "\n".join(out)


def _readme(t1, t2, timings, workers, machine, rows, rob) -> str:
    return f"""# Design beyond the paper: automatic v and controller, dissimilar v, robustness

The paper tunes `v` and the PD "by a simple trial and error" and notes that neither design is
optimal. `fa.design` searches them on the **exact** fractional loop: every candidate is first
checked by the exact stability test (Matignon on `w = s^(1/N)`; unstable candidates are rejected,
not simulated), then its exact step response (pole subtraction + parabola contour) is scored.

```python
import fracapprox as fa
paper = fa.paper_design(1)                       # v = 20, C2 = 0.1 + 0.5 s, exact metrics
d = fa.design(fa.plants.example1(), "pd",        # or "pid", "fopid"
              constraints={{"undershoot": 0.01, "peak_u": paper.metrics["peak_u"]}})
print(d.v, d.params, d.metrics)                  # d.C2 is a FracTF, d.history the candidates
rows = fa.robustness(d, zero_errors=(-0.1, -0.05, 0.05, 0.1))   # mis-known zero
```

Metrics (`fracapprox.tuning._objectives`): reference `r = 1`, horizon 60 s (Example 1) / 10 s
(Example 2; other plants: three times the starting loop's 2 % settling time, and the plant
may have a dead time, see [dead-time.md](dead-time.md)),
1200 uniform steps plus 120 log-spaced points on [0.01, 1] s; ITAE = int t|1 - y| dt and
IAE = int |1 - y| dt by the trapezoid rule with the zeros of `1 - y` as extra nodes (error bound
`|I_h - I_2h|` recorded); undershoot and
overshoot as fractions of the reference, refined between samples (`refine_extrema`: a sampled
minimum missed 0.0009 percentage point of Example 2's undershoot); 2 % settling time;
**peak u = max |u(t)| over t >= H/6000** (0.01 s on Example 1's 60 s horizon, 1.67 ms on Example
2's 10 s; `fa.peak_effort`: with an ideal PD and the canceller `u(t) ~ t^(-1/v)` is infinite at
0+, so the window starts after 0+, at a fixed fraction of the horizon; an impulse in `u`, as with
`v = 1`, counts as infinite). Search: uniform `v` in (1, 2, 3, 4, 5, 6, 8, 10, 12, 15,
20, 25), one bounded Nelder-Mead run (40 evaluations, log-gains) per `v` started from the paper's
gains; for several zeros a coordinate search on (v1, v2, v3) (+-1 moves); a final polish (120
evaluations); constraints enter as an exact penalty and the result is the best **feasible**
candidate. Constraints here: undershoot <= 1 %, peak u <= the paper design's.

## Paper versus found designs

{t1}

{_findings(rows, rob)}

Example 2: the dissimilar-degree search starts from the best uniform `v` and accepts any
improving `v_i +- 1` move; "best uniform v", "best dissimilar v tried" and "PD retuned at the
paper's v" are the best feasible candidates of that kind in the same run (re-evaluated).
FOPID rows: `kp + ki/s^lam + kd s^mu` searched at the PD's degrees from the PD found
(`ki = kp/100`, `lam = mu = 1` added), orders rounded to
multiples of `1/N` (`N` a multiple of `lcm(v)`, at least 10) so the loop stays commensurate.
An undershoot shown as 1.000 % sits on the bound (<= 1 % to the digits shown).

## Robustness to a mis-known zero (and to the flexible mode)

The canceller is built with `z_hat = z (1 + delta)` while the plant keeps its true zero (all
three zeros scaled by the same `delta` for Example 2); flexible mode: the least damped pole pair
of Example 1 with its natural frequency or damping off by +-20 % (`fa.perturb_mode`), controller
unchanged. Stability by the exact test (Matignon margin > 1 means stable).

{t2}

Regenerate: `.venv/bin/python benchmarks/design_table.py` (writes
`benchmarks/results/design_table.csv`, `design_robustness.csv` and this section). Search time on
{machine}: PD search (12 uniform degrees, then dissimilar moves) Example 1 {timings["1"]:.0f} s,
Example 2 {timings["2"]:.0f} s with {workers} worker processes
(`executor=ProcessPoolExecutor(...)`); FOPID at fixed v {timings["fopid1"]:.0f} s /
{timings["fopid2"]:.0f} s (serial).

Parallel sweeps take any `concurrent.futures` executor; a Dask cluster works the same way
(optional: `pip install "dask[distributed]"`):

```python
from dask.distributed import Client, LocalCluster
with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
    d = fa.design(fa.plants.example2(), executor=client.get_executor())
    rows = fa.robustness(d, zero_errors=(-0.1, 0.1), executor=client.get_executor())
```
"""


if __name__ == "__main__":
    main()
