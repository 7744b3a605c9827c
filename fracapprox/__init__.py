"""fracapprox: exact fractional-order control, made usable with ordinary tools.

Exact fractional transfer functions (:class:`FracTF`, the Laplace variable
:data:`s`), the partial cancellation of non-minimum-phase zeros of
Merrikh-Bayat and Bayat (:func:`canceller`, :func:`partial_cancel`), exact
stability and margins, exact time responses, integer-order approximations
and their realisation in python-control.
"""

# Public names, one line per module, layer by layer (bottom to top). Modules live in the
# layer folders (see docs/architecture.md); what is public is decided here.
from ._version import __version__
from .exceptions import (
    AccuracyWarning,
    NonMinimumPhaseFitWarning,
    ExponentError,
    FracApproxError,
    ImproperSystemError,
    NotIntegerOrderError,
    UnstableFitWarning,
    UnstableSystemError,
    UnsupportedZeroError,
    ZeroDenominatorError,
)
# exact/
from .exact import plants
from .exact._exponent import exponent
from .exact.fracpoly import FracPoly
from .exact.fractf import FracTF, FrequencyResponse, frac, s
from .exact.cancellation import canceller, nmp_zeros, partial_cancel, q_factor
from .exact.controllers import fopid, pid
from .exact.interconnect import feedback, series
from .exact.matignon import Stability, is_stable, poles, stability
from .exact.loop_margins import Crossing, Margins, margins
# responses/
from .responses.timeresp import TimeResponse, impulse, response, step
from .responses.characteristics import peak_effort, step_info
from .responses.loop import ClosedLoop, ClosedLoopResponse, closed_loop
# approx/
from .approx import Approximation, ApproximationError, oustaloup, refined_oustaloup
from .approx.statespace import ss_from_pole_residue
# realize/
from .realize.reduction import ReducedModel, reduce
from .realize.controller import (
    ControllerRealization,
    DerivativeFilterWarning,
    realize_controller,
    to_ss,
)
from .realize.sampling import SamplingWarning, discretize
from .realize.sections import to_sos
from .realize.files import load, save
from .realize.ccode import export_c
# validation/
from .validation.comparison import Comparison, compare
from .validation.order import OrderChoice, choose_order
# tuning/
from .tuning.executor import sweep
from .tuning.candidates import Design, InfeasibleDesignWarning
from .tuning.evaluator import evaluate_design, paper_design
from .tuning.search import design
from .tuning.perturbation import RobustnessCase, perturb_mode, robustness

# --- names added by later work register here (one import line each) ---
from .responses.forced import forced_response
from .responses.loop_inputs import LoopResponse, gang_of_four
from .exact.pole_cancellation import pole_canceller
from .exact.cancellation import rhp_poles
from .approx.result import LoopFitError
from .loopfit import FitProgress, LoopErrorBound, LoopFit, approximate, fit_in_loop
from .validation.step_bound import step_error_bound
from .exact.frequency_data import frd
from .validation.plots import bode_plot


def __getattr__(name: str):
    """0.1.0 module names (``fa.invlap``, ``fa.timeresp``, ...) as aliases of their new homes."""
    from ._compat import OLD_MODULES, old_module

    if name in OLD_MODULES:
        return old_module(name)
    raise AttributeError(f"module 'fracapprox' has no attribute {name!r}")


def __dir__():
    from ._compat import OLD_MODULES

    return sorted(set(globals()) | set(OLD_MODULES))
