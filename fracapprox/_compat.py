"""Module names of release 0.1.0 (``fa.invlap``, ``fa.timeresp``, ...), kept as aliases.

0.1.0 had every module on one level; they now live in the layer folders. The
old names still resolve as attributes of the package (``fa.invlap.talbot``)
and warn once with the new location. Modules that were split are served as a
namespace of the new modules' public names.
"""

from __future__ import annotations

import importlib
import types
import warnings

__all__ = ["OLD_MODULES", "old_module"]

#: 0.1.0 module name -> the module(s) that now hold its contents.
OLD_MODULES = {
    "choose": ("validation._order",),
    "closedloop": ("responses._loop",),
    "controllers": ("exact._controllers",),
    "discrete": ("realize._sampling",),
    "export": ("realize._sections", "realize._files", "realize._ccode"),
    "fracpoly": ("exact._fracpoly",),
    "fractf": ("exact._fractf",),
    "improper": ("approx._improper_factors", "realize._controller"),
    "interconnect": ("exact._interconnect",),
    "invlap": ("responses._contours", "responses._pole_subtraction"),
    "objectives": ("tuning._objectives",),
    "stepinfo": ("responses._characteristics",),
    "timeresp": ("responses._timeresp", "responses._integer_order"),
}


def old_module(name: str) -> types.ModuleType:
    """The 0.1.0 module ``name`` as a module object (the new one, or a merged namespace)."""
    parts = [importlib.import_module(f"fracapprox.{m}") for m in OLD_MODULES[name]]
    new = ", ".join(f"fracapprox.{m}" for m in OLD_MODULES[name])
    warnings.warn(f"fracapprox.{name} is now {new}; the old name is kept as an alias",
                  DeprecationWarning, stacklevel=3)
    if len(parts) == 1:
        return parts[0]
    ns = types.ModuleType(f"fracapprox.{name}", f"0.1.0 alias of {new}")
    for mod in parts:
        for key in getattr(mod, "__all__", [k for k in vars(mod) if not k.startswith("__")]):
            setattr(ns, key, getattr(mod, key))
    return ns
