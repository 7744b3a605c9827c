"""fracapprox: exact fractional-order control, made usable with ordinary tools.

Exact fractional transfer functions (:class:`FracTF`, the Laplace variable
:data:`s`), the partial cancellation of non-minimum-phase zeros of
Merrikh-Bayat and Bayat (:func:`canceller`, :func:`partial_cancel`), exact
stability and margins, exact time responses, integer-order approximations
and their realisation in python-control.
"""

from . import plants
from ._exponent import exponent
from .canceller import canceller, nmp_zeros, partial_cancel, q_factor
from .controllers import fopid, pid
from .exceptions import (
    AccuracyWarning,
    ExponentError,
    FracApproxError,
    ImproperSystemError,
    NotIntegerOrderError,
    UnstableFitWarning,
    UnstableSystemError,
    UnsupportedZeroError,
)
from .fracpoly import FracPoly
from .fractf import FracTF, FrequencyResponse, frac, s
from .interconnect import feedback, series

# --- modules added by later work register here (one import line each) ---
from .stability import Stability, is_stable, poles, stability
from .margins import Crossing, Margins, margins
from .timeresp import TimeResponse, impulse, response, step
from .stepinfo import peak_effort, step_info
from .closedloop import ClosedLoop, ClosedLoopResponse, closed_loop
from .approx import Approximation, ApproximationError, approximate, oustaloup, refined_oustaloup
from .realize import ReducedModel, reduce, ss_from_pole_residue
from .improper import ControllerRealization, DerivativeFilterWarning, realize_controller, to_ss
from .discrete import SamplingWarning, discretize
from .export import export_c, load, save, to_sos
from .compare import Comparison, compare
from .choose import OrderChoice, choose_order
from .exceptions import ZeroDenominatorError
from .sweep import sweep
from .design import Design, InfeasibleDesignWarning, design, evaluate_design, paper_design
from .robustness import RobustnessCase, perturb_mode, robustness

__version__ = "0.1.0"
