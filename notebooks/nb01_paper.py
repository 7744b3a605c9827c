"""Cells of notebooks/01_paper_reproduction.ipynb (built by build_notebooks.py)."""

CELLS = [
("md", r"""
# 01 — Reproducing the paper: partial cancellation of non-minimum-phase zeros

Merrikh-Bayat & Bayat, *Method for undershoot-less control of non-minimum phase plants based
on partial cancellation of the non-minimum phase zero*. The loop of the paper (Fig. 2) is
`r -> C2 -> C1 -> G -> y` with unity negative feedback, `C1 = 1 / prod_i Q_{z_i, v}(s)` the
fractional canceller (eq. 4) and `C2` an ideal PD.

This notebook recomputes, with the **exact** fractional responses of `fracapprox` (no
integer-order approximation anywhere):

* Example 1 (one-link flexible arm, eq. 7): Fig. 3 (`v = 15, 20, 25`, `C2 = 0.1 + 0.5 s`) and
  Fig. 4 (`v = 2`, `C2 = 0.05 + 0.05 s`);
* Example 2 (identified flexible manipulator, eq. 12): Fig. 5 (`v = 4, 5, 6`, `C2 = 5 + 2 s`),
  plus the dissimilar degrees `v = (3, 2, 4)` the paper mentions;
* the same loops **without** the canceller (`v = 1`): stability first, a response only where
  the loop is stable;
* the control effort `u(t)`, and the gain / phase margins.

Every figure is followed by a caption stating what the paper claims and what we measured,
and by `assert`s that fail if a claim stopped holding. Only the public API
(`import fracapprox as fa`) is used.
"""),
("code", r"""
import os
import pathlib
import re
import warnings

import control
import matplotlib.pyplot as plt
import numpy as np

import fracapprox as fa

# The headline figure is saved here (build_notebooks.py --figures sets it to docs/img).
FIGDIR = pathlib.Path(os.environ.get("FRACAPPROX_FIGDIR", "."))
# Same time grids as benchmarks/paper_table.py (the README table of time responses).
N_T = 6001
T_END = {1: 60.0, 2: 10.0}
PLANTS = {1: fa.plants.example1(), 2: fa.plants.example2()}
print("nmp zeros, Example 1:", fa.nmp_zeros(PLANTS[1]))
print("nmp zeros, Example 2:", fa.nmp_zeros(PLANTS[2]))
"""),
("code", r"""
def run(example, v, kp, kd, n=N_T):
    '''Exact figures of one loop: stability, margins and (if stable) y, u and step_info.'''
    G = PLANTS[example]
    C1, P = fa.partial_cancel(G, v)
    C2 = fa.pid(kp, kd=kd)
    loop = fa.closed_loop(G, C2 * C1)
    st = loop.stability
    m = fa.margins(C2 * P, modulus_margin=False)  # gm and pm; sm (min |1 + L|) not shown here
    case = dict(example=example, v=v, C2=f"{kp:g} + {kd:g}s", kp=kp, kd=kd, C1=C1,
                stable=st.stable, matignon=st.margin, unstable_poles=st.unstable_poles,
                gm_db=m.gm_db, pm_deg=m.pm_deg, w_gc=m.w_gc, w_pc=m.w_pc)
    if not st.stable:
        return case
    t = np.linspace(0.0, T_END[example], n)
    r = loop.step(t)
    _, y, u = r  # output and control effort (r.outputs["y"], r.outputs["u"])
    info = fa.step_info(r.t, y, final_value=1.0)  # python-control's keys: Undershoot in %
    peak_u, t_u = fa.peak_effort(r.t, u, t_min=0.01)  # the paper's window, as in its table
    k10 = int(np.argmax(y >= 0.1))  # the initial phase: before y first reaches 10 %
    case.update(t=r.t, y=y, u=u, info=info, peak_u=peak_u, peak_u_time=t_u,
                initial_undershoot=max(0.0, -100.0 * float(y[:k10 + 1].min())),  # percent
                t_undershoot=float(r.t[np.argmin(y)]),
                max_error=float(max(r.error_y.max(), r.error_u[1:].max())))
    return case


def show(cases):
    print(f"{'loop':>6} {'v':>9} {'C2':>12} {'stable':>6} {'under. %':>10} {'over. %':>9} "
          f"{'settle 2%':>9} {'rise':>7} {'peak|u|':>8} {'err est':>8}")
    for c in cases:
        head = f"{'Ex. ' + str(c['example']):>6} {str(c['v']):>9} {c['C2']:>12} {str(c['stable']):>6}"
        if not c["stable"]:
            poles = " ".join(f"{p:.4g}" for p in c["unstable_poles"][:4])
            print(head + f"  unstable poles: {poles}")
            continue
        i = c["info"]
        print(head + f" {i['Undershoot']:10.3f} {i['Overshoot']:9.1f} {i['SettlingTime']:9.2f} "
              f"{i['RiseTime']:7.3f} {c['peak_u']:8.3f} {c['max_error']:8.1e}")
"""),
("md", r"""
## Example 1 — Fig. 3: `v = 15, 20, 25`, `C2 = 0.1 + 0.5 s`
"""),
("code", r"""
fig3 = [run(1, v, 0.1, 0.5) for v in (15, 20, 25)]
show(fig3)

fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
for c in fig3:
    ax[0].plot(c["t"], c["y"], label=f"v = {c['v']}")
    ax[1].plot(c["t"], c["y"], label=f"v = {c['v']}")
ax[0].set(xlabel="t (s)", ylabel="y", title="Fig. 3: unit step response (exact)")
ax[1].set(xlim=(0, 2), ylim=(-0.02, 0.15), xlabel="t (s)", title="first 2 s: initial undershoot")
for a in ax:
    a.axhline(0, color="k", lw=0.5)
    a.grid(alpha=0.3)
    a.legend()
plt.tight_layout()
plt.show()
"""),
("code", r"""
us3 = [c["info"]["Undershoot"] for c in fig3]
print("undershoot (% of the final value):", [f"{u:.2f}" for u in us3])
print("initial undershoot (%, before y reaches 10 %):",
      [f"{c['initial_undershoot']:.2f}" for c in fig3])
print("time of the minimum of y (s):", [c["t_undershoot"] for c in fig3])
print("gain crossover (rad/s):", [f"{c['w_gc']:.4f}" for c in fig3])
print("rise time 10-90 % (s):", [f"{c['info']['RiseTime']:.3f}" for c in fig3])

# Claim: "the step response does not exhibit a sensible initial undershoot".
# Measured: 1.1 % (v = 15), 0.85 % (v = 20), 0.68 % (v = 25): the whole undershoot is the
# initial dip (minimum at t = 0.15 s). "Not sensible" is read as < 1.5 % of the final value
# (fa.step_info's Undershoot is in percent, as control.step_info's).
SENSIBLE = 1.5
for c in fig3:
    assert c["stable"] and c["max_error"] < 1e-10  # the caption's error estimate
    assert c["info"]["Undershoot"] < SENSIBLE, c["v"]
    assert c["t_undershoot"] < 1.0  # the dip is at the start, y has not yet risen
    assert c["initial_undershoot"] == c["info"]["Undershoot"]  # the only dip is the initial one
# The zero is cancelled more as v grows: the undershoot decreases strictly with v ...
assert us3[0] > us3[1] > us3[2]
# ... and "larger values of v decrease the bandwidth of the open-loop system":
assert fig3[0]["w_gc"] > fig3[1]["w_gc"] > fig3[2]["w_gc"]
assert fig3[0]["info"]["RiseTime"] < fig3[1]["info"]["RiseTime"] < fig3[2]["info"]["RiseTime"]
"""),
("md", r"""
**Fig. 3.** *Paper:* the step response "does not exhibit a sensible initial undershoot"
although the plant has one non-minimum-phase zero, and larger `v` lowers the bandwidth.
*Measured (exact responses, error estimate < 1e-10):* initial undershoot 1.1 %, 0.85 % and
0.68 % of the final value (minimum of `y` at `t = 0.15 s`) for `v = 15, 20, 25`, decreasing with `v`; overshoot about 7 %;
gain crossover 0.27, 0.22, 0.18 rad/s and rise time 5.4, 6.9, 8.3 s: slower as `v` grows.
"""),
("md", r"""
## Example 1 — Fig. 4: `v = 2`, `C2 = 0.05 + 0.05 s`, and a plain PD without canceller

Without the canceller (`v = 1`) this `C2` gives an unstable loop (see the stability section),
so for contrast we also scale the plain PD `k C2 G` so that its gain crossover equals that of
the canceller loop (same bandwidth, no canceller), as in `benchmarks/margins_table.py`.
"""),
("code", r"""
fig4 = run(1, 2, 0.05, 0.05)
show([fig4])

G1 = PLANTS[1]
C2 = fa.pid(0.05, kd=0.05)
k_plain = 1.0 / abs((C2 * G1)(np.array([1j * fig4["w_gc"]]))[0])
plain = fa.closed_loop(G1, k_plain * C2)
print(f"plain PD {k_plain:.4f} (0.05 + 0.05 s): stable = {plain.stability.stable}")
assert plain.stability.stable
rp = plain.step(fig4["t"])
print("method for the integer-order plain loop:", rp.method)
info_plain = fa.step_info(rp, final_value=1.0)
print(f"plain PD: undershoot {info_plain['Undershoot']:.2f} %, rise {info_plain['RiseTime']:.2f} s")

fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
for a in ax:
    a.plot(fig4["t"], fig4["y"], label="v = 2 with canceller (exact)")
    a.plot(rp.t, rp.outputs["y"], "--", label=f"no canceller, PD x {k_plain:.3f} (same crossover)")
    a.axhline(0, color="k", lw=0.5)
    a.grid(alpha=0.3)
ax[0].set(xlabel="t (s)", ylabel="y", title="Fig. 4: v = 2, C2 = 0.05 + 0.05 s")
ax[1].set(xlim=(0, 2), ylim=(-0.03, 0.1), xlabel="t (s)", title="first 2 s")
ax[0].legend(loc="lower right")
plt.tight_layout()
plt.show()
"""),
("code", r"""
assert fig4["stable"] and fig4["max_error"] < 1e-8
assert fig4["info"]["Undershoot"] < SENSIBLE
# the canceller reduces the initial undershoot of a PD loop of the same bandwidth and speed
assert abs(info_plain["RiseTime"] / fig4["info"]["RiseTime"] - 1) < 0.1
assert fig4["info"]["Undershoot"] < 0.7 * info_plain["Undershoot"]
"""),
("md", r"""
**Fig. 4.** *Paper:* with `v = 2` "the response is satisfactory and still does not exhibit a
sensible initial undershoot". *Measured:* undershoot 0.89 %, overshoot 27 %, settling (2 %)
25 s. The plain PD with the same gain crossover (no canceller, about as fast: rise 4.35 s)
dips by 1.5 %: the canceller removes about 40 % of the initial undershoot at equal speed.
"""),
("md", r"""
## Example 2 — Fig. 5: `v = 4, 5, 6` (all three zeros), `C2 = 5 + 2 s`
"""),
("code", r"""
fig5 = [run(2, v, 5.0, 2.0) for v in (4, 5, 6)]
dissimilar = run(2, (3, 2, 4), 5.0, 2.0)
show(fig5 + [dissimilar])

fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
for c in fig5 + [dissimilar]:
    style = ":" if c is dissimilar else "-"
    for a in ax:
        a.plot(c["t"], c["y"], style, label=f"v = {c['v']}")
ax[0].set(xlabel="t (s)", ylabel="y", title="Fig. 5: unit step response (exact)")
ax[1].set(xlim=(0, 1), ylim=(-0.1, 0.6), xlabel="t (s)", title="first second")
for a in ax:
    a.axhline(0, color="k", lw=0.5)
    a.grid(alpha=0.3)
    a.legend()
plt.tight_layout()
plt.show()
"""),
("code", r"""
settle = [c["info"]["SettlingTime"] for c in fig5]
rise = [c["info"]["RiseTime"] for c in fig5]
us5 = [c["info"]["Undershoot"] for c in fig5]
peaks = [c["peak_u"] for c in fig5]
print("settling (s):", np.round(settle, 3), " rise (s):", np.round(rise, 3))
print("undershoot (%):", np.round(us5, 2), " peak |u| (t >= 0.01 s):", np.round(peaks, 3))
for c in fig5 + [dissimilar]:
    assert c["stable"] and c["max_error"] < 1e-8
# "the closed-loop system becomes faster ... by decreasing the value of v"
assert settle[0] < settle[1] < settle[2] and rise[0] < rise[1] < rise[2]
# "... at the cost of increasing undershoots and using a more control effort"
assert us5[0] > us5[1] > us5[2] and peaks[0] > peaks[1] > peaks[2]
# "no considerable undershoot ... the small undershoots observed in Fig. 5": below 10 %
assert max(us5) < 10.0  # percent
# the dissimilar degrees (3, 2, 4) cancel less (smaller degrees): faster, more undershoot
di = dissimilar["info"]
assert di["SettlingTime"] < settle[0] and di["Undershoot"] > us5[0]
assert dissimilar["peak_u"] > peaks[0]
"""),
("md", r"""
**Fig. 5.** *Paper:* the loop "becomes faster (at the cost of increasing undershoots and
using a more control effort) by decreasing the value of `v`", with "small undershoots".
*Measured:* settling time (2 %) 2.8, 3.6, 4.5 s and rise time 0.35, 0.56, 0.83 s for
`v = 4, 5, 6`; undershoot 8.5 %, 4.7 %, 2.9 % and peak `|u|` (over `t >= 0.01 s`) 2.37, 1.30,
0.81, all increasing as `v` decreases. The dissimilar degrees `v = (3, 2, 4)` also give a
stable loop (dotted), faster still (settling 1.7 s) but with an 18 % undershoot and peak
`|u|` 5.8: the same trade-off, further along. The undershoots are "small" only relative to the three
non-minimum-phase zeros: 8.5 % at `v = 4` is not negligible.
"""),
("md", r"""
## Without the canceller (`v = 1`): stability first

A loop without the canceller is `C2 G`. Its step response is computed only if it is stable.
"""),
("code", r"""
no_canceller = [run(1, 1, 0.1, 0.5), run(1, 1, 0.05, 0.05), run(2, 1, 5.0, 2.0)]
show(no_canceller)
for c in no_canceller:
    # the same C2 without canceller does not stabilise the plant: poles in the right half-plane
    assert not c["stable"] and c["unstable_poles"].size >= 2
    assert np.all(c["unstable_poles"].real > 0)
    # python-control agrees (integer-order loop): an independent verdict
    L = fa.pid(c["kp"], kd=c["kd"]).to_control() * PLANTS[c["example"]].to_control()
    assert np.max(control.poles(control.feedback(L, 1)).real) > 0
"""),
("md", r"""
**Without canceller.** *Paper:* the zero "cannot be cancelled" by a pole of the controller,
and any PID alone leads to an initial undershoot. *Measured:* with the paper's `C2` and no
canceller all three loops are **unstable** (right-half-plane poles
1.64 ± 11.85j, 0.0058 ± 11.80j, and 46.9 ± 217j / 14.6 ± 24.1j; python-control agrees), so
they have no step response to show; the stable plain PD of Fig. 4 shows the undershoot.
"""),
("md", r"""
## Control effort `u(t)`

With the ideal PD and the canceller, `U(s) = C / (1 + C G) ~ s^(1/v)` at infinity, so
`u(t) ~ t^(-1/v)` is unbounded at `t = 0+`; the peak is taken over `t >= 0.01 s`
(`fa.peak_effort(..., t_min=0.01)`, the window of the paper's table), and the time axis is logarithmic.
"""),
("code", r"""
fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
for c in fig3 + [fig4]:
    sel = c["t"] >= 0.01
    ax[0].semilogx(c["t"][sel], c["u"][sel], label=f"v = {c['v']}, C2 = {c['C2']}")
for c in fig5:
    sel = c["t"] >= 0.01
    ax[1].semilogx(c["t"][sel], c["u"][sel], label=f"v = {c['v']}")
ax[0].set(title="Example 1: u(t)", xlabel="t (s)", ylabel="u")
ax[1].set(title="Example 2: u(t)", xlabel="t (s)")
for a in ax:
    a.grid(alpha=0.3, which="both")
    a.legend()
plt.tight_layout()
plt.show()
peak1 = [c["peak_u"] for c in fig3]
print("Example 1, v = 15, 20, 25: peak |u| over t >= 0.01 s:", np.round(peak1, 3))
print("Example 1, v = 2:", round(fig4["peak_u"], 3))
for c in fig3 + [fig4] + fig5:
    assert np.isfinite(c["peak_u"]) and c["peak_u"] > 0
    assert abs(c["u"][-1]) < 1e-2  # a type-1 plant: u returns to 0 after the step
"""),
("md", r"""
**Control effort.** *Paper:* "increasing `v` commonly increases the control effort"
(Example 1) and decreasing `v` costs "more control effort" (Example 2). *Measured:* in
Example 2 the peak `|u|` over `t >= 0.01 s` grows as `v` decreases (2.37 at `v = 4`, 0.81 at
`v = 6`), as claimed. In Example 1 the peak over `t >= 0.01 s` *decreases* with `v` (0.62,
0.46, 0.37 for `v = 15, 20, 25`) because it is set by the `t^(-1/v)` singularity of the ideal
PD at `t = 0+`: with this measure the Example 1 remark is not reproduced (we assert nothing
about it).
"""),
("md", r"""
## Margins

`fa.margins(C2 * P)` (gain and phase margins only: `modulus_margin=False` skips the
stability margin `sm`, which this table does not show) on the exact frequency response (python-control conventions: the
margins closest to instability), with the closed-loop verdict of `fa.stability`.
"""),
("code", r"""
all_cases = fig3 + [fig4] + fig5 + [dissimilar] + no_canceller
print(f"{'loop':>6} {'v':>9} {'C2':>12} {'GM (dB)':>9} {'PM (deg)':>9} {'w_gc':>8} {'stable':>7}")
for c in all_cases:
    print(f"{'Ex. ' + str(c['example']):>6} {str(c['v']):>9} {c['C2']:>12} {c['gm_db']:9.2f} "
          f"{c['pm_deg']:9.2f} {c['w_gc']:8.3f} {str(c['stable']):>7}")
for c in all_cases:
    # positive gain and phase margins exactly when the closed loop is stable here
    assert (c["gm_db"] > 0 and c["pm_deg"] > 0) == c["stable"], c["v"]
# the canceller loops of Example 1 keep a phase margin of about 70 degrees
assert all(60 < c["pm_deg"] < 80 for c in fig3)
"""),
("md", r"""
**Margins.** *Paper (via its ref. [18]):* the partial cancellation "can highly increase the
phase and gain margin". *Measured:* with the canceller, gain margins 6.8 / 9.4 / 11.4 dB and
phase margins of about 70° for Example 1 (`v = 15, 20, 25`), 7.0 dB / 43° for `v = 2`, and
12.7-19.5 dB / 57-58° for Example 2; without it every margin set contains a negative one
(the loops are unstable).
"""),
("md", r"""
## Agreement with the README table and an independent recomputation

1. The figures above use the same public functions and grids as
   `benchmarks/paper_table.py`, which produces the README table
   `docs/time-responses.md`; in a checkout of the repository (editable install) each
   printed figure of that table is checked against this notebook to the printed digits.
2. Independent recomputation: the loop with the canceller replaced by an integer-order fit
   (14 states, `fa.approximate`, 0.04-0.07° phase error), realised in state space and
   simulated by python-control (matrix exponential, no inverse Laplace, no code shared with
   the exact route except the plant). Its `step_info` must agree with the exact one.
"""),
("code", r"""
table_md = pathlib.Path(fa.__file__).resolve().parent.parent / "docs/time-responses.md"


def _num(text):
    m = re.search(r"[-+]?\d+(\.\d*)?(e[-+]?\d+)?", text)
    return float(m.group(0)) if m else float("nan")


def readme_rows(path):
    '''Rows of the README table: {(example, v, C2): {column name: cell text}}.'''
    rows, header = {}, None
    for line in path.read_text().splitlines():
        cells = [x.strip() for x in line.strip().strip("|").split("|")]
        if line.lstrip().startswith("|") and any("undershoot" in x.lower() for x in cells):
            header = [x.lower() for x in cells]
        elif header and line.lstrip().startswith("| Ex.") and len(cells) == len(header):
            example = int(_num(cells[0]))
            rows[(example, cells[1].replace(" ", ""), cells[2].replace(" ", ""))] = \
                dict(zip(header, cells))
    return rows


def close_to_printed(text, value):
    '''True when ``value`` rounds to the printed ``text`` (half a unit of the last digit).'''
    num = re.search(r"[-+]?\d+(\.(\d*))?(e([-+]?\d+))?", text)
    decimals = len(num.group(2) or "")
    exp = int(num.group(4) or 0)
    return abs(float(num.group(0)) - value) <= 0.5 * 10.0 ** (exp - decimals) * (1 + 1e-9)


checked = matched = 0
if table_md.is_file():
    rows = readme_rows(table_md)
    for c in all_cases:
        key = (c["example"], str(c["v"]).replace(" ", ""), c["C2"].replace(" ", ""))
        if key not in rows:
            continue
        row = rows[key]
        matched += 1
        assert row[next(k for k in row if k.startswith("stable"))].startswith(
            "yes" if c["stable"] else "no"), key
        if not c["stable"]:
            continue
        for col, val in [("undershoot", c["info"]["Undershoot"]),
                         ("overshoot", c["info"]["Overshoot"]),
                         ("settling", c["info"]["SettlingTime"]),
                         ("rise", c["info"]["RiseTime"]), ("peak", c["peak_u"])]:
            name = next(k for k in row if k.startswith(col))
            assert close_to_printed(row[name], val), (key, col, row[name], val)
        checked += 1
    print(f"{table_md.name}: {checked} rows agree with this notebook to the printed digits, "
          f"{matched - checked} unstable rows agree on the verdict")
    # every loop of this notebook is in the README table, stable or not
    assert matched == len(all_cases) and checked == sum(c["stable"] for c in all_cases)
elif (table_md.parent.parent.parent / "pyproject.toml").is_file():
    raise FileNotFoundError(f"{table_md}: the README table of the time responses is missing "
                            f"from this checkout (python benchmarks/paper_table.py makes it)")
else:
    print(f"{table_md} not found (installed outside a checkout): README comparison skipped")
"""),
("code", r"""
def approximated_step(c, order=14):
    '''y(t) of the loop with C1 replaced by an integer-order fit, simulated by python-control.'''
    G = PLANTS[c["example"]]
    band = (c["w_gc"] / 1e3, c["w_gc"] * 1e4)
    a = fa.approximate(c["C1"], "optimal", order=order, band=band)
    # C2 G is proper (G has relative degree >= 2); C1a is biproper
    PG = control.tf2ss(G.to_control() * control.tf([c["kd"], c["kp"]], [1.0]))
    T = control.feedback(control.series(a.ss(), PG), 1)
    y = control.forced_response(T, T=c["t"], U=np.ones_like(c["t"])).outputs
    return a, np.asarray(y).ravel()


canceller_cases = fig3 + [fig4] + fig5
print(f"{'v':>4} {'fit deg err':>11} {'max|dy|':>9} {'d under. %':>12} {'d over. %':>11} "
      f"{'settle ratio':>12} {'rise ratio':>10}   [settling bracket]")
for c in canceller_cases:
    with warnings.catch_warnings():
        warnings.simplefilter("error", fa.UnstableFitWarning)
        a, ya = approximated_step(c)
    ia = fa.step_info(c["t"], ya, final_value=1.0)
    ie = c["info"]
    d_us, d_os = abs(ia["Undershoot"] - ie["Undershoot"]), abs(ia["Overshoot"] - ie["Overshoot"])
    r_st = ia["SettlingTime"] / ie["SettlingTime"]
    r_rt = ia["RiseTime"] / ie["RiseTime"]
    e = float(np.max(np.abs(ya - c["y"])))
    # The settling time is not continuous in y: a response within e of the exact one settles
    # between the exact settling times for the bands 2 % + e and 2 % - e.
    t_lo = fa.step_info(c["t"], c["y"], final_value=1.0, settling=0.02 + e)["SettlingTime"]
    t_hi = fa.step_info(c["t"], c["y"], final_value=1.0, settling=0.02 - e)["SettlingTime"]
    print(f"{str(c['v']):>4} {a.error.max_deg:11.3f} {e:9.1e} "
          f"{d_us:12.1e} {d_os:11.1e} {r_st:12.4f} {r_rt:10.5f}   "
          f"[{t_lo:.2f}, {ia['SettlingTime']:.2f}, {t_hi:.2f}]")
    assert e < 2e-3
    assert d_us < 0.1 and d_os < 0.1  # percentage points
    assert t_lo - 0.01 <= ia["SettlingTime"] <= t_hi + 0.01 and abs(r_st - 1) < 0.05
    assert abs(r_rt - 1) < 0.005
"""),
("md", r"""
**Agreement.** The exact figures are those of the README table (when present, checked to the
printed digits). The python-control simulation of the loop with a 14-state fit of `C1`
reproduces every exact `y(t)` to a few 1e-4, the undershoot and overshoot to better than
1e-3 and the rise time to better than 0.5 %; its settling time lies between the exact settling
times for the bands 2 % ± max|dy| (the settling time jumps where the response touches the
band tangentially, e.g. 30.0 versus 30.4 s for `v = 20`).
"""),
("code", r"""
# Headline figure for the README (docs/img/nb01_paper_figures.png)
fig, ax = plt.subplots(1, 3, figsize=(14, 3.6))
for c in fig3:
    ax[0].plot(c["t"], c["y"], label=f"v = {c['v']}")
ax[1].plot(fig4["t"], fig4["y"], label="v = 2, with canceller")
ax[1].plot(rp.t, rp.outputs["y"], "--", label="plain PD, same crossover")
for c in fig5:
    ax[2].plot(c["t"], c["y"], label=f"v = {c['v']}")
for a, title in zip(ax, ["Fig. 3: Ex. 1, C2 = 0.1 + 0.5s", "Fig. 4: Ex. 1, C2 = 0.05 + 0.05s",
                         "Fig. 5: Ex. 2, C2 = 5 + 2s"]):
    a.set(title=title, xlabel="t (s)")
    a.axhline(0, color="k", lw=0.5)
    a.grid(alpha=0.3)
    a.legend(loc="lower right")
ax[0].set_ylabel("y (exact step response)")
plt.tight_layout()
FIGDIR.mkdir(parents=True, exist_ok=True)
fig.savefig(FIGDIR / "nb01_paper_figures.png", dpi=90)
plt.show()
"""),
]
