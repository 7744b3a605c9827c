"""Integer-order approximation of fractional transfer functions.

- :func:`oustaloup`, :func:`refined_oustaloup`: closed-form filters for ``s^alpha``;
- :func:`approximate`: whole-function fits (``"lsq"``, ``"minimax"``, ``"optimal"``)
  and the peers' term-wise Oustaloup baseline;
- :class:`Approximation`: the result, with its error and conversions to python-control.
"""

from ._api import METHODS, approximate
from ._oustaloup_filters import oustaloup, refined_oustaloup
from ._result import ZPK, Approximation, ApproximationError

__all__ = ["approximate", "METHODS", "oustaloup", "refined_oustaloup", "Approximation",
           "ApproximationError", "ZPK"]
