"""reut: elastic structures under nonconservative loads, starting with the Reut column.

Implements Bigoni & Misseroni (2020), J. Mech. Phys. Solids 134, 103741. Everything is SI;
``P > 0`` is a compressive load.

The public names are loaded on first use (PEP 562), so that ``import reut`` and the command
line start without importing numpy, scipy and numba first (and a Ctrl-C while starting is an
ordinary interrupt, not a traceback from the middle of an import).
"""

from __future__ import annotations

import importlib
import sys
import types

__version__ = "0.1.0"

#: Each public name and the module that defines it.
_SOURCES: dict[str, str] = {
    "formulas": "",  # the paper's closed forms, as a namespace (a module of its own)
    "Chain": "chain",
    "PARAMETERS": "column", "Column": "column", "preset_citation": "column",
    "preset_names": "column",
    "RodLoads": "continuum", "rod_chain": "continuum", "rod_critical_loads": "continuum",
    "Geometry": "dynamics", "geometry": "dynamics",
    "ConvergenceError": "errors", "IntegrationError": "errors", "ParameterError": "errors",
    "LightDampingError": "errors", "FitRejectedError": "errors",
    "NoFlutterError": "errors", "SingularMassError": "errors",
    "ReutError": "errors", "WorkerError": "errors", "UnknownKeyError": "errors",
    "MEASUREMENTS": "experiment", "IntervalCheck": "experiment", "Measurement": "experiment",
    "check_measurements": "experiment",
    "FrictionReut": "friction",
    "REGIMES": "linear", "CharacteristicPolynomial": "linear", "CriticalLoads": "linear",
    "Eigen": "linear", "RouthHurwitz": "linear", "Transition": "linear",
    "characteristic_polynomial": "linear", "critical_loads": "linear",
    "damping_matrix": "linear", "eig": "linear", "load_matrix": "linear",
    "mass_matrix": "linear", "quasistatic_loads": "linear", "routh_hurwitz": "linear",
    "state_matrix": "linear", "stiffness_matrix": "linear",
    "LOADS": "loads", "AnyLoad": "loads", "Contact": "loads", "Dead": "loads", "Load": "loads",
    "Reut": "loads", "Ziegler": "loads", "load_class": "loads",
    "ParadoxCurve": "paradox", "flutter_load": "paradox", "limit_flutter_load": "paradox",
    "ziegler_paradox": "paradox",
    "reproduce": "report",
    "Trajectory": "results", "classify_outcome": "results",
    "simulate": "simulate",
    "sweep": "sweep",
    "stick_force": "stickslip",
    "StabilityMap": "stability", "stability_map": "stability",
}

__all__ = sorted(_SOURCES)


def __getattr__(name: str):
    module = _SOURCES.get(name)
    if module is None:
        raise AttributeError(f"module 'reut' has no attribute {name!r}")
    if module == "":
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # loaded once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SOURCES))


class _Package(types.ModuleType):
    """The package's module type: a submodule named like a public function (``reut.simulate``,
    the module of :func:`simulate`) does not replace the function when it is imported (the
    import system sets the parent's attribute; with the names loaded on first use that would
    depend on the order of imports). The submodule stays in ``sys.modules``."""

    def __setattr__(self, name, value):
        if _SOURCES.get(name) and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
