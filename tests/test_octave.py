"""docs/matlab.md runs: its MATLAB block, unchanged, in GNU Octave, against python-control and
the exact fractional loop.

The page's ``python`` block writes ``c1.mat`` with ``fa.save``; its ``matlab`` block (the loop
``C1a * (G * C2)``, stepped on ``t = 0 : 0.01 : 40``) runs in ``octave-cli`` with one line
appended that saves ``t`` and ``y`` (``-v7``, float64 bit for bit). The other controllers
replace the block's ``C2 = ...`` line, so what is tested is what the page shows.

Tolerances:

* Octave against python-control (the same transfer function, two realisations: Octave's
  ``tf`` to ``ss`` of ``G * C2``, python-control's of the same product, and two matrix
  exponentials): each is exact for a matrix within a backward error ``|dA| <= n eps |A|_2``
  of the closed loop's ``A``. To first order that moves eigenvalue ``l_i`` by at most
  ``kappa_i |dA|`` (``kappa_i = |w_i| |v_i|``, its condition number from the left and right
  eigenvectors ``w_i, v_i``, ``w_i v_i = 1``), and the step response
  ``y(t) = D + sum_i g_i (exp(l_i t) - 1) / l_i`` (``g_i = (C v_i)(w_i B)``) by at most
  ``sum_i kappa_i |dA| |g_i| max_t |d/dl_i (exp(l_i t) - 1) / l_i|`` over the grid
  (:func:`rounding_tol`, computed from python-control's closed loop: 7e-11 for the page's
  loop, which agrees to 2e-13).
* Octave against the exact loop: the fit's own certified bound (``fa.step_error_bound``) plus
  the exact response's error estimate plus the tolerance above.

Skipped, saying why, where GNU Octave is not installed. Not marked ``numeric``: the CI's
second-BLAS-kernel pass (tests/conftest.py) does not rerun it, because what it checks is the
page and Octave's own numerics, not a fit that a BLAS kernel could move; the one test without
Octave (the derivative filter's scale invariance) checks errors far above rounding.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import warnings
from pathlib import Path

import control as ct
import numpy as np
import pytest
import scipy.io

import fracapprox as fa

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "matlab.md"
OCTAVE = shutil.which("octave-cli") or shutil.which("octave")
SKIP = "GNU Octave is not installed: apt-get install octave octave-control"
PAGE_C2 = "C2 = 0.1 + 0.5*s;"
EPS = np.finfo(float).eps

PAGE_L = "L = C1a * (G * C2);"

#: The runs of the page's table: C2 in Octave, the same C2 in fracapprox, and the loop
#: (the page's, or the transfer-function product the page compares it with).
CONTROLLERS = {
    "ideal PD": ("0.1 + 0.5*s", fa.pid(0.1, kd=0.5), PAGE_L),
    "ideal PID": ("0.1 + 0.01/s + 0.5*s", fa.pid(0.1, ki=0.01, kd=0.5), PAGE_L),
    "filtered PD": ("0.1 + 0.5*s/(0.01*s + 1)", fa.pid(0.1, kd=0.5, tau=0.01), PAGE_L),
    "filtered PID": ("0.1 + 0.01/s + 0.5*s/(0.01*s + 1)",
                     fa.pid(0.1, ki=0.01, kd=0.5, tau=0.01), PAGE_L),
    "ideal PD, tf product": ("0.1 + 0.5*s", fa.pid(0.1, kd=0.5), "L = C2 * tf(C1a) * G;"),
}


def page_block(kind: str) -> str:
    """The page's one block fenced ```` ```kind ```` (``"matlab matlab-only"``: the block that
    needs MATLAB's dead time, which Octave's control package does not have)."""
    found = re.findall(rf"^```{kind}\n(.*?)^```", PAGE.read_text(encoding="utf-8"), re.S | re.M)
    assert len(found) == 1, f"docs/matlab.md: expected one {kind} block, found {len(found)}"
    return found[0]


def run_octave(script: str, cwd: Path) -> subprocess.CompletedProcess:
    (cwd / "run_page.m").write_text(script, encoding="utf-8")
    # Octave 7.3 (Debian) prints "error: ignoring const execution_exception& while preparing
    # to exit" after `pkg load control` although the script succeeded (exit code 0): the exit
    # code decides, never stderr
    return subprocess.run([OCTAVE, "--no-gui", "--quiet", "--no-init-file", "run_page.m"],
                          cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def octave():
    if OCTAVE is None:
        pytest.skip(SKIP)
    return OCTAVE


@pytest.fixture(scope="module")
def versions(octave, tmp_path_factory):
    d = tmp_path_factory.mktemp("octave-version")
    r = run_octave("pkg load control; p = pkg('list', 'control');\n"
                   "printf('%s %s\\n', version(), p{1}.version);\n", d)
    assert r.returncode == 0, r.stderr
    v = r.stdout.split()
    return {"octave": v[0], "control": v[1]}


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The page's python block, run in its own directory: its namespace (writes c1.mat)."""
    d = tmp_path_factory.mktemp("matlab-page")
    ns: dict = {"__name__": "__matlab_page__"}
    cwd = Path.cwd()
    try:
        os.chdir(d)
        exec(compile(page_block("python"), "docs/matlab.md (python block)", "exec"), ns)
    finally:
        os.chdir(cwd)
    assert (d / "c1.mat").stat().st_size > 0
    ns["dir"] = d
    return ns


def page_loop(octave_c2: str, loop: str = PAGE_L) -> str:
    block = page_block("matlab")
    assert block.count(PAGE_C2) == 1, "the page's C2 line changed: update PAGE_C2"
    assert block.count(PAGE_L) == 1, "the page's loop line changed: update PAGE_L"
    return block.replace(PAGE_C2, f"C2 = {octave_c2};").replace(PAGE_L, loop)


def rounding_tol(T: ct.StateSpace, t: np.ndarray) -> float:
    """First-order bound on the step-response change of ``T`` on ``t`` caused by a backward
    error ``n eps |A|_2`` of its ``A`` (the module docstring)."""
    A, B, C = (np.asarray(m, float) for m in (T.A, T.B, T.C))
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)  # rows: left eigenvectors with W V = I
    kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
    g = (C @ V).ravel() * (W @ B).ravel()
    lt = lam[:, None] * t[None, :]
    # d/dl of (exp(l t) - 1) / l = t exp(l t) / l - (exp(l t) - 1) / l^2 (stable l != 0 here)
    dstep = (t[None, :] * np.exp(lt) - np.expm1(lt) / lam[:, None]) / lam[:, None]
    dA = A.shape[0] * EPS * np.linalg.norm(A, 2)
    return float(dA * np.sum(kappa * np.abs(g) * np.max(np.abs(dstep), axis=1)))


def python_control_step(c1a: ct.StateSpace, G, C2, t: np.ndarray):
    """The page's loop in python-control, ``feedback(C1a * (G * C2), 1)`` stepped on ``t``,
    and its :func:`rounding_tol`."""
    T = ct.feedback(c1a * ct.ss((fa.frac(G) * fa.frac(C2)).to_control()), 1)
    y = np.asarray(ct.step_response(T, t).outputs, float).ravel()
    return y, rounding_tol(T, t)


RESULTS: dict = {}


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_page_loop_in_octave_matches_python_control_and_the_exact_loop(octave, page, name):
    octave_c2, C2, loop = CONTROLLERS[name]
    d = page["dir"]
    script = page_loop(octave_c2, loop) + "\nsave('-v7', 'out.mat', 't', 'y');\n"
    r = run_octave(script, d)
    assert r.returncode == 0, (r.stdout, r.stderr)
    out = scipy.io.loadmat(d / "out.mat")
    t = out["t"].ravel()
    y_oct = out["y"].ravel()
    assert t.size == 4001 and np.allclose(t, np.linspace(0, 40, 4001), rtol=0, atol=1e-13)

    m = scipy.io.loadmat(d / "c1.mat")
    c1a = ct.ss(m["A"], m["B"], m["C"], m["D"])
    a, G, C1 = page["a"], page["G"], page["C1"]
    assert np.array_equal(c1a.A, a.ss().A)  # the file holds the fit's realisation bit for bit
    y_pc, tol = python_control_step(c1a, G, C2, t)
    exact = fa.closed_loop(G, C2 * C1).step(t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bound = fa.step_error_bound(G, C2, C1, a).y
    d_pc = float(np.max(np.abs(y_oct - y_pc)))
    d_exact = float(np.max(np.abs(y_oct - exact.outputs["y"])))
    RESULTS[name] = (d_pc, tol, d_exact, bound)
    print(f"\n{name}: max|y_octave - y_python-control| {d_pc:.2g} (tol {tol:.2g}), "
          f"max|y_octave - y_exact| {d_exact:.3g} (bound {bound:.3g})")
    assert d_pc <= tol
    assert d_exact <= bound + float(np.max(exact.error_y)) + tol


def test_print_results_table(octave, versions):
    # after the parametrised runs (same module, collected in order): the page's table
    if len(RESULTS) < len(CONTROLLERS):
        pytest.skip("the table needs every controller's run first: run "
                    "pytest -s tests/test_octave.py (the whole module) to print it")
    print(f"\nOctave {versions['octave']}, control {versions['control']}\n"
          "| C2 | loop | vs python-control | tolerance | vs exact | certified bound |\n"
          "|---|---|---|---|---|---|")
    for name, (d_pc, tol, d_exact, bound) in RESULTS.items():
        c2, _, loop = CONTROLLERS[name]
        print(f"| `{c2}` | `{loop[4:-1]}` | {d_pc:.1e} | {tol:.1e} | {d_exact:.2e} | "
              f"{bound:.2e} |")


@pytest.mark.parametrize("loop", ["C2 * C1a * G", "ss(C2) * ss(C1a) * G"])
def test_the_descriptor_forms_fail_as_the_page_says(octave, versions, page, loop):
    if not versions["control"].startswith("3.4."):
        pytest.skip(f"docs/matlab.md documents this failure for Octave's control 3.4; "
                    f"installed: control {versions['control']}, where it is not checked")
    script = page_loop(CONTROLLERS["ideal PD"][0], f"L = {loop};")
    r = run_octave(script, page["dir"])
    assert r.returncode != 0
    assert "dss2ss: this descriptor system cannot be converted" in r.stderr


def scaled(T, k: float) -> fa.FracTF:
    """``T(s / k)`` (tests/test_scale_invariance.py)."""
    T = fa.frac(T)
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


def filter_error(G, C2, a, t, **kw) -> tuple[float, ct.StateSpace]:
    """max |y| difference of the loop with ``realize_controller(C2, a).sys`` from the loop
    ``C1a * (G * C2)`` without filter (both python-control)."""
    K = fa.realize_controller(C2, a, **kw)
    g = ct.ss(fa.frac(G).to_control())
    y_k = ct.step_response(ct.feedback(K.sys * g, 1), t).outputs
    y_0, _ = python_control_step(a.ss(), G, C2, t)
    return float(np.max(np.abs(y_k - y_0))), K.sys


SCALES = (1, 10, 100, 1000)


@pytest.fixture(scope="module")
def filter_table():
    G0, C20 = fa.plants.example1(), fa.pid(0.1, kd=0.5)
    a0 = fa.approximate(fa.partial_cancel(G0, 20)[0], order=10)
    tau0 = 1.0 / (10.0 * a0.band[1])
    rows = {}
    for k in SCALES:
        G, C2 = scaled(G0, k), scaled(C20, k)
        C1 = fa.partial_cancel(G, 20)[0]
        t = np.linspace(0, 40, 4001) / k
        a = fa.approximate(C1, order=10)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a_band0 = fa.approximate(C1, order=10, band=a0.band)
        rows[k] = (filter_error(G, C2, a, t)[0], filter_error(G, C2, a, t, tau=tau0)[0],
                   filter_error(G, C2, a_band0, t)[0])
    return rows


def test_realize_controller_filter_error_is_scale_invariant(filter_table):
    print("\n| k | default tau | tau of k = 1 | band of k = 1 |\n|---|---|---|---|")
    for k, (e0, e_tau, e_band) in filter_table.items():
        print(f"| {k} | {e0:.2g} | {e_tau:.2g} | {e_band:.2g} |")
    default = np.array([row[0] for row in filter_table.values()])
    assert np.all(default < 1e-7) and np.ptp(default) <= 1e-3 * default[0]
    fixed_tau = np.array([row[1] for row in filter_table.values()])
    assert fixed_tau[0] == pytest.approx(default[0], rel=1e-6)  # the same tau at k = 1
    assert fixed_tau[-1] > 300 * default[-1]  # grows with tau relative to the loop
    # the page quotes the table: its first two columns must be what this test computes
    text = PAGE.read_text(encoding="utf-8")
    for k, (e0, e_tau, _) in filter_table.items():
        assert re.search(rf"^\| {k} \| {e0:.2g} \| {e_tau:.2g} \|", text, re.M), k


def test_the_filtered_controller_in_octave_is_not_ill_conditioned(octave, tmp_path):
    k = 1000
    G, C2 = scaled(fa.plants.example1(), k), scaled(fa.pid(0.1, kd=0.5), k)
    a = fa.approximate(fa.partial_cancel(G, 20)[0], order=10)
    K = fa.realize_controller(C2, a)
    fa.save(K.sys, tmp_path / "k.mat")
    t = np.arange(4001) * (0.01 / k)
    g = fa.frac(G).to_control()
    scipy.io.savemat(tmp_path / "g.mat", {"gn": g.num[0][0], "gd": g.den[0][0], "t": t})
    r = run_octave("pkg load control\nload k.mat\nKc = ss(A, B, C, D);\nload g.mat\n"
                   "y = step(feedback(Kc * tf(gn, gd), 1), t(:));\nsave('-v7', 'y.mat', 'y');\n",
                   tmp_path)
    assert r.returncode == 0, r.stderr
    y_oct = scipy.io.loadmat(tmp_path / "y.mat")["y"].ravel()
    T = ct.feedback(K.sys * ct.ss(g), 1)
    y_pc = np.asarray(ct.step_response(T, t).outputs).ravel()
    tol = rounding_tol(T, t)
    diff = float(np.max(np.abs(y_oct - y_pc)))
    print(f"\nk = {k}: realize_controller loop, max|y_octave - y_python-control| {diff:.2g} "
          f"(tol {tol:.2g})")
    filt = filter_error(G, C2, a, t)[0]  # the filter's own effect, 7.8e-8
    assert diff <= tol
    # rounding and conditioning are not what a fast plant's realize_controller loop shows:
    # Octave and python-control agree to a hundredth of the filter's effect
    assert diff < 0.01 * filt


def test_the_matlab_only_delay_block_stops_in_octave_as_the_page_says(octave, versions, page):
    # the python block wrote the delayed plant: MATLAB's tf(num, den) and its InputDelay
    m = scipy.io.loadmat(page["dir"] / "g.mat")
    G = fa.frac(page["G"])
    num, den = m["num"].ravel(), m["den"].ravel()
    w = np.array([0.05, 0.5, 5.0])
    jw = 1j * w
    np.testing.assert_allclose(np.polyval(num, jw) / np.polyval(den, jw), G(jw), rtol=1e-13)
    assert float(m["InputDelay"].item()) == 0.5
    back = fa.load(page["dir"] / "g.mat")
    assert back.delay == 0.5
    if not versions["control"].startswith("3.4."):
        pytest.skip(f"docs/matlab.md documents this failure for Octave's control 3.4; "
                    f"installed: control {versions['control']}, where it is not checked")
    block = page_block("matlab matlab-only")
    assert "'InputDelay', InputDelay" in block
    r = run_octave("pkg load control;\n" + block, page["dir"])
    assert r.returncode != 0
    assert "key name 'InputDelay' is unknown" in r.stderr
