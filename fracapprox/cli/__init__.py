"""The ``fracapprox`` command line: one module per command, shared parsing in :mod:`._common`."""

from ._app import build_parser, main

__all__ = ["main", "build_parser"]
