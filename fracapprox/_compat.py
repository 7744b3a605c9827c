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
    "choose": ("validation.order",),
    "closedloop": ("responses.loop",),
    "controllers": ("exact.controllers",),
    "discrete": ("realize.sampling",),
    "export": ("realize.sections", "realize.files", "realize.ccode"),
    "fracpoly": ("exact.fracpoly",),
    "fractf": ("exact.fractf",),
    "improper": ("approx.improper_factors", "realize.controller"),
    "interconnect": ("exact.interconnect",),
    "invlap": ("responses.contours", "responses.pole_subtraction"),
    "objectives": ("tuning.objectives",),
    "stepinfo": ("responses.characteristics",),
    "timeresp": ("responses.timeresp", "responses.integer_order"),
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
