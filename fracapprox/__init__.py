"""fracapprox: exact fractional-order control, made usable with ordinary tools.

Exact fractional transfer functions (:class:`FracTF`, the Laplace variable
:data:`s`), the partial cancellation of non-minimum-phase zeros of
Merrikh-Bayat and Bayat (:func:`canceller`, :func:`partial_cancel`), exact
stability and margins, exact time responses, integer-order approximations
and their realisation in python-control.
"""

# Public names, one line per module, layer by layer (bottom to top). Modules live in the
# layer folders (see docs/architecture.md); what is public is decided here. The names are
# imported on first use (PEP 562, as numpy and scipy load their submodules): ``import
# fracapprox`` and ``fracapprox --version`` do not pay for numpy, scipy, python-control and
# cvxpy (4 s) until a name is used. Only the version and the exceptions load at once.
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

#: (module relative to this package, the public names it provides here).
_LAZY = (
    # exact/
    (".exact", ("plants",)),
    (".exact._exponent", ("exponent",)),
    (".exact._fracpoly", ("FracPoly",)),
    (".exact._fractf", ("FracTF", "FrequencyResponse", "delay", "frac", "s")),
    (".exact._cancellation", ("canceller", "nmp_zeros", "partial_cancel", "q_factor")),
    (".exact._controllers", ("fopid", "pid")),
    (".exact._interconnect", ("feedback", "series")),
    (".exact._matignon", ("Stability", "is_stable", "poles", "stability")),
    (".exact._loop_margins", ("Crossing", "Margins", "margins")),
    # responses/
    (".responses._timeresp", ("TimeResponse", "impulse", "response", "step")),
    (".responses._characteristics", ("peak_effort", "step_info")),
    (".responses._loop", ("ClosedLoop", "ClosedLoopResponse", "closed_loop")),
    # approx/
    (".approx", ("Approximation", "ApproximationError", "oustaloup", "refined_oustaloup")),
    (".approx._statespace", ("ss_from_pole_residue",)),
    # realize/
    (".realize._reduction", ("ReducedModel", "reduce")),
    (".realize._controller", ("ControllerRealization", "DerivativeFilterWarning",
                              "realize_controller", "to_ss")),
    (".realize._sampling", ("SamplingWarning", "discretize")),
    (".realize._sections", ("to_sos",)),
    (".realize._files", ("load", "save")),
    (".realize._ccode", ("export_c",)),
    # validation/
    (".validation._comparison", ("Comparison", "compare")),
    (".validation._order", ("OrderChoice", "choose_order")),
    # tuning/
    (".tuning._executor", ("sweep",)),
    (".tuning._candidates", ("Design", "InfeasibleDesignWarning")),
    (".tuning._evaluator", ("evaluate_design", "paper_design")),
    (".tuning._search", ("design",)),
    (".tuning._perturbation", ("RobustnessCase", "perturb_mode", "robustness")),
    # --- names added by later work register here (one line each) ---
    (".responses._forced", ("forced_response",)),
    (".responses._loop_inputs", ("LoopResponse", "gang_of_four")),
    (".exact._pole_cancellation", ("pole_canceller",)),
    (".exact._cancellation", ("rhp_poles",)),
    (".approx._result", ("LoopFitError",)),
    (".loopfit", ("FitProgress", "LoopErrorBound", "LoopFit", "approximate", "fit_in_loop")),
    (".validation._step_bound", ("step_error_bound",)),
    (".exact._frequency_data", ("frd",)),
    (".validation._plots", ("bode_plot",)),
    (".realize._discrete_error", ("DiscretizationError", "PrecisionError")),
    (".exact._delay", ("DelayLoop", "LoopTransfer")),
    (".exact._delay_roots", ("DelayStability",)),
)
#: public name -> its module.
_WHERE = {name: mod for mod, names in _LAZY for name in names}
#: The layer packages, attributes of the package as after ``import fracapprox.exact``.
_SUBPACKAGES = ("exact", "responses", "approx", "realize", "loopfit", "validation", "tuning",
                "cli")

__all__ = sorted(["__version__", *(n for n, x in list(globals().items())
                                    if isinstance(x, type) and issubclass(x, Exception)),
                  *_WHERE])


def __getattr__(name: str):
    """A public name, imported on first use (then a plain attribute); the layer packages;
    0.1.0 module names (``fa.invlap``, ``fa.timeresp``, ...) as aliases of their new homes."""
    import importlib

    if name in _WHERE:
        module = importlib.import_module(_WHERE[name], __name__)
        try:
            value = getattr(module, name)
        except AttributeError:  # a submodule not imported by its package (fa.plants)
            value = importlib.import_module(f"{_WHERE[name]}.{name}", __name__)
        globals()[name] = value
        return value
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    from ._compat import OLD_MODULES, old_module

    if name in OLD_MODULES:
        return old_module(name)
    raise AttributeError(f"module 'fracapprox' has no attribute {name!r}")


def __dir__():
    from ._compat import OLD_MODULES

    return sorted(set(globals()) | set(_WHERE) | set(_SUBPACKAGES) | set(OLD_MODULES))
