"""The ``fracapprox`` command line: demo outputs, fit, compare, example, bad arguments.

References: the saved files are read back with ``fracapprox.load`` and
``scipy.io.loadmat`` and compared with the exact canceller (paper eq. 8) and
with an independent python-control evaluation; exit codes follow argparse
(2 for bad usage).
"""

from __future__ import annotations

import shutil
import subprocess
import sys

import control
import numpy as np
import pytest
import scipy.io

import fracapprox as fa
from fracapprox.cli import main


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """One run of ``fracapprox demo`` (the suite's longest step) for the three tests below,
    which are one xdist group so that a parallel run does it on one worker only."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("demo")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["--quiet", "demo", "--out", str(out)])
    assert rc == 0
    return out, buf.getvalue()


@pytest.fixture(scope="module")
def demo_dir(demo_run):
    return demo_run[0]


def _last_digit_unit(token: str) -> float:
    """One unit of the last printed digit of ``token`` (``6.53e-04`` -> ``1e-06``)."""
    mant, _, exp = token.partition("e")
    decimals = len(mant.partition(".")[2])
    return 10.0 ** (int(exp or 0) - decimals)


def _agree_to_printed_digits(quoted: str, printed: str) -> bool:
    """Same words, and every number within one unit of its last printed digit: a value that
    sits on a rounding boundary of the print may come out one digit apart on another
    machine (the fits reproduce to about 1e-5 relative across BLAS kernels and thread
    counts, far inside one unit of a three-digit print, 1e-2 .. 1e-3 relative)."""
    a, b = quoted.split(), printed.split()
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        try:
            fx, fy = float(x), float(y)
        except ValueError:
            if x != y:
                return False
            continue
        if abs(fx - fy) > 1.01 * _last_digit_unit(x):
            return False
    return True


@pytest.mark.numeric
@pytest.mark.xdist_group("demo")  # the demo tests share one run of it (--dist loadgroup)
def test_readme_quotes_the_demo_output(demo_run):
    """The README's table under 'make demo' is what the demo prints: same rows, each number
    to within one unit of its last printed digit."""
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    quoted = re.findall(r"^```text\n(.*?)^```", readme, re.S | re.M)
    assert len(quoted) == 1
    printed = demo_run[1].splitlines()
    for line in quoted[0].splitlines():
        rows = [p for p in printed if p.split()[:1] == line.split()[:1]]
        assert any(_agree_to_printed_digits(line, p) for p in rows), (line, rows)
    order = re.search(r"smallest order with max \|dy\| <= 1e-4 \(order (\d+)\)", readme)
    assert order and f"exported order {order.group(1)} " in demo_run[1]


def test_printed_digit_check_can_fail():
    assert _agree_to_printed_digits("7  6.53e-04  x", "7  6.54e-04  x")
    assert not _agree_to_printed_digits("7  6.53e-04  x", "7  6.55e-04  x")
    assert not _agree_to_printed_digits("7  6.53e-04  x", "7  6.53e-04  y")
    assert not _agree_to_printed_digits("10  0.0085", "10  0.0087")


@pytest.mark.numeric
@pytest.mark.xdist_group("demo")  # the demo tests share one run of it (--dist loadgroup)
@pytest.mark.slow
def test_demo_outputs_load_back(demo_dir):
    for name in ("canceller.json", "canceller.mat", "canceller.h", "step.png", "bode.png",
                 "report.txt"):
        assert (demo_dir / name).stat().st_size > 0
    assert "exported order" in (demo_dir / "report.txt").read_text()
    a = fa.load(demo_dir / "canceller.json")
    b = fa.load(demo_dir / "canceller.mat")
    import json

    assert "C1" in json.loads((demo_dir / "canceller.json").read_text())["target"]
    np.testing.assert_array_equal(a.poles, b.poles)
    # the exported canceller approximates the paper's C1 (v = 20) where the loop weighs it:
    # a decade either side of the crossover 0.217 rad/s (a loop-weighted fit is loose far
    # outside it by design; docs/loop-weighted-fits.md)
    C1, _ = fa.partial_cancel(fa.plants.example1(), 20)
    w = np.geomspace(0.0217, 2.17, 300)
    # (a polished fit spends accuracy on the loop's step errors, checked to 1e-4 below, not on
    # the band: 1.6e-2 relative here, where the loop fit's small-gain constraint |T eps| <=
    # 0.95 is the only pointwise rule; 5e-2 still catches a fit of another target)
    assert np.max(np.abs(a(1j * w) / C1(1j * w) - 1)) <= 5e-2
    assert a.is_minimum_phase
    # the .mat state space is the same system (scipy.io.loadmat, python-control)
    m = scipy.io.loadmat(demo_dir / "canceller.mat")
    sys = control.ss(m["A"], m["B"], m["C"], m["D"])
    np.testing.assert_allclose(np.asarray(sys(1j * w)).ravel(), a(1j * w), rtol=1e-9)
    # and its closed loop meets the demo's stated target (<= 1e-4 on [0, 40] s)
    t = np.linspace(0, 40, 4001)
    c = fa.compare(fa.plants.example1(), fa.pid(0.1, kd=0.5), C1, a, t)
    assert c.max_abs_error["y"] <= 1e-4
    assert a.order <= 14


@pytest.mark.numeric
@pytest.mark.xdist_group("demo")  # the demo tests share one run of it (--dist loadgroup)
def test_demo_prints_table(demo_run):
    out = demo_run[1]
    for word in ("order", "max|dy|", "undershoot", "settling", "peak u", "exact"):
        assert word in out


def test_fit_zero_and_plant_forms(tmp_path):
    f1 = tmp_path / "c1.json"
    assert main(["fit", "--zero", "8.2057", "--v", "20", "--order", "8", "--band", "0.01",
                 "1000", "--out", str(f1)]) == 0
    a = fa.load(f1)
    assert a.order == 8 and a.band == (0.01, 1000.0)
    C1 = fa.canceller(8.2057, 20)
    w = np.geomspace(0.01, 1000, 200)
    assert np.max(np.abs(a(1j * w) / C1(1j * w) - 1)) <= 0.02
    f2 = tmp_path / "c1.mat"
    assert main(["fit", "--plant", "-4.906", "-0.5884", "335.17", "/", "1", "0.55437", "139.6",
                 "27.91", "0", "--v", "20", "--order", "8", "--band", "0.01", "1000",
                 "--out", str(f2)]) == 0
    b = fa.load(f2)
    assert b.order == 8


def test_fit_two_zeros_dissimilar_v(tmp_path):
    f = tmp_path / "c.json"
    assert main(["fit", "--zero", "45.0015", "--zero", "19.9982", "--v", "3", "--v", "2",
                 "--order", "8", "--band", "0.1", "1e4", "--out", str(f)]) == 0
    a = fa.load(f)
    C1 = fa.canceller([45.0015, 19.9982], [3, 2])
    w = np.geomspace(0.1, 1e4, 200)
    assert np.max(np.abs(a(1j * w) / C1(1j * w) - 1)) <= 0.02


def test_compare_with_saved_approximation(tmp_path, capsys):
    f = tmp_path / "c1.json"
    assert main(["fit", "--zero", "8.205743818928291", "--v", "20", "--order", "10", "--band",
                 "0.00724", "1000", "--out", str(f)]) == 0
    capsys.readouterr()
    rc = main(["compare", "--example", "1", "--approx", str(f), "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "max|dy|" in out
    assert (tmp_path / "compare.png").stat().st_size > 0
    dy = float(out.split("max|dy| = ")[1].split(",")[0])
    assert dy <= 1e-3


def test_example_2_writes_fig5(tmp_path):
    assert main(["--quiet", "example", "2", "--v", "5", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig5.png").stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        ([], "required"),
        (["fit", "--v", "20", "--out", "x.json"], "--zero"),
        (["fit", "--zero", "8", "--v", "20", "--method", "magic", "--out", "x.json"], "invalid"),
        (["fit", "--zero", "-8", "--v", "20", "--out", "x.json"], "positive"),
        (["fit", "--zero", "8", "--v", "20", "--out", "x.txt"], ".json, .mat or .h"),
        (["fit", "--zero", "8", "--v", "0", "--out", "x.json"], "v must be"),
        (["fit", "--zero", "8", "--v", "20", "--band", "10", "1", "--out", "x.json"], "wb < wh"),
        (["fit", "--plant", "1", "2", "--v", "2", "--out", "x.json"], "'/'"),
        (["compare", "--approx", "does-not-exist.json"], "no such file"),
        (["compare", "--dt", "-1"], "--dt"),
        (["compare", "--dt", "0"], "--dt"),  # 0 was taken as "not given" (default dt)
        (["fit", "--zero", "8", "--v", "2.5", "--out", "x.json"], "invalid int value"),
        (["fit", "--zero", "0", "--v", "2", "--out", "x.json"], "positive"),
        (["fit", "--zero", "nan", "--v", "2", "--out", "x.json"], "finite"),
        (["fit", "--zero", "8", "--v", "20", "--order", "0", "--out", "x.json"], "order"),
        (["fit", "--plant", "1", "-2", "5", "/", "1", "3", "3", "1", "--v", "2", "--out",
          "x.json"], "complex right-half-plane zeros"),
        (["fit", "--plant", "1", "nan", "/", "1", "3", "--v", "2", "--out", "x.json"], "finite"),
        (["compare", "--example", "1", "--kp", "100", "--kd", "50", "--t-end", "5"], "unstable"),
        (["compare", "--t-end", "0"], "--t-end"),
        (["example", "3"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_one_line(tmp_path, monkeypatch, capsys, argv, match):
    monkeypatch.chdir(tmp_path)
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse usage errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert match in err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("fracapprox")


@pytest.mark.skipif(shutil.which("fracapprox") is None and not (
    __import__("pathlib").Path(sys.executable).parent / "fracapprox").exists(),
    reason="console script not installed")
def test_console_script_bad_args_no_traceback(tmp_path):
    exe = __import__("pathlib").Path(sys.executable).parent / "fracapprox"
    r = subprocess.run([str(exe), "fit", "--zero", "8", "--v", "20", "--order", "0", "--out",
                        str(tmp_path / "x.json")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "order" in r.stderr


def test_example_1_writes_fig3_and_fig4(tmp_path, capsys):
    assert main(["--quiet", "example", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for name in ("fig3.png", "fig4.png"):
        assert (tmp_path / name).stat().st_size > 0
        assert name in out


def test_warnings_are_one_line(monkeypatch, capsys):
    import warnings

    import fracapprox.cli._app as cli

    def noisy(args):
        warnings.warn("first line of a long warning\nsecond line", fa.AccuracyWarning,
                      stacklevel=2)
        return 0

    monkeypatch.setattr(cli.COMMANDS["fit"], "run", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        assert main(["fit", "--zero", "8", "--v", "2", "--out", "x.json"]) == 0
    err = capsys.readouterr().err
    assert err.splitlines() == [
        "fracapprox: warning: first line of a long warning (AccuracyWarning)"]
    assert warnings.showwarning is not cli._show_warning  # restored after main


def test_compare_single_gain_keeps_paper_value_for_the_other(tmp_path, capsys):
    # --kd alone: kp stays 0.1 (paper eq. 10); it used to be set to 0 (another loop)
    f = tmp_path / "c1.json"
    assert main(["fit", "--zero", "8.205743818928291", "--v", "20", "--order", "10", "--band",
                 "0.00724", "1000", "--out", str(f)]) == 0
    capsys.readouterr()
    base = ["compare", "--example", "1", "--approx", str(f), "--t-end", "10", "--dt", "0.01"]
    assert main(base) == 0
    ref = capsys.readouterr().out
    assert main(base + ["--kd", "0.5"]) == 0
    assert capsys.readouterr().out == ref  # same loop as the default C2 = 0.1 + 0.5 s
