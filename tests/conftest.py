"""Test configuration.

Under CI (``CI=true``) hypothesis runs derandomized: the same examples every run, so a
submission's verdict does not depend on the draw. Locally the draws stay random (and
hypothesis keeps failing examples in ``.hypothesis/``), which is where new cases are found.

Marker ``numeric`` (numerically sensitive tests, which ``.ci/run`` repeats under a second
BLAS kernel): modules mark themselves with ``pytestmark``; the modules listed in
``NUMERIC_MODULES`` are marked here instead.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

#: Modules whose every test is ``numeric``, marked here rather than in the module: the loop
#: fits and their polish, the realisations, the bounds' scale defaults and the fit warnings.
NUMERIC_MODULES = frozenset({
    "test_loop_fit.py", "test_time_polish.py", "test_realize.py", "test_scale_defaults.py",
    "test_input_limits.py",
})

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("ci")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in NUMERIC_MODULES:
            item.add_marker(pytest.mark.numeric)
