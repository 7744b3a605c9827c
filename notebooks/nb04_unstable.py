"""Cells of notebooks/04_unstable_poles.ipynb (built by build_notebooks.py)."""

CELLS = [
("md", r"""
# 04 — An unstable plant with a right-half-plane zero: does partial pole cancellation help?

The paper says its pre-compensator "can also be used for partial cancellation of unstable
poles of G(s) [18]", which is claimed to increase phase and gain margins. This notebook
tests that claim on an inverted-pendulum-like plant (`fa.plants.unstable_nmp()`):

    G(s) = (1 - s/6) / ((1 - s)(1 + s/2))    unstable pole p = 1, RHP zero z = 6.

Partial pole cancellation puts `Q_{1,v}(s) = sum_{k=1..v} s^((k-1)/v)` (`fa.pole_canceller`)
in series with the controller, so that `P = Q G = (1 - s/6) / ((1 - s^(1/v))(1 + s/2))`
(`fa.partial_cancel(G, 1, v_poles=v)`). The loop is judged exactly: internal stability by
all four transfers (`ClosedLoop.internally_stable`), peak sensitivity `Ms = max |S(jw)|` and
margins from the exact frequency response, exact step and load-disturbance responses
(`ClosedLoop.response`), and finally the loop with an integer-order fit of `Q` in
python-control against the exact one.

The controller gains below were tuned by `benchmarks/unstable_poles_table.py` (largest
integral gain `|ki|`, i.e. best load-disturbance rejection, subject to `Ms <= 2`); this
notebook only evaluates them.
"""),
("code", r"""
import os
import pathlib
import warnings

import matplotlib.pyplot as plt
import numpy as np

import fracapprox as fa

FIGDIR = pathlib.Path(os.environ.get("FRACAPPROX_FIGDIR", "."))
G = fa.plants.unstable_nmp()
p, z = fa.rhp_poles(G)[0], fa.nmp_zeros(G)[0]
print(G)
print("unstable pole:", p, " RHP zero:", z)
# any internally stable loop has S(p) = 0 and T(z) = 0, hence (maximum modulus principle)
# Ms >= |z + p| / |z - p|: a limit the canceller cannot move, since P still has its pole at p
print("lower bound on Ms for ANY stabilising controller:", (z + p) / (z - p))
W = np.geomspace(1e-3, 1e4, 3000)


def metrics(C):
    loop = fa.closed_loop(G, C)
    Lw = (G * C)(1j * W)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = fa.margins(G * C)
    return dict(stable=loop.internally_stable, Ms=float(np.max(np.abs(1 / (1 + Lw)))),
                Mt=float(np.max(np.abs(Lw / (1 + Lw)))), gm_db=m.gm_db, pm_deg=m.pm_deg,
                w_gc=m.w_gc)
"""),
("md", r"""
## 1. Margins and peak sensitivity against v

First with one controller kept fixed: the PI `C2 = -0.347 - 0.152/s` tuned for `v = 6`, in
series with `Q_{1,v}` for `v = 1..12`. Then with a controller retuned for every `v` (gains
from the benchmark), for a PI and for a PID with derivative filter `kd s/(0.02 s + 1)`.
"""),
("code", r"""
PI6 = fa.pid(-0.347, -0.152)
fixed = {v: metrics(PI6 * fa.pole_canceller(1.0, v)) for v in range(1, 13)}
print(" v  stable     Ms   GM dB  PM deg")
for v, m in fixed.items():  # Ms and margins mean nothing for an unstable loop
    row = f"{m['Ms']:7.3g} {m['gm_db']:7.2f} {m['pm_deg']:7.1f}" if m["stable"] else "      -"
    print(f"{v:2d}  {str(m['stable']):6s} {row}")
assert not fixed[1]["stable"]  # the PI alone does not stabilise G
assert fixed[6]["stable"] and fixed[6]["Ms"] < 2.01

# retuned for each v (benchmarks/unstable_poles_table.py): (kp, ki, kd)
TUNED = {
    ("PI", 4): (-0.5138, -0.1560, 0.0), ("PI", 6): (-0.3468, -0.1523, 0.0),
    ("PI", 10): (-0.2158, -0.1166, 0.0),
    ("PID", 1): (-3.1735, -2.3345, -1.3240), ("PID", 2): (-1.5175, -0.9466, -0.2366),
    ("PID", 3): (-1.0035, -0.6677, -0.0989), ("PID", 6): (-0.4780, -0.3808, -0.0302),
    ("PID", 10): (-0.2900, -0.2430, -0.0144),
}
MIN_MS = {("PI", 1): 6.20, ("PI", 2): 2.27, ("PI", 3): 2.03, ("PI", 4): 1.94, ("PI", 6): 1.86,
          ("PI", 10): 1.81, ("PID", 1): 1.47, ("PID", 2): 1.56, ("PID", 3): 1.59,
          ("PID", 4): 1.59, ("PID", 6): 1.59, ("PID", 10): 1.59}


def controller(kp, ki, kd, v):
    C2 = fa.pid(kp, ki) if kd == 0 else fa.pid(kp, ki, kd, tau=0.02)
    return C2 * fa.pole_canceller(1.0, v)


tuned = {key: metrics(controller(*g, key[1])) for key, g in TUNED.items()}
print("\nC2    v   Ms    Mt   GM dB  PM deg  w_gc   ki")
for (kind, v), m in tuned.items():
    print(f"{kind:4s} {v:2d} {m['Ms']:5.3f} {m['Mt']:5.2f} {m['gm_db']:7.2f} {m['pm_deg']:6.1f} "
          f"{m['w_gc']:5.2f} {TUNED[(kind, v)][1]:6.3f}")
    assert m["stable"] and m["Ms"] < 2.005
"""),
("md", r"""
## 2. Exact step and load-disturbance responses

Design A: the PID without cancellation (`v = 1`). Design B: the PI with `Q_{1,6}`. Each
response is the exact forced response of its transfer (`y = T r + PS d`, `u = CS r - T d`)
with its error estimate.
"""),
("code", r"""
t = np.linspace(0.0, 30.0, 1501)
designs = {"A: PID, no cancellation": controller(*TUNED[("PID", 1)], 1),
           "B: PI x Q_{1,6}": controller(*TUNED[("PI", 6)], 6)}
resp = {}
for name, C in designs.items():
    loop = fa.closed_loop(G, C)
    step = loop.response(t, r=1.0)
    dist = loop.response(t, d=1.0)
    info = fa.step_info(step, final_value=1.0)  # python-control's keys: Overshoot in %
    y_d = dist.outputs["y"]  # the plant output of the disturbance response
    iae = float(np.trapezoid(np.abs(y_d), t))
    resp[name] = dict(step=step, dist=dist, info=info, iae=iae, loop=loop)
    print(f"{name}: overshoot {info['Overshoot']:.0f} %, undershoot {info['Undershoot']:.0f} %, "
          f"settling {info['SettlingTime']:.1f} s; disturbance peak {np.max(np.abs(y_d)):.2f},"
          f" IAE {iae:.2f}; max error estimate {max(step.error_y.max(), dist.error_y.max()):.1e}")
A, B = resp.values()
assert A["iae"] < B["iae"] / 3 and A["info"]["SettlingTime"] < B["info"]["SettlingTime"] / 2
assert max(r["step"].error_y.max() for r in resp.values()) < 1e-8
"""),
("code", r"""
fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
vs = list(fixed)
ax[0, 0].plot(vs, [fixed[v]["Ms"] if fixed[v]["stable"] else np.nan for v in vs], "o-",
              label="PI tuned for v = 6, v varied")
for kind, mk in (("PI", "s"), ("PID", "^")):
    kv = sorted(v for (k, v) in MIN_MS if k == kind)
    ax[0, 0].plot(kv, [MIN_MS[(kind, v)] for v in kv], mk + "--",
                  label=f"smallest Ms found, {kind}")
ax[0, 0].axhline((z + p) / (z - p), color="k", lw=0.8, label="(z+p)/(z-p): any controller")
ax[0, 0].set_ylim(1, 7)
ax[0, 0].set_xlabel("v")
ax[0, 0].set_ylabel("Ms")
ax[0, 0].legend(fontsize=8)
for name, r in resp.items():
    C = designs[name]
    S = 1 / (1 + (G * C)(1j * W))
    ax[0, 1].loglog(W, np.abs(S), label=name)
    ax[1, 0].plot(t, r["step"].outputs["y"], label=name)
    ax[1, 1].plot(t, r["dist"].outputs["y"], label=name)
ax[0, 1].set_xlim(1e-2, 1e3)
ax[0, 1].set_xlabel("w (rad/s)")
ax[0, 1].set_ylabel("|S(jw)|")
ax[1, 0].set_ylabel("y, unit step in r (exact)")
ax[1, 1].set_ylabel("y, unit step in d at the plant input (exact)")
for a in ax.flat:
    a.grid(True, alpha=0.3)
ax[1, 0].set_xlabel("t (s)")
ax[1, 1].set_xlabel("t (s)")
ax[0, 1].legend(fontsize=8)
fig.tight_layout()
fig.savefig(FIGDIR / "nb04_unstable.png", dpi=110)
"""),
("md", r"""
## 3. The fractional loop in python-control

`Q_{1,6}` is improper (it grows like `s^(5/6)`). It is realised as a proper integer-order
fit on a band (`fa.approximate`, band `[1e-2, 1e2]` rad/s, 11 states), which follows
`|Q|` inside the band and flattens above it; a PI needs no derivative filter, so the
controller `C2 Q_a` is realised exactly (`fa.realize_controller`). The loop simulated by
python-control is compared with the exact fractional loop (`fa.compare`).
"""),
("code", r"""
Q6 = fa.pole_canceller(1.0, 6)
C2 = fa.pid(*TUNED[("PI", 6)][:2])
fit = fa.approximate(Q6, order=11, band=(1e-2, 1e2))
cmp_ = fa.compare(G, C2, Q6, fit, np.linspace(0.0, 40.0, 2001))
late = cmp_.t >= 1.0
print(f"fit error {fit.error.max_db:.2g} dB / {fit.error.max_deg:.2g} deg; "
      f"max |y_a - y| = {cmp_.max_abs_error['y']:.2e}, "
      f"max |u_a - u| (t >= 1 s) = {np.max(np.abs(cmp_.u_approx - cmp_.u_exact)[late]):.2e}")
real = fa.realize_controller(C2, fit)
print(real.note, "| states:", real.sys.nstates)
assert cmp_.stable["approx"] and cmp_.max_abs_error["y"] < 1e-3 and real.exact
"""),
("md", r"""
## Verdict

* **Partial pole cancellation works as a stabiliser**: the PI alone cannot stabilise this
  plant with `Ms` below 6.2, while the PI in series with `Q_{1,v}` (v >= 4) reaches
  `Ms <= 2` with about 30 deg of phase margin. `Q_{1,v}` behaves like a fractional lead
  (phase up to `(v-1)/v * 90` deg above `p`), which is what a PI lacks here. The loop is
  internally stable by all four transfers; nothing is cancelled exactly.
* **It does not beat a PID on this plant.** At the same `Ms <= 2`, the PID without
  cancellation allows an integral gain 15 times larger than the best PI x Q (2.33 against
  0.152), settles about 3.4 times faster (the fractional loop has a slow tail) and has a
  5 times smaller disturbance IAE. Adding `Q_{1,v}` to the PID lowered the achievable `|ki|`
  and raised the smallest `Ms` found for every v tried (2..10); only the step settled faster
  for v = 2, with a larger undershoot, and `Q` raises the gain from noise to control (`|CS|`
  grows like `w^((v-1)/v)` up to the fit's band edge). Full table: `docs/unstable-poles.md`.
* **The fundamental limit is untouched**: `P = Q G` keeps its unstable pole at `p` (the
  factor `1 - s^(1/v)` vanishes at `s = 1`), so `Ms >= (z+p)/(z-p) = 1.4` holds for every
  `v` and every controller. The gain and phase margins of reference [18] move with `v`
  (table above), but here they are not larger than a retuned PID's.

The tuning is a seeded local search (`benchmarks/unstable_poles_table.py`), so the figures
are what was found, not proven optima.
"""),
]
