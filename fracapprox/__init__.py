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
from .exact._fracpoly import FracPoly
from .exact._fractf import FracTF, FrequencyResponse, delay, frac, s
from .exact._cancellation import canceller, nmp_zeros, partial_cancel, q_factor
from .exact._controllers import fopid, pid
from .exact._interconnect import feedback, series
from .exact._matignon import Stability, is_stable, poles, stability
from .exact._loop_margins import Crossing, Margins, margins
# responses/
from .responses._timeresp import TimeResponse, impulse, response, step
from .responses._characteristics import peak_effort, step_info
from .responses._loop import ClosedLoop, ClosedLoopResponse, closed_loop
# approx/
from .approx import Approximation, ApproximationError, oustaloup, refined_oustaloup
from .approx._statespace import ss_from_pole_residue
# realize/
from .realize._reduction import ReducedModel, reduce
from .realize._controller import (
    ControllerRealization,
    DerivativeFilterWarning,
    realize_controller,
    to_ss,
)
from .realize._sampling import SamplingWarning, discretize
from .realize._sections import to_sos
from .realize._files import load, save
from .realize._ccode import export_c
# validation/
from .validation._comparison import Comparison, compare
from .validation._order import OrderChoice, choose_order
# tuning/
from .tuning._executor import sweep
from .tuning._candidates import Design, InfeasibleDesignWarning
from .tuning._evaluator import evaluate_design, paper_design
from .tuning._search import design
from .tuning._perturbation import RobustnessCase, perturb_mode, robustness

# --- names added by later work register here (one import line each) ---
from .responses._forced import forced_response
from .responses._loop_inputs import LoopResponse, gang_of_four
from .exact._pole_cancellation import pole_canceller
from .exact._cancellation import rhp_poles
from .approx._result import LoopFitError
from .loopfit import FitProgress, LoopErrorBound, LoopFit, approximate, fit_in_loop
from .validation._step_bound import step_error_bound
from .exact._frequency_data import frd
from .validation._plots import bode_plot
from .exact._delay import DelayLoop, LoopTransfer
from .exact._delay_roots import DelayStability


def __getattr__(name: str):
    """0.1.0 module names (``fa.invlap``, ``fa.timeresp``, ...) as aliases of their new homes."""
    from ._compat import OLD_MODULES, old_module

    if name in OLD_MODULES:
        return old_module(name)
    raise AttributeError(f"module 'fracapprox' has no attribute {name!r}")


def __dir__():
    from ._compat import OLD_MODULES

    return sorted(set(globals()) | set(OLD_MODULES))
