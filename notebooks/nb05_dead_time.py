"""Cells of notebooks/05_dead_time.ipynb (built by build_notebooks.py)."""

CELLS = [
("md", r"""
# 05 — An inverse-response process with dead time: the canceller, exactly

Process plants are modelled with a dead time. This notebook takes the inverse-response
process

    G(s) = (1 - s) exp(-0.5 s) / ((s + 1)(0.5 s + 1))     RHP zero z = 1, dead time 0.5 s,

and asks the paper's question of it: does partial cancellation of the zero
(`C1 = fa.partial_cancel(G, v)`, which turns `1 - s` into `1 - s^(1/v)`) plus a PI do better
than the PI alone? Every number below is exact: the delay `exp(-0.5 s)` is part of the
transfer function (`fa.delay`), not a Pade model, and every response comes with an error
estimate. The last part shows what a design based on a Pade model of the delay would have
done wrong.

The PI gains were tuned by `benchmarks/dead_time_example.py` (smallest exact ITAE over
`[0, 40]` s with a phase margin of at least 50 deg and a gain margin of at least 6 dB, for
each `v`); this notebook only evaluates them.
"""),
("code", r"""
import os
import pathlib
import warnings

import control
import matplotlib.pyplot as plt
import numpy as np
from scipy.integrate import solve_ivp

import fracapprox as fa

FIGDIR = pathlib.Path(os.environ.get("FRACAPPROX_FIGDIR", "."))
s = fa.s
TAU = 0.5
G0 = (1 - s) / ((s + 1) * (0.5 * s + 1))
G = fa.delay(TAU) * G0
print(G)
print("right-half-plane zeros of G:", fa.nmp_zeros(G), "(the delay has none)")
# (kp, ki) per canceller degree v (v = 1: the PI alone), from benchmarks/dead_time_example.py
GAINS = {1: (0.4244, 0.2971), 2: (0.8709, 0.3561), 3: (1.3161, 0.4537)}
t = np.linspace(0.0, 40.0, 1601)  # the window of the tuning's ITAE


def design(v):
    kp, ki = GAINS[v]
    C1 = fa.partial_cancel(G, v)[0] if v > 1 else fa.FracTF(1.0, 1.0)
    return fa.pid(kp, ki), C1


def evaluate(Gm, C, t=t):
    loop = fa.closed_loop(Gm, C)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # margins warn about the loop's own crossings
        m = fa.margins(Gm * C)
    r = loop.step(t)
    info = fa.step_info(r, final_value=1.0)  # python-control's keys: percent, seconds
    return dict(stable=loop.stability.stable, pm=m.pm_deg, gm_db=m.gm_db, dm=m.dm,
                w_gc=m.w_gc, info=info, r=r, err=float(max(r.error_y.max(),
                                                           r.error_u[t >= 0.1].max())))
"""),
("md", r"""
## 1. The PI alone against the canceller plus a PI

For each design: exact stability of the delayed loop (argument principle on the principal
sheet), the exact margins (the phase of `exp(-j w tau)` is `-w tau` exactly; `dm` is the delay
margin, the extra dead time the loop tolerates), and the exact step response (`y` and the
control effort `u`).
"""),
("code", r"""
res = {v: evaluate(G, design(v)[0] * design(v)[1]) for v in GAINS}


def itae(e):
    y = e["r"].outputs["y"]
    return float(np.trapezoid(t * np.abs(1.0 - y), t))


def table(rows):
    print("  v    kp     ki   PM deg  GM dB  DM s   w_gc  under %  over %  settle s  ITAE"
          "   max est")
    for v, (kp, ki), e in rows:
        i = e["info"]
        print(f"{v:3d} {kp:6.3f} {ki:6.3f} {e['pm']:7.1f} {e['gm_db']:6.2f} {e['dm']:5.2f} "
              f"{e['w_gc']:6.3f} {i['Undershoot']:7.1f} {i['Overshoot']:7.1f} "
              f"{i['SettlingTime']:9.1f} {itae(e):5.2f}  {e['err']:.1e}")


print("Each v with its own tuned PI:")
table([(v, GAINS[v], e) for v, e in res.items()])
for v, e in res.items():
    assert e["stable"] and e["pm"] >= 49.9 and e["gm_db"] >= 5.99 and e["err"] < 1e-9
    # nothing moves before the dead time has passed: exactly zero, not a Pade model's dip
    assert np.all(e["r"].outputs["y"][t < TAU] == 0.0)
assert res[2]["info"]["Undershoot"] < res[1]["info"]["Undershoot"]
# ... but retuned for ITAE the canceller loops gain little undershoot and lose ITAE (slow tail)
assert res[3]["info"]["Undershoot"] > 0.75 * res[1]["info"]["Undershoot"]
assert min(itae(res[2]), itae(res[3])) > 2 * itae(res[1])

print("\nThe PI tuned for v = 1, with the canceller added:")
same = {v: evaluate(G, design(1)[0] * design(v)[1]) for v in GAINS}
table([(v, GAINS[1], e) for v, e in same.items()])
u_same = [same[v]["info"]["Undershoot"] for v in sorted(same)]
w_same = [same[v]["w_gc"] for v in sorted(same)]
assert all(np.diff(u_same) < 0) and all(np.diff(w_same) < 0)
assert same[2]["info"]["Undershoot"] < 0.5 * same[1]["info"]["Undershoot"]
assert same[3]["dm"] > same[2]["dm"] > same[1]["dm"]
"""),
("md", r"""
An independent check of the PI alone, whose loop is rational apart from the delay: the
delay-differential equation of the loop integrated by the method of steps (scipy's
`solve_ivp`, `rtol = 1e-11`; on each interval `[k tau, (k + 1) tau]` the fed-back output is
the previous interval's dense solution).
"""),
("code", r"""
def method_of_steps(G0, C, tau, t_end):
    L0 = control.ss((G0 * C).to_control())  # the delay-free loop transfer, rational
    A, B, Cm, D = (np.asarray(x) for x in (L0.A, L0.B, L0.C, L0.D))
    assert np.all(D == 0)
    pieces, x0 = [], np.zeros(A.shape[0])
    for k in range(int(np.ceil(t_end / tau))):
        prev = pieces[-1] if pieces else None

        def rhs(tt, x, prev=prev):
            y_delayed = 0.0 if prev is None else float((Cm @ prev.sol(tt - tau))[0])
            return A @ x + B[:, 0] * (1.0 - y_delayed)

        sol = solve_ivp(rhs, (k * tau, (k + 1) * tau), x0, dense_output=True, rtol=1e-11,
                        atol=1e-13, method="DOP853")
        pieces.append(sol)
        x0 = sol.y[:, -1]
    # y(t) = C x(t - tau) (the delay sits at the plant input), 0 before tau
    def y(tt):
        out = np.zeros_like(tt)
        for i, ti in enumerate(tt):
            if ti >= tau:
                k = min(int((ti - tau) // tau), len(pieces) - 1)
                out[i] = float((Cm @ pieces[k].sol(ti - tau))[0])
        return out
    return y


C2_1, _ = design(1)
y_mos = method_of_steps(G0, C2_1, TAU, t[-1])(t)
dev = np.max(np.abs(y_mos - res[1]["r"].outputs["y"]))
print(f"PI alone: max |y_exact - y_method_of_steps| = {dev:.1e}")
assert dev < 1e-8
"""),
("md", r"""
## 2. What a Pade-based design would have done wrong

The usual work-around for a dead time is a Pade model. For the canceller it is worse than
an approximation error: the Pade model has right-half-plane zeros that are not the plant's.
"""),
("code", r"""
num, den = control.pade(TAU, 1)
Gp1 = G0 * fa.frac(control.tf(num, den))
print("RHP zeros of G with pade(tau, 1):", fa.nmp_zeros(Gp1), " (2 / tau = 4 is the Pade zero)")
for n in (2, 3):
    num, den = control.pade(TAU, n)
    print(f"zeros of pade(tau, {n}):", np.round(np.roots(num), 4))
    Gpn = G0 * fa.frac(control.tf(num, den))
    try:
        fa.partial_cancel(Gpn, 2)
    except fa.UnsupportedZeroError as exc:
        print("   partial_cancel refuses:", str(exc).split(";")[0])
assert np.allclose(sorted(fa.nmp_zeros(Gp1)), [1.0, 2 / TAU], rtol=1e-12, atol=0)
assert np.allclose(fa.nmp_zeros(G), [1.0], rtol=1e-12, atol=0)
"""),
("md", r"""
With `pade(tau, 1)` the canceller built from the model cancels both zeros, `z = 1` and the
Pade zero `4`. Its predictions (on the model) against what the same controller does on the
real plant (exact):
"""),
("code", r"""
v = 2
C2, C1_true = design(v)
C1_pade = fa.partial_cancel(Gp1, v)[0]
cases = {
    "PI alone, predicted on pade(tau, 1)": (Gp1, C2_1),
    "PI alone, actual": (G, C2_1),
    "v = 2 from the Pade model, predicted": (Gp1, C2 * C1_pade),
    "v = 2 from the Pade model, actual": (G, C2 * C1_pade),
    "v = 2 from the plant itself, actual": (G, C2 * C1_true),
}
pade = {name: evaluate(Gm, C) for name, (Gm, C) in cases.items()}
print(f"{'':40s} PM deg  GM dB  DM s  under %  over %  settle s")
for name, e in pade.items():
    i = e["info"]
    print(f"{name:40s} {e['pm']:6.1f} {e['gm_db']:6.2f} {e['dm']:5.2f} {i['Undershoot']:7.1f} "
          f"{i['Overshoot']:7.1f} {i['SettlingTime']:8.1f}")
yp = pade["PI alone, predicted on pade(tau, 1)"]["r"].outputs["y"]
print(f"before t = tau (where the plant's y is exactly 0) the Pade model's output moves: "
      f"max {yp[t < TAU].max():.3f}, min {yp[t < TAU].min():.3f}")
assert yp[t < TAU].min() < -1e-3
# the canceller of the Pade zero slows the loop: lower crossover than the plant's own canceller
assert (pade["v = 2 from the Pade model, actual"]["w_gc"]
        < pade["v = 2 from the plant itself, actual"]["w_gc"])
assert (pade["v = 2 from the Pade model, actual"]["info"]["SettlingTime"]
        > pade["v = 2 from the plant itself, actual"]["info"]["SettlingTime"])
"""),
("md", r"""
And the simulation a Pade-based workflow would trust: python-control's step response of the
loop with `pade(tau, n)`, against the exact one (the PI alone, a rational loop). A Pade model
rings where the delayed input steps (a Gibbs-like error that falls only like `1/n`); later it
is accurate.
"""),
("code", r"""
print(" n   max |y - y_exact|   same for t > 4 tau")
for n in (1, 3, 10):
    num, den = control.pade(TAU, n)
    Lp = (G0 * C2_1).to_control() * control.tf(num, den)
    y_pc = control.step_response(control.feedback(Lp, 1), t).outputs
    d = np.abs(y_pc - res[1]["r"].outputs["y"])
    print(f"{n:2d}   {d.max():17.1e}   {d[t > 4 * TAU].max():17.1e}")
print(f"exact computation's error estimate: {res[1]['r'].error_y.max():.0e}")
assert d.max() > 100 * res[1]["r"].error_y.max()
"""),
("code", r"""
fig, ax = plt.subplots(1, 3, figsize=(14, 4))
for v in GAINS:
    lab = "PI alone" if v == 1 else f"PI + canceller, v = {v}"
    ax[0].plot(t, res[v]["r"].outputs["y"], label=lab + (" (tuned)" if v > 1 else ""))
    ax[1].plot(t, same[v]["r"].outputs["y"], label=lab + (" (same PI)" if v > 1 else ""))
ax[0].set_ylabel("y (exact), each v with its tuned PI")
ax[1].set_ylabel("y (exact), the PI of v = 1 for all")
for name in ("PI alone, predicted on pade(tau, 1)", "PI alone, actual"):
    ax[2].plot(t[t <= 4], pade[name]["r"].outputs["y"][t <= 4], label=name)
ax[2].axvline(TAU, color="k", lw=0.8)
ax[2].set_ylabel("y, first 4 s")
for a in ax:
    a.set_xlabel("t (s)")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
fig.tight_layout()
fig.savefig(FIGDIR / "nb05_dead_time.png", dpi=110)
"""),
("md", r"""
## Verdict

* **With the PI kept, the canceller does what the paper says**: adding `C1` with `v = 2` to
  the PI tuned for the plant halves the initial undershoot (17 % to 8 %), `v = 3` takes it
  to 5 %, and the gain and delay margins grow. The price is speed: the crossover falls, and
  the fractional loop approaches its final value slowly (settling 10 s to 21-29 s).
* **Retuned for the same objective, it buys little here.** Tuned for the smallest ITAE at a
  phase margin of 50 deg and a gain margin of 6 dB, the canceller loops spend the margin
  on gain: the undershoot falls only from 17 % to 15 %, and the ITAE is two to three times
  as large (the slow tail). On a dead-time process the canceller is worth it when
  undershoot matters more than settling; choose `v` and the PI together (`fa.design`
  takes a delayed plant and a `delay_margin` constraint).
* **A Pade model gets the zero wrong before it gets any number wrong.** `pade(tau, 1)` adds
  a zero at `2 / tau` that a canceller built from the model cancels too: on the real plant
  that design is slower (settling 23 s against 17 s with the plant's own canceller, same PI)
  for a zero the plant does not have. Higher orders add complex zero pairs that partial
  cancellation cannot treat. The model's margins are close at this bandwidth (within 0.1 deg
  and 0.03 dB), but its output moves during the dead time (up 5 %, then down 6 %, where
  the plant's output is exactly 0), and python-control's simulation with `pade(tau, 10)`
  rings after the delayed step, far above the exact computation's error estimate.
"""),
]
