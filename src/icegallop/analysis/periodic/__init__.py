"""Periodic orbits of the full nonlinear model: shooting, Floquet multipliers, continuation.

The limit cycles are those of exactly the model that
:func:`~icegallop.analysis.timedomain.simulate` integrates — the same structure, force law,
damping of the static state and time integrator — on any model (a span with or without
spacers, a sectional model):

* :mod:`~icegallop.analysis.periodic.flows`: the flow over one period and its derivatives
  (the trapezoidal Newmark map of a mesh, DOP853 for a model of a few DoF);
* :mod:`~icegallop.analysis.periodic.shooting`: Newton's method on the shooting equations;
* :mod:`~icegallop.analysis.periodic.orbits`: an orbit as a result;
* :mod:`~icegallop.analysis.periodic.search`: starting guesses, :func:`periodic_orbit` and
  :func:`periodic_orbits`;
* :mod:`~icegallop.analysis.periodic.floquet`: the Floquet multipliers, and along a
  prescribed cycle (:func:`cycle_floquet`, the energy method's verdicts);
* :mod:`~icegallop.analysis.periodic.continuation`: Hopf points and branches in wind speed
  (:func:`orbit_branches`) with their folds and bifurcations;
* :mod:`~icegallop.analysis.periodic.dissipation`: the damping's work over an orbit.
"""

from icegallop.analysis.periodic.continuation import (
    Bifurcation,
    Branch,
    BranchPoint,
    BranchResult,
    ContinuationSettings,
    HopfPoint,
    follow_orbit,
    hopf_points,
    merge_branches,
    orbit_branches,
)
from icegallop.analysis.periodic.dissipation import Dissipation, orbit_dissipation
from icegallop.analysis.periodic.floquet import CycleMultipliers, cycle_floquet
from icegallop.analysis.periodic.orbits import PeriodicOrbit
from icegallop.analysis.periodic.search import OrbitsResult, periodic_orbit, periodic_orbits
from icegallop.analysis.periodic.shooting import OrbitSettings

__all__ = ["Bifurcation", "Branch", "BranchPoint", "BranchResult", "ContinuationSettings",
           "CycleMultipliers", "Dissipation", "HopfPoint", "OrbitSettings", "OrbitsResult",
           "PeriodicOrbit", "cycle_floquet", "follow_orbit", "hopf_points", "merge_branches",
           "orbit_branches",
           "orbit_dissipation", "periodic_orbit", "periodic_orbits"]
