"""Execute every notebook from a clean kernel; any cell error fails the run.

Each notebook asserts its own claims (the paper's qualitative results, round trips,
agreement with independent recomputations), so executing it is the test. The kernel runs
in a temporary working directory, so nothing is written into the repository, and with
``FRACAPPROX_FIGDIR`` pointing there too. Per-notebook time limits (seconds) are generous
multiples of the measured run times (about 10, 8, 22 and 7 s of CPU for 01 to 04, one
process; two to three times that in wall time on a loaded 2-core machine) to tolerate a
slower one.

The committed notebooks must also be the ones ``notebooks/build_notebooks.py`` generates,
and carry no outputs.
"""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NB_DIR = pathlib.Path(__file__).resolve().parent.parent / "notebooks"

#: Cell timeout per notebook (s); nbclient raises CellTimeoutError beyond it.
TIMEOUTS = {
    "01_paper_reproduction.ipynb": 240,
    "02_export_canceller.ipynb": 240,
    "03_fit_order_benchmark.ipynb": 480,
    "04_unstable_poles.ipynb": 240,
    "05_dead_time.ipynb": 480,
}
#: The headline figure each notebook saves (the README's images in docs/img/).
FIGURES = {
    "01_paper_reproduction.ipynb": "nb01_paper_figures.png",
    "02_export_canceller.ipynb": "nb02_bode_error.png",
    "03_fit_order_benchmark.ipynb": "nb03_error_vs_order.png",
    "04_unstable_poles.ipynb": "nb04_unstable.png",
    "05_dead_time.ipynb": "nb05_dead_time.png",
}


def _load_script(path: pathlib.Path):
    """A repository script as a module, without writing __pycache__ next to it."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    old, sys.dont_write_bytecode = sys.dont_write_bytecode, True
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.dont_write_bytecode = old
    return mod


def _builder():
    """notebooks/build_notebooks.py as a module (no __pycache__ written into notebooks/)."""
    return _load_script(NB_DIR / "build_notebooks.py")


def test_every_notebook_is_listed():
    assert sorted(p.name for p in NB_DIR.glob("*.ipynb")) == sorted(TIMEOUTS)
    assert sorted(_builder().NOTEBOOKS) == sorted(TIMEOUTS)


@pytest.mark.parametrize("name", sorted(TIMEOUTS))
def test_committed_notebook_matches_its_source_and_has_no_outputs(name):
    committed = nbformat.read(NB_DIR / name, as_version=4)
    builder = _builder()
    old, sys.dont_write_bytecode = sys.dont_write_bytecode, True
    try:
        built = builder.build(name)
    finally:
        sys.dont_write_bytecode = old
    assert [c.source for c in committed.cells] == [c.source for c in built.cells], (
        f"{name} is out of date: run python notebooks/build_notebooks.py")
    for cell in committed.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, (
                f"{name}: commit notebooks without outputs")


#: 03 checks its table against the copy in docs/notebooks.md (numbers a BLAS kernel may move)
NUMERIC = {"03_fit_order_benchmark.ipynb"}


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.numeric) if n in NUMERIC
                                  else n for n in sorted(TIMEOUTS)])
def test_notebook_executes(name, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("FRACAPPROX_FIGDIR", str(tmp_path))
    # 03 times each fit once instead of taking the median of 3 runs: it asserts the errors,
    # never the times, so nothing checked changes (its sweeps took half its run time)
    monkeypatch.setenv("FRACAPPROX_NB_REPEAT", "1")
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in NB_DIR.iterdir())
    nb = nbformat.read(NB_DIR / name, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=TIMEOUTS[name], kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError on the first failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert errors == []
    assert (tmp_path / FIGURES[name]).is_file(), f"{name} did not save {FIGURES[name]}"
    readme = (NB_DIR.parent / "docs" / "notebooks.md").read_text()
    assert f"img/{FIGURES[name]}" in readme and f"notebooks/{name}" in readme
    assert sorted(p.name for p in NB_DIR.iterdir()) == before  # nothing written in the repo


# --- benchmarks/run_all.py (make bench): discovery, outputs, failures, hang guard ---------

def _run_all(monkeypatch, tmp_path=None):
    """benchmarks/run_all.py as a module; with tmp_path, its results/ and logs/ go there."""
    mod = _load_script(NB_DIR.parent / "benchmarks" / "run_all.py")
    if tmp_path is not None:
        monkeypatch.setattr(mod, "HERE", tmp_path / "benchmarks")
        monkeypatch.setattr(mod, "RESULTS", tmp_path / "benchmarks" / "results")
        monkeypatch.setattr(mod, "LOGS", tmp_path / "benchmarks" / "results" / "logs")
        (tmp_path / "benchmarks" / "results").mkdir(parents=True)
    return mod


def test_run_all_discovers_every_benchmark_script(monkeypatch):
    mod = _run_all(monkeypatch)
    bench = NB_DIR.parent / "benchmarks"
    expected = sorted(p.stem for p in bench.glob("*.py")
                      if p.name != "run_all.py" and not p.name.startswith("_"))
    assert [p.stem for p in mod.discover()] == expected and "paper_table" in expected
    # every benchmark is documented in benchmarks/README.md
    readme = (bench / "README.md").read_text()
    assert [n for n in expected if f"`{n}.py`" not in readme] == []
    # ... and each output file it lists (outside parentheses) is named in that script's source
    import re

    listed = {}
    for line in readme.splitlines():
        m = re.match(r"\| `(\w+)\.py` \|.*\| (.*) \|$", line)
        if m:
            outs = re.sub(r"\([^)]*\)", "", m.group(2))
            listed[m.group(1)] = re.findall(r"`([\w./<>-]+\.(?:csv|png|md|json|txt))`", outs)
    assert sorted(listed) == sorted(expected + ["run_all"])
    for name, files in listed.items():
        src = (bench / f"{name}.py").read_text()
        assert files and [f for f in files if pathlib.PurePath(f).name not in src] == [], name


def test_run_all_reports_outputs_failures_and_timeouts(monkeypatch, tmp_path):
    mod = _run_all(monkeypatch, tmp_path)
    res = tmp_path / "benchmarks" / "results"
    ok = tmp_path / "ok.py"
    ok.write_text(f"import pathlib\nfor n in ('a.csv', 'b.json', 'c.png', 'skip.npy'):\n"
                  f"    (pathlib.Path({str(res)!r}) / n).write_text('x')\nprint('table')\n")
    row = mod.run_one(ok, quick=False, timeout=60)
    assert row["status"] == "ok" and row["outputs"] == ["a.csv", "b.json", "c.png"]
    assert "table" in (res / "logs" / "ok.log").read_text()
    bad = tmp_path / "bad.py"
    bad.write_text("import sys\nsys.exit('boom: bad input')\n")
    row = mod.run_one(bad, quick=False, timeout=60)
    assert row["status"] == "failed (exit 1)" and row["last_line"] == "boom: bad input"
    assert row["outputs"] == []
    hang = tmp_path / "hang.py"
    hang.write_text("import time\ntime.sleep(60)\n")
    row = mod.run_one(hang, quick=False, timeout=1)
    assert row["status"].startswith("timeout") and row["seconds"] < 30
    # the hang guard: --timeout wins, else the script's HANG_GUARD_S line, else the default
    hang.write_text("import time\nHANG_GUARD_S = 4321  # long\ntime.sleep(60)\n")
    assert mod.hang_guard(hang, None) == 4321.0 and mod.hang_guard(hang, 7.0) == 7.0
    assert mod.hang_guard(ok, None) == mod.DEFAULT_TIMEOUT


@pytest.mark.parametrize("argv", [["--only", "no_such_bench"], ["--skip", "nope"],
                                  ["--timeout", "0"], ["--timeout", "nan"]])
def test_run_all_rejects_bad_arguments(argv, monkeypatch, tmp_path, capsys):
    mod = _run_all(monkeypatch, tmp_path)
    with pytest.raises(SystemExit) as exc:
        mod.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert ("unknown benchmark" in err and "choose from" in err) or "--timeout must be > 0" in err
