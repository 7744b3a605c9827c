"""Test configuration.

Under CI (``CI=true``) hypothesis runs derandomized: the same examples every run, so a
submission's verdict does not depend on the draw. Locally the draws stay random (and
hypothesis keeps failing examples in ``.hypothesis/``), which is where new cases are found.

Marker ``numeric`` (numerically sensitive tests, which ``.ci/run`` repeats under a second
BLAS kernel): modules mark themselves with ``pytestmark``; the modules listed in
``NUMERIC_MODULES`` are marked here instead.

Order under xdist: ``make test`` hands whole modules to the two workers (``--dist loadfile
--no-loadscope-reorder``, so a module's fixtures are computed once) in the order collected
here: the most expensive modules first (``COSTLIEST_FIRST``), then the rest in the usual
order, so that no long module is left for the end while the other worker idles.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

#: Modules whose every test is ``numeric``, marked here rather than in the module: the loop
#: fits and their polish (and its Jacobian), the realisations, the bounds' scale defaults, the
#: fit warnings, the pole-residue form of zpk models and forced responses on offset grids.
NUMERIC_MODULES = frozenset({
    "test_loop_fit.py", "test_time_polish.py", "test_realize.py", "test_scale_defaults.py",
    "test_input_limits.py", "test_polish_jacobian.py", "test_fit_accuracy_warning.py",
    "test_pole_residue_accuracy.py", "test_offset_grid.py",
    # dead time: the certified bounds, the series/root-residue hand-over and root counts
    "test_delay_fit.py", "test_delay_handover.py", "test_delay_compare.py",
    "test_delay_cut_poles.py",
})

#: Modules by their CPU time, largest first (seconds on one core, measured on the 2-core
#: development machine); modules not listed take under 10 s and follow in the usual order.
COSTLIEST_FIRST = (
    "test_loop_fit.py",  # 78
    # dead time: 1-2 min each in wall time of a -n 2 run on the loaded machine (not timed
    # alone on one core; placed here so that neither worker is left with them at the end)
    "test_delay_design.py",
    "test_delay_fit.py",
    "test_delay_compare.py",
    "test_time_polish.py",  # 72
    "test_cli.py",  # 57 (the demo: 48)
    "test_notebooks.py",  # 51
    "test_design.py",  # 24
    "test_stability.py",  # 17
    "test_timeresp.py",  # 16
    "test_readme.py",  # 14
    "test_sweep.py",  # 14
    "test_octave.py",  # 13 with GNU Octave installed (its runs included), 7 without
    "test_closedloop.py",  # 11
    "test_compare.py",  # 11
)

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("ci")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in NUMERIC_MODULES:
            item.add_marker(pytest.mark.numeric)
    if os.environ.get("PYTEST_XDIST_WORKER"):  # every worker sorts alike: same collection
        rank = {name: i for i, name in enumerate(COSTLIEST_FIRST)}
        items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable
