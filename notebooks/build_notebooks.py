"""Build (and optionally run) the project's notebooks from the cell sources in this package.

The notebooks are committed without outputs; their sources live in
``nb01_paper.py``, ``nb02_export.py``, ``nb03_fit_order.py``, ``nb04_unstable.py`` and
``nb05_dead_time.py`` (lists of
``("md" | "code", text)`` cells) so that a diff of a notebook is a diff of
Python text.

Usage::

    python notebooks/build_notebooks.py            # write the .ipynb files (no outputs)
    python notebooks/build_notebooks.py --figures  # also run them and write docs/img/*.png

``--figures`` executes each notebook with nbclient from a clean kernel in a
temporary directory, with ``FRACAPPROX_FIGDIR=docs/img``: every notebook saves
its headline figure there (README section ``docs/notebooks.md``).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import pathlib
import sys
import tempfile

import nbformat

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
NOTEBOOKS = {
    "01_paper_reproduction.ipynb": "nb01_paper.py",
    "02_export_canceller.ipynb": "nb02_export.py",
    "03_fit_order_benchmark.ipynb": "nb03_fit_order.py",
    "04_unstable_poles.ipynb": "nb04_unstable.py",
    "05_dead_time.ipynb": "nb05_dead_time.py",
}


def _cells(source_file: str) -> list:
    spec = importlib.util.spec_from_file_location(source_file[:-3], HERE / source_file)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.CELLS


def build(name: str) -> nbformat.NotebookNode:
    """The notebook ``name`` (no outputs) from its cell source file."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    for kind, text in _cells(NOTEBOOKS[name]):
        text = text.strip("\n")
        cell = nbformat.v4.new_markdown_cell(text) if kind == "md" else \
            nbformat.v4.new_code_cell(text)
        nb.cells.append(cell)
    # stable ids: diffs do not churn when the notebooks are rebuilt
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{i:02d}"
    nbformat.validate(nb)
    return nb


def write_all() -> list[pathlib.Path]:
    out = []
    for name in NOTEBOOKS:
        path = HERE / name
        if not (HERE / NOTEBOOKS[name]).is_file():
            continue
        nbformat.write(build(name), path)
        out.append(path)
    return out


def run_for_figures(figdir: pathlib.Path, timeout: int = 600) -> None:
    """Execute every notebook (clean kernel, temporary cwd) with ``FRACAPPROX_FIGDIR=figdir``."""
    from nbclient import NotebookClient

    figdir.mkdir(parents=True, exist_ok=True)
    os.environ["FRACAPPROX_FIGDIR"] = str(figdir.resolve())
    os.environ.setdefault("MPLBACKEND", "Agg")
    for name in NOTEBOOKS:
        nb = nbformat.read(HERE / name, as_version=4)
        with tempfile.TemporaryDirectory() as tmp:
            NotebookClient(nb, timeout=timeout, kernel_name="python3",
                           resources={"metadata": {"path": tmp}}).execute()
        print(f"ran {name}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", action="store_true",
                    help="also execute the notebooks and write their PNGs to docs/img/")
    args = ap.parse_args(argv)
    for p in write_all():
        print(f"wrote {p.relative_to(ROOT)}")
    if args.figures:
        run_for_figures(ROOT / "docs" / "img")


if __name__ == "__main__":
    sys.exit(main())
