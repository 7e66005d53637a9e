"""icegallop: galloping of iced bundled overhead-line conductors.

The public API: load a line, then call analyses on it; every analysis runs on any model
(a span with or without spacers, a rigid sectional model: :mod:`icegallop.models`) and
returns a result object with the same face — ``to_dict()``, ``to_xarray()``, ``plot()``
and ``diagnostics`` (see :mod:`icegallop.results`).

>>> import icegallop as ig
>>> line = ig.load_case("benchmark")
>>> modes = ig.modal_analysis(line, count=12)
>>> stab = ig.stability(line, [12.0, 14.0, 16.0])
>>> run = ig.simulate(line, 20.0, ig.SimulationSettings(duration=200.0, dt=0.01))

The analyses are imported on first use, so ``import icegallop`` stays quick.
"""

from importlib import import_module

from icegallop.errors import CaseError, ConvergenceError, IcegallopError, TableError
from icegallop.io.case import builtin_cases, case_to_toml, load_case, parse_case
from icegallop.model import Air, Bundle, Conductor, Damping, Fem, Ice, Line, Span, Wind
from icegallop.results import Diagnostics, Result

#: public name -> module that defines it (imported when first used)
_LAZY = {
    "gravity_equilibrium": "icegallop.analysis.static",
    "GravityResult": "icegallop.analysis.static",
    "static_wind": "icegallop.analysis.static",
    "StaticWindResult": "icegallop.analysis.static",
    "modal_analysis": "icegallop.analysis.modal",
    "ModalResult": "icegallop.analysis.modal",
    "stability": "icegallop.analysis.stability",
    "StabilityResult": "icegallop.analysis.stability",
    "simulate": "icegallop.analysis.timedomain",
    "SimulationSettings": "icegallop.analysis.timedomain",
    "SimulationResult": "icegallop.analysis.timedomain",
    "energy_balance": "icegallop.analysis.energy",
    "EnergyResult": "icegallop.analysis.energy",
    "periodic_orbit": "icegallop.analysis.periodic",
    "periodic_orbits": "icegallop.analysis.periodic",
    "orbit_branches": "icegallop.analysis.periodic",
    "follow_orbit": "icegallop.analysis.periodic",
    "hopf_points": "icegallop.analysis.periodic",
    "cycle_floquet": "icegallop.analysis.periodic",
    "orbit_dissipation": "icegallop.analysis.periodic",
    "OrbitSettings": "icegallop.analysis.periodic",
    "ContinuationSettings": "icegallop.analysis.periodic",
    "PeriodicOrbit": "icegallop.analysis.periodic",
    "Rayleigh": "icegallop.models.damping",
    "fit_rayleigh": "icegallop.models.damping",
    "Model": "icegallop.models",
    "as_model": "icegallop.models",
    "Structure": "icegallop.fem.structure",
    "build_structure": "icegallop.fem.structure",
    "Sweep": "icegallop.study.sweep",
    "run_sweep": "icegallop.study.sweep",
    "run_benchmark": "icegallop.study.benchmark",
    "Section": "icegallop.model.section",
    "SectionLine": "icegallop.model.section",
    "modal_section": "icegallop.validation.modal_section",
}


def _version() -> str:
    """The installed package's version (its metadata read on first use, not at import)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("icegallop")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0"


def __getattr__(name: str):
    if name == "__version__":
        globals()[name] = value = _version()
        return value
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'icegallop' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | {"__version__"})


__all__ = [
    "Air", "Bundle", "CaseError", "Conductor", "ConvergenceError", "Damping", "Diagnostics",
    "Fem", "Ice", "IcegallopError", "Line", "Result", "Span", "TableError", "Wind",
    "__version__", "builtin_cases", "case_to_toml", "load_case", "parse_case", *_LAZY,
]
