"""The approximated loop: its simulation, its certified bound, the loop-weighted fit and its
polish.

Between ``realize/`` and ``validation/``: it uses the band-fit core of ``approx/`` (pole
bases, vector fitting, results), the exact responses of ``responses/`` and the state-space
forms; ``validation/`` (``compare``, ``choose_order``, ``step_error_bound``) uses it through
the names below.

* :func:`fit_in_loop` (:mod:`.entry`): the public entry point, a frozen :class:`LoopFit`;
* :mod:`.loop_fit`: the frequency-domain rounds and the choice of the polished model;
* :mod:`.loop_convex`: the residue second-order-cone programme (minimum phase, stable);
* :mod:`.loop_weight`: the exact loop's data and the certified bound
  (:class:`LoopErrorBound`), with :mod:`.step_split` and :mod:`.log_quadrature`;
* :mod:`.time_polish`, :mod:`.polish_problem`, :mod:`.polish_jacobian`: the time-domain
  polish;
* :mod:`.loop_sim`: the approximated loop in state space and its step responses;
* :mod:`.u_window`: the default window over which ``u`` is judged;
* :mod:`.loop_args`: the checked arguments.
"""

from .entry import (
    LOOP_OPTION_NAMES,
    FitProgress,
    LoopFit,
    approximate,
    fit_in_loop,
    fit_in_loop_options,
)
from .log_quadrature import LogIntegral
from .loop_sim import ApproximatedLoop, approximated_loop, step_on_grid
from .loop_weight import (
    DEFAULT_U_T_MIN,
    LoopData,
    LoopErrorBound,
    crossover_frequency,
    loop_error_bound,
)
from .u_window import (
    U_T_MIN_CROSSOVER,
    U_T_MIN_FRACTION,
    default_u_t_min,
    highest_crossover,
    loop_frequency,
    u_window_start,
)

__all__ = ["fit_in_loop", "LoopFit", "FitProgress", "approximate", "LOOP_OPTION_NAMES",
           "fit_in_loop_options", "LogIntegral",
           "ApproximatedLoop",
           "approximated_loop", "step_on_grid", "DEFAULT_U_T_MIN", "LoopData",
           "LoopErrorBound", "crossover_frequency", "loop_error_bound", "U_T_MIN_CROSSOVER",
           "U_T_MIN_FRACTION", "default_u_t_min", "highest_crossover", "loop_frequency",
           "u_window_start"]
