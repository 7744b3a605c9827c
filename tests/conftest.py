"""Test configuration.

Under CI (``CI=true``) hypothesis runs derandomized: the same examples every run, so a
submission's verdict does not depend on the draw. Locally the draws stay random (and
hypothesis keeps failing examples in ``.hypothesis/``), which is where new cases are found.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("ci")
