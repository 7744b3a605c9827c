"""The approximated loop: its simulation, its certified bound, the loop-weighted fit and its
polish.

Between ``realize/`` and ``validation/``: it uses the band-fit core of ``approx/`` (pole
bases, vector fitting, results), the exact responses of ``responses/`` and the state-space
forms; ``validation/`` (``compare``, ``choose_order``, ``step_error_bound``) uses it through
the names below.

* :func:`fit_in_loop` (:mod:`._entry`): the public entry point, a frozen :class:`LoopFit`;
* :mod:`._loop_fit`: the frequency-domain rounds and the choice of the polished model;
* :mod:`._loop_convex`: the residue second-order-cone programme (minimum phase, stable);
* :mod:`._loop_weight`: the exact loop's data and the certified bound
  (:class:`LoopErrorBound`), with :mod:`._step_split` and :mod:`._log_quadrature`
  (:mod:`._delay_u_bound`: the control effort's bound with a dead time in ``G``);
* :mod:`._time_polish`, :mod:`._polish_problem`, :mod:`._polish_jacobian`: the time-domain
  polish;
* :mod:`._loop_sim`: the approximated loop in state space and its step responses;
* :mod:`._delay_sim`: the approximated loop with a dead time, kept exact (no Pade model);
* :mod:`._u_window`: the default window over which ``u`` is judged;
* :mod:`._loop_args`: the checked arguments.
"""

from ._delay_sim import DelayedApproximatedLoop, delayed_approximated_loop
from ._entry import (
    LOOP_OPTION_NAMES,
    FitProgress,
    LoopFit,
    approximate,
    fit_in_loop,
    fit_in_loop_options,
)
from ._log_quadrature import LogIntegral
from ._loop_sim import ApproximatedLoop, approximated_loop, step_on_grid
from ._loop_weight import (
    DEFAULT_U_T_MIN,
    LoopData,
    LoopErrorBound,
    crossover_frequency,
    loop_error_bound,
)
from ._u_window import (
    U_T_MIN_CROSSOVER,
    U_T_MIN_FRACTION,
    default_u_t_min,
    highest_crossover,
    loop_frequency,
    u_window_start,
)

__all__ = ["fit_in_loop", "LoopFit", "FitProgress", "approximate", "LOOP_OPTION_NAMES",
           "fit_in_loop_options", "LogIntegral",
           "ApproximatedLoop", "DelayedApproximatedLoop", "delayed_approximated_loop",
           "approximated_loop", "step_on_grid", "DEFAULT_U_T_MIN", "LoopData",
           "LoopErrorBound", "crossover_frequency", "loop_error_bound", "U_T_MIN_CROSSOVER",
           "U_T_MIN_FRACTION", "default_u_t_min", "highest_crossover", "loop_frequency",
           "u_window_start"]
