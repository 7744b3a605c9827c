"""The README is a user guide that runs: every code block is executed, in order, in one
namespace and one scratch directory, exactly as a reader would paste it.

``python`` blocks run with ``exec``; ``console`` lines ``$ fracapprox ...`` run through the
command line's ``main`` (exit code 0 required); ``$ make ...`` lines must name Makefile targets
and ``$ pip install .`` needs the pyproject. The one exception, ``$ fracapprox demo``, is run
once by ``tests/test_cli.py`` (its module fixture, ~1 min), which also checks that the
README's quoted demo table is what the demo prints.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
MAX_LINES = 250
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


def blocks(kind: str | None = None) -> list[tuple[str, str]]:
    out = BLOCK.findall(README.read_text(encoding="utf-8"))
    return [(k, b) for k, b in out if kind is None or k == kind]


def test_readme_is_a_short_guide_without_issue_numbers_or_outside_paths():
    text = README.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert len(lines) <= MAX_LINES
    assert lines[3].startswith("$ make demo") and lines[4].startswith("$ make test")
    assert not re.search(r"\bissue\s*\d", text, re.I)
    assert "/work/" not in text and "shared/" not in text
    for target in re.findall(r"\]\(([^)#]+)\)", text):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target
    for heading in ("## Install", "## Quick start", "## Your own plant", "## The three jobs",
                    "## Plots", "## Limitations", "## Where the measured results live",
                    "## More"):
        assert heading in lines, heading


def test_user_docs_speak_of_the_package_not_of_its_work_items():
    # docs/ pages and the benchmarks' guide are user docs too: no work items, no paths
    # outside the repository
    pages = (sorted((ROOT / "docs").glob("*.md")) + [ROOT / "benchmarks" / "README.md"]
             + sorted((ROOT / "notebooks").glob("*.ipynb")))  # notebooks are user docs too
    assert len(pages) > 9
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert not re.search(r"\bissues?\b", text, re.I), page.name
        for outside in ("/tmp/", "/work/", "shared/notes"):
            assert outside not in text, (page.name, outside)


def _console(line: str, tmp_path: Path) -> None:
    from fracapprox.cli import main

    cmd = line.split("#", 1)[0].strip()
    argv = shlex.split(cmd)
    if argv[0] == "make":
        targets = re.findall(r"^([\w-]+):", (ROOT / "Makefile").read_text(), re.M)
        assert argv[1] in targets, cmd
        return
    if argv[0] == "pip":
        assert (ROOT / "pyproject.toml").is_file()
        return
    assert argv[0] == "fracapprox", cmd
    if argv[1] == "demo":  # run by tests/test_cli.py (module fixture), see the docstring
        assert argv[2:] == ["--out", "fracapprox-out"]
        return
    if argv[1] == "--version":
        with pytest.raises(SystemExit) as e:
            main(argv[1:])
        assert e.value.code == 0
        return
    assert main(["--quiet", *argv[1:]]) == 0, cmd


def test_every_code_block_runs(tmp_path, monkeypatch, capsys):
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__readme__"}
    ran = {"python": 0, "console": 0}
    for kind, body in blocks():
        if kind == "python":
            exec(compile(body, f"README.md ({kind} block {ran[kind] + 1})", "exec"), namespace)
        elif kind == "console":
            for line in body.splitlines():
                if line.startswith("$ "):
                    _console(line[2:], tmp_path)
        else:
            assert kind == "text", kind
            continue
        ran[kind] += 1
        plt.close("all")
    assert ran["python"] >= 5 and ran["console"] >= 4
    out = capsys.readouterr().out
    assert "loop: plant (" in out  # compare --plant printed its loop
    for name in ("c1.json", "c1.mat", "c1.h", "c1_exact.json", "bode.png", "design.json"):
        assert (tmp_path / name).stat().st_size > 0, name


def test_readme_names_the_function_export_c_writes():
    # the README said c1_step(&state, x); export_c writes <name>_step, name="canceller"
    import inspect

    import fracapprox as fa

    name = inspect.signature(fa.export_c).parameters["name"].default
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert f"{name}_step(" in text and "c1_step(" not in text
