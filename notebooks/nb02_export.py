"""Cells of notebooks/02_export_canceller.ipynb (built by build_notebooks.py)."""

CELLS = [
("md", r"""
# 02 — From the exact canceller to a controller you can run

The workflow end to end on the paper's Example 1 (`v = 20`, `C2 = 0.1 + 0.5 s`):

1. build the exact canceller `C1 = 1 / Q_{z, 20}(s)` (paper eq. 8);
2. fit it by an integer-order model, choosing the order from a closed-loop tolerance, and
   show its Bode plot against the exact one with the error;
3. export it to a python-control state space, discretise it, write it as `.json`, `.mat` and
   a C header of second-order sections, and load it back;
4. close the loop in python-control and compare the approximated and exact step responses.

Files are written to the current directory (the test suite runs this notebook in a
temporary one). Only the public API `import fracapprox as fa` is used.
"""),
("code", r"""
import os
import pathlib
import shutil
import subprocess
import warnings

import control
import matplotlib.pyplot as plt
import numpy as np
import scipy.io
import scipy.signal

import fracapprox as fa

FIGDIR = pathlib.Path(os.environ.get("FRACAPPROX_FIGDIR", "."))
OUT = pathlib.Path("canceller-export")
OUT.mkdir(exist_ok=True)

G = fa.plants.example1()
v = 20
C1, P = fa.partial_cancel(G, v)
C2 = fa.pid(0.1, kd=0.5)
print("non-minimum-phase zero:", fa.nmp_zeros(G))
print("canceller exponents:", C1.den.exponents[:3], "...", C1.den.exponents[-1])
print("commensurate order of the loop:", (C2 * P).commensurate_order)
loop = fa.closed_loop(G, C2 * C1)
print("exact loop stable:", loop.stability.stable, " Matignon margin:", loop.stability.margin)
assert loop.stability.stable
"""),
("md", r"""
## 1. Fit `C1`: order from a closed-loop tolerance

`fa.choose_order(..., objective="simulation")` fits `C1` on a band chosen from the loop
(crossover and time grid) with increasing orders and returns the smallest one whose
python-control loop is within `tol` of the exact fractional step response on the grid.
(The default, `objective="bound"`, uses loop-weighted fits and a certified error bound
instead: `docs/loop-weighted-fits.md`.)
"""),
("code", r"""
t = np.linspace(0.0, 40.0, 2001)
choice = fa.choose_order(G, C2, C1, t, tol=1e-3, objective="simulation")
print(f"{'order':>5} {'max|dy|':>9} {'max|du|':>9} {'dB':>8} {'deg':>8}")
for row in choice.table:
    print(f"{row['order']:5d} {row['err_y']:9.2e} {row['err_u']:9.2e} {row['max_db']:8.4f} "
          f"{row['max_deg']:8.4f}")
a = choice.approximation
print("chosen:", a)
assert choice.met and a.is_stable
assert choice.table[-1]["err_y"] <= 1e-3
assert all(row["err_y"] > 1e-3 for row in choice.table[:-1])  # the smallest such order
"""),
("code", r"""
wb, wh = a.band
w = np.logspace(np.log10(wb) - 2, np.log10(wh) + 2, 1500)
exact = C1.frequency_response(w)
fit = a.frequency_response(w)
q = fit.response / exact.response
err_db = 20 * np.log10(np.abs(q))
err_deg = np.degrees(np.angle(q))

# independent check of the reported error: recompute it on the band from the exact C1(jw)
inband = (w >= wb) & (w <= wh)
print(f"reported: {a.error.max_db:.4f} dB / {a.error.max_deg:.4f} deg; recomputed on 1500 points:"
      f" {np.abs(err_db[inband]).max():.4f} dB / {np.abs(err_deg[inband]).max():.4f} deg")
assert np.isclose(np.abs(err_deg[inband]).max(), a.error.max_deg, rtol=0.05, atol=1e-4)
assert np.isclose(np.abs(err_db[inband]).max(), a.error.max_db, rtol=0.05, atol=1e-5)

fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
ax[0].semilogx(w, exact.magnitude_db, "k--", label="exact C1")
ax[0].semilogx(w, fit.magnitude_db, label=f"{a.method}, order {a.order}")
ax[0].set_ylabel("magnitude (dB)")
ax[0].legend()
ax[1].semilogx(w, exact.phase, "k--")
ax[1].semilogx(w, fit.phase)
ax[1].set_ylabel("phase (deg)")
ax[2].loglog(w, np.abs(err_db), label="|error| (dB)")
ax[2].loglog(w, np.abs(err_deg), label="|error| (deg)")
ax[2].set_ylabel("error")
ax[2].set_xlabel("omega (rad/s)")
ax[2].legend()
for x in ax:
    x.axvspan(wb, wh, color="C2", alpha=0.08)
    x.grid(alpha=0.3, which="both")
fig.suptitle(f"C1 = 1/Q(s/8.2057, v = 20): fit band shaded, max {a.error.max_db:.3g} dB / "
             f"{a.error.max_deg:.3g} deg in band")
plt.tight_layout()
FIGDIR.mkdir(parents=True, exist_ok=True)
fig.savefig(FIGDIR / "nb02_bode_error.png", dpi=90)
plt.show()
"""),
("md", r"""
**Bode plot.** Exact `C1(jω)` (dashed) and its fit; the error is small inside the shaded fit
band and grows outside it, where the model is not meant to be used.

## 2. State space, discretisation, second-order sections
"""),
("code", r"""
sys = a.ss()  # balanced realisation (python-control StateSpace)
print(sys.nstates, "states; eigenvalues = fit poles:",
      np.allclose(np.sort_complex(np.linalg.eigvals(sys.A)), np.sort_complex(a.poles),
                  rtol=1e-8))
wi = w[inband]
H_ss = np.asarray(sys(1j * wi)).ravel()
rel = np.max(np.abs(H_ss / C1(1j * wi) - 1))
print(f"state space versus exact C1 on the band: max relative error {rel:.2e} "
      f"(fit: {a.error.max_rel:.2e})")
assert rel <= a.error.max_rel * 1.05 + 1e-9

dt = 1e-3  # Nyquist frequency pi/dt = 3142 rad/s, above the band edge wh
w_gc = fa.margins(C2 * P).w_gc
sys_d = fa.discretize(a, dt, method="tustin", prewarp=w_gc)
print("discrete model: dt =", sys_d.dt, ", prewarped at the gain crossover", round(w_gc, 4))
wd = wi[wi < 0.1 * np.pi / dt]
Hd = np.asarray(sys_d(np.exp(1j * wd * dt))).ravel()
rel_d = np.abs(Hd / C1(1j * wd) - 1)
print(f"discrete versus exact C1 below a tenth of Nyquist: max relative error {rel_d.max():.2e}")
assert rel_d.max() < 0.02

sos = fa.to_sos(sys_d)
print("second-order sections:", sos.shape)
x = np.ones(3000)
y_sos = scipy.signal.sosfilt(sos, x)
y_ss = np.asarray(control.forced_response(sys_d, U=x).outputs).ravel()
print(f"sosfilt versus state-space simulation of the discrete model: {np.abs(y_sos - y_ss).max():.1e}")
assert np.allclose(y_sos, y_ss, rtol=0, atol=1e-10)
"""),
("md", r"""
## 3. Files: `.json`, `.mat`, C header — and back
"""),
("code", r"""
paths = [fa.save(a, OUT / "canceller.json"), fa.save(a, OUT / "canceller.mat"),
         fa.save(sys_d, OUT / "canceller_discrete.json"),
         fa.export_c(sys_d, OUT / "canceller.h", name="canceller")]
for p in paths:
    print(f"{str(p):40s} {p.stat().st_size:7d} bytes")

a_json = fa.load(OUT / "canceller.json")
a_mat = fa.load(OUT / "canceller.mat")
sys_d_back = fa.load(OUT / "canceller_discrete.json")
assert np.array_equal(a_json.poles, a.poles) and np.array_equal(a_json.residues, a.residues)
assert a_json.direct == a.direct and a_json.band == a.band  # JSON round trip is exact
assert np.allclose(a_mat(1j * wi), a(1j * wi), rtol=1e-14, atol=0)
assert np.allclose(np.asarray(sys_d_back(np.exp(1j * wd * dt))).ravel(), Hd, rtol=1e-12, atol=0)

m = scipy.io.loadmat(OUT / "canceller.mat")  # what MATLAB would see
print("MAT variables:", sorted(k for k in m if not k.startswith("__")))
Hm = np.asarray(control.ss(m["A"], m["B"], m["C"], m["D"])(1j * wi)).ravel()
assert np.allclose(Hm, H_ss, rtol=1e-10, atol=0)
print("round trips: json exact, mat to 1e-14, MATLAB matrices reproduce the response")
"""),
("code", r"""
# The C header: compile a small driver and run the cascade on a unit step (if cc exists)
cc = shutil.which("cc") or shutil.which("gcc")
if cc is None:
    print("no C compiler found: header not compiled")
else:
    driver = OUT / "driver.c"
    driver.write_text('''#include <stdio.h>
#include "canceller.h"
int main(void) {
    canceller_state st;
    canceller_reset(&st);
    for (int k = 0; k < 3000; ++k) printf("%.17g\\n", canceller_step(&st, 1.0));
    return 0;
}
''')
    exe = OUT / "driver"
    subprocess.run([cc, "-std=c99", "-O2", "-o", str(exe), str(driver)], check=True)
    y_c = np.array(subprocess.run([str(exe)], check=True, capture_output=True,
                                  text=True).stdout.split(), dtype=float)
    print(f"C cascade versus scipy.signal.sosfilt: max difference {np.abs(y_c - y_sos).max():.1e}")
    assert np.allclose(y_c, y_sos, rtol=0, atol=1e-12)
"""),
("md", r"""
## 4. Close the loop in python-control and compare with the exact loop

`fa.compare` builds the python-control loop `C2 * C1a * G` (the ideal PD folded exactly into
the realisation of `C1a G`) and the exact fractional loop, on equally spaced times. The
loaded approximant must give the same loop.
"""),
("code", r"""
t = np.linspace(0.0, 40.0, 4001)
exact_step = loop.step(t)
cmp = fa.compare(G, C2, C1, a, t, exact=exact_step)
cmp_loaded = fa.compare(G, C2, C1, a_json, t, exact=exact_step)
print("max |y_a - y| =", f"{cmp.max_abs_error['y']:.2e}",
      " max |u_a - u| (t >= 0.01 s) =", f"{cmp.max_abs_error['u']:.2e}",
      " impulse in u_a:", f"{cmp.u_impulse:.2e}")
for k in ("Undershoot", "Overshoot", "SettlingTime", "peak_u"):  # python-control's keys (%)
    print(f"  {k:14s} exact {cmp.step_info['exact'][k]:.5g}   approximated "
          f"{cmp.step_info['approx'][k]:.5g}")
assert cmp.stable["approx"] and cmp.max_abs_error["y"] < 1e-3 and cmp.max_abs_error["u"] < 1e-2
assert np.array_equal(cmp_loaded.y_approx, cmp.y_approx)
cmp.plot()
plt.show()
"""),
("code", r"""
# A proper controller block for a simulator / board: realize_controller(C2, C1a).
# C1a is biproper, so C2 C1a has a tiny improper remainder: it is filtered with a stated tau.
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    K = fa.realize_controller(C2, a)
print(K.note)
print("warnings:", [type(c.message).__name__ for c in caught])
assert K.exact or K.tau is not None
Gc = G.to_control()
T_k = control.feedback(control.series(K.sys, control.tf2ss(Gc)), 1)
y_k = np.asarray(control.forced_response(T_k, T=t, U=np.ones_like(t)).outputs).ravel()
print(f"loop with the realised controller block versus exact: max |dy| = "
      f"{np.abs(y_k - exact_step.outputs['y']).max():.2e}")
assert np.abs(y_k - exact_step.outputs["y"]).max() < 1e-3
"""),
("code", r"""
# The README section (docs/notebooks.md) quotes this run: check it in a checkout
readme_md = pathlib.Path(fa.__file__).resolve().parent.parent / "docs/notebooks.md"
if readme_md.is_file():
    text = readme_md.read_text()
    for quoted in (f"{a.order} states for 1e-3", f"its {a.order}-state fit",
                   f"max |dy| {cmp.max_abs_error['y']:.1e}".replace("e-0", "e-")):
        assert quoted in text, f"{readme_md.name} does not say {quoted!r}: update it"
    print(f"{readme_md.name} quotes this run ({a.order} states, max |dy| "
          f"{cmp.max_abs_error['y']:.1e})")
elif (readme_md.parent.parent.parent / "pyproject.toml").is_file():
    raise FileNotFoundError(f"{readme_md} is missing from this checkout")
"""),
("md", r"""
**Result.** With the automatically chosen order the python-control loop reproduces the exact
fractional step response to better than 1e-3 in `y` (and 1e-2 in `u` after 0.01 s); the
exported files load back without loss, and the C header's cascade matches scipy's `sosfilt`
to rounding.
"""),
]
