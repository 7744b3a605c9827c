"""``python -m fracapprox``: the ``fracapprox`` command line (:mod:`fracapprox.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":  # pragma: no cover - run by python -m
    sys.exit(main())
