"""Time-domain nonlinear simulation of galloping (the CRIEPI method, paper §2.1, Table 1).

:func:`simulate` starts from the static equilibrium in the mean wind plus a small, seeded
perturbation (a random combination of the model's galloping modes — the structural modes
below its cut-off, 1 Hz for a span — scaled so that no sub-conductor moves by more than
``perturbation``), and integrates the full nonlinear model with the time integrator the
model names (:mod:`icegallop.analysis.integration`): Newmark's method with Newton–Raphson
iterations for a finite-element mesh (:mod:`icegallop.integrators.newmark`), or DOP853 for a
model of a few DoF (a sectional model; its step is adaptive and ``dt`` only sets the
output's default). A Newmark step that does not converge is retried with the step halved, up
to ``max_halvings`` times, and otherwise raises :class:`~icegallop.errors.ConvergenceError`
naming the time, the residual and the iterations.

Statistics are taken over the **settled tail**: the last ``tail`` fraction of the record
(default 25 %, i.e. the last 200 s of the 800 s of Table 1). Means are relative to the
no-wind equilibrium, like the static results; peak-to-peak is max − min over the tail;
the dominant frequency is the peak of the Hann-windowed spectrum of the tail, refined by
parabolic interpolation (of the component the model reads it from: a span's vertical
motion, a section's dominant DoF). ``settled`` says whether the peak-to-peak of the tail's
two halves agree within 5 %.

**Wind.** The force law gets the mean wind of the line's profile and yaw at every node
(:meth:`~icegallop.aero.qst.Aerodynamics.normal_wind`). In turbulence (a
``[wind.turbulence]`` with a non-zero intensity, or ``simulate(..., turbulence=I)``) the
field is synthesised once per run (:func:`~icegallop.aero.wind.synthesize`, float32 tables
every 0.05 s) and the compiled stepper looks up, before the Newton iteration of every step,
the normal wind ``cos(yaw) (U(h) + u)`` and the vertical gust ``w`` of every node at the
step's time; they enter the relative wind of the force law, ``(U_n − ṗ_y, w − ṗ_z)``. The
run still starts from the static equilibrium in the mean wind. The wind at the stations is
part of the output.
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import json
import math
import time as _time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from icegallop import interrupt
from icegallop import progress as _progress
from icegallop.aero.wind import (
    WindField,
    is_turbulent,
    normal_wind_into,
    sample_field,
    synthesize,
    vertical_wind_into,
    with_turbulence,
)
from icegallop.analysis.integration import (
    OdeSystem,
    initial_acceleration,
    mesh_system,
    station_arrays,
)
from icegallop.analysis.loads import (
    LoadHistory,
    LoadRecord,
    has_loads,
    load_statistics,
    recorder_for,
)
from icegallop.analysis.modal import modal_analysis
from icegallop.analysis.static import solve_wind_state
from icegallop.conventions import rotation_deg_from_theta_x
from icegallop.errors import CaseError, ConvergenceError, PlausibilityWarning
from icegallop.integrators import newmark
from icegallop.integrators.loads import record_loads
from icegallop.io.atomic import write_netcdf_atomic
from icegallop.io.datasets import unit_of
from icegallop.models import Model, as_model
from icegallop.results import Diagnostics, Result

COMPONENTS = ("vertical", "horizontal", "rotation")


def _check_perturbation(p: float) -> None:
    """Refuse a start beyond any galloping amplitude; warn of an unusually large one
    (the bounds of :mod:`icegallop.bounds`)."""
    from icegallop import bounds

    if p > bounds.MAX_PERTURBATION:
        raise CaseError("simulation.perturbation",
                        f"{p:g} m is a start far beyond any galloping (a peak-to-peak of "
                        f"about the sag, 10 to 15 m, at most; icegallop takes up to "
                        f"{bounds.MAX_PERTURBATION:g} m): the perturbation is a small kick, "
                        f"0.02 m by default; in mm? {p:g} mm = {p / 1000:g} m")
    if p > bounds.UNUSUAL_PERTURBATION:
        warnings.warn(f"simulation.perturbation: {p:g} m is an unusually large start (the "
                      "default kick is 0.02 m): the run starts far from the static state",
                      PlausibilityWarning, stacklevel=4)


@dataclass(frozen=True)
class SimulationSettings:
    """Settings of a time-domain run (defaults: Table 1 of the paper).

    Parameters
    ----------
    duration : float
        Simulated time [s].
    dt : float
        Solver time step [s].
    output_dt : float, optional
        Station output interval [s], a whole multiple of ``dt``. Default: the multiple of
        ``dt`` nearest to 0.05 s (Table 1), at least ``dt``.
    snapshot_dt : float, optional
        Interval of whole-span snapshots [s], a whole multiple of ``output_dt``. Default:
        the multiple of ``output_dt`` nearest to 1 s.
    perturbation : float
        Largest displacement of a sub-conductor in the initial perturbation (bundle
        translation plus the twist times the bundle radius) [m].
    seed : int
        Seed of the perturbation's random modal mix.
    scheme : {"newmark", "hht"}
        Trapezoidal Newmark (``β = 1/4, γ = 1/2``) or HHT-α.
    hht_alpha : float
        Numerical damping of HHT-α, in [0, 1/3].
    tail : float
        Fraction of the record used for the statistics.
    residual_tol : float
        Residual tolerance, relative to :attr:`Structure.force_scale` (the weight of the
        bundle at one node plus 1e-4 of the largest tension: 0.34 N for the benchmark; an
        order of magnitude stricter than the common 0.5 % of the average force).
        Tightening it to 1e-5 changes the benchmark's amplitudes by < 1e-5.
    increment_tol : float
        Increment tolerance [m, rad].
    max_iterations : int
        Newton iterations per step.
    slow_iterations : int, optional
        The iteration of a step at which the iteration matrix is refactored at the current
        iterate. Default (None): 4 for the block-tridiagonal equivalent model; 6 for a
        mesh whose sub-conductors move between spacers, whose refactorisation costs about
        six Newton iterations (in a 40 s galloping window of the 8-spacer benchmark at
        20 m/s a step takes 4.3 iterations and 0.07 refactorisations with 6, 3.45 and 0.40
        with 4, about 20 % more work; docs/model.md, "Speed").
    max_halvings : int
        Times a failed step may be halved.
    predictor : int
        Number of past steps the Newton predictor extrapolates (a polynomial of degree
        ``predictor − 1``; 1 is the constant-acceleration predictor). A better first guess
        only saves iterations: the convergence criteria are the same.
    """

    duration: float = 800.0
    dt: float = 0.001
    output_dt: float | None = None
    snapshot_dt: float | None = None
    perturbation: float = 0.02
    seed: int = 0
    scheme: str = "newmark"
    hht_alpha: float = 0.05
    tail: float = 0.25
    residual_tol: float = 1e-3
    increment_tol: float = 1e-6
    max_iterations: int = 12
    slow_iterations: int | None = None
    max_halvings: int = 6
    predictor: int = 6

    def __post_init__(self) -> None:
        for key, default, base in (("dt", None, None), ("output_dt", 0.05, "dt"),
                                   ("snapshot_dt", 1.0, "output_dt"), ("duration", None, None)):
            v = getattr(self, key)
            if v is None and default is not None:
                step = getattr(self, base)
                v = step * max(1, round(default / step))
                object.__setattr__(self, key, v)
            if isinstance(v, bool) or not (isinstance(v, int | float) and math.isfinite(v)
                                           and v > 0):
                raise CaseError(f"simulation.{key}", f"must be a positive number of seconds, "
                                                     f"got {v!r}")
            object.__setattr__(self, key, float(v))
        if isinstance(self.perturbation, bool) or not self.perturbation >= 0:
            raise CaseError("simulation.perturbation", "must not be negative")
        _check_perturbation(self.perturbation)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer) or \
                self.seed < 0:
            raise CaseError("simulation.seed", f"must be a whole number >= 0, got {self.seed!r}")
        if self.scheme not in ("newmark", "hht"):
            raise CaseError("simulation.scheme", f"must be 'newmark' or 'hht', got "
                                                 f"{self.scheme!r}")
        if not 0.0 <= self.hht_alpha <= 1.0 / 3.0:
            raise CaseError("simulation.hht_alpha", "must be in [0, 1/3]")
        if self.slow_iterations is not None and (
                isinstance(self.slow_iterations, bool)
                or not isinstance(self.slow_iterations, int | np.integer)
                or self.slow_iterations < 1):
            raise CaseError("simulation.slow_iterations",
                            f"must be a whole number >= 1, got {self.slow_iterations!r}")
        if not 1 <= self.predictor <= 6:
            raise CaseError("simulation.predictor", "must be between 1 and 6 past steps")
        if not 0.0 < self.tail <= 1.0:
            raise CaseError("simulation.tail", "must be in (0, 1]")
        for key, base, name in (("output_dt", self.dt, "dt"),
                                ("snapshot_dt", self.output_dt, "output_dt")):
            ratio = getattr(self, key) / base
            if abs(ratio - round(ratio)) > 1e-6 * ratio or round(ratio) < 1:
                raise CaseError(f"simulation.{key}",
                                f"{getattr(self, key):g} s is not a whole multiple of "
                                f"{name} = {base:g} s")
        steps = self.duration / self.dt
        if abs(steps - round(steps)) > 1e-9 * steps:
            lo, hi = math.floor(steps) * self.dt, math.ceil(steps) * self.dt
            raise CaseError("simulation.duration",
                            f"{self.duration:g} s is not a whole number of steps of "
                            f"{self.dt:g} s ({steps:.6g}); use {lo:.10g} or {hi:.10g} s")
        if self.duration < self.output_dt * 4:
            raise CaseError("simulation.duration", f"{self.duration:g} s must cover at least "
                                                   f"4 output steps of {self.output_dt:g} s")

    @property
    def steps(self) -> int:
        """Number of solver steps."""
        return round(self.duration / self.dt)

    @property
    def output_every(self) -> int:
        """Solver steps per station output."""
        return round(self.output_dt / self.dt)

    @property
    def snapshot_every(self) -> int:
        """Solver steps per whole-span snapshot."""
        return round(self.snapshot_dt / self.dt)

    @property
    def newmark_coefficients(self) -> tuple[float, float, float]:
        """``(β, γ, α)``."""
        if self.scheme == "hht":
            a = self.hht_alpha
            return (1.0 + a) ** 2 / 4.0, 0.5 + a, a
        return 0.25, 0.5, 0.0


@dataclass(frozen=True, eq=False)
class SimulationResult(Result):
    """A time-domain run.

    Attributes
    ----------
    case : str
    wind : float
        Reference (mean) wind speed [m/s].
    settings : SimulationSettings
    time : ndarray, shape (m,)
        Output times [s] (0 is the perturbed start).
    histories : dict
        ``{station: {"vertical": (m,) [m], "horizontal": (m,) [m], "rotation": (m,)
        [deg]}}``, relative to the no-wind equilibrium.
    snapshot_time : ndarray, shape (k,)
    snapshots : ndarray, shape (k, n, 6)
        Whole-span states [m, rad] relative to the no-wind equilibrium.
    snapshot_velocities : ndarray, shape (k, n, 6)
        Their rates [m/s, rad/s].
    static_state : ndarray, shape (n, 6)
        The static equilibrium in the mean wind.
    model : Model
        The model integrated.
    mass : BlockTri or BlockBand
        The (constant) mass matrix of the run.
    stats : dict
        Cost counters: steps, newton_iterations, residual_evaluations, refactorisations,
        halved_steps, wall_time_s.
    case_text : str
        The case file of the line (TOML).
    settling : dict
        When the run has not settled: the growth (or decay) rate of the least stable mode
        of the stability analysis at this wind, its time constant and the duration the run
        needs (``growth_rate_per_s``, ``time_constant_s``, ``needed_duration_s``,
        ``advice``); empty when settled.
    wind_histories : dict
        ``{station: {"normal": (m,), "vertical": (m,)}}``: the wind normal to the span and
        the vertical wind [m/s] the force law got at the station at every output time
        (interpolated between the nodes as the motion is).
    turbulence : dict
        The turbulence of the run (``intensity``, ``vertical_intensity``, ``length_scale``,
        ``vertical_length_scale``, ``coherence_decay``, ``spectrum``, ``seed``; or
        ``{"field": "given"}``); empty in a steady wind.
    load_record : LoadRecord or None
        What the run recorded of its loads: :attr:`loads` turns it into the tensions and
        support reactions at every output time.
    envelope : dict
        ``{"vertical", "horizontal", "rotation"}``: the peak-to-peak over the tail at every
        drawn section along the line (recorded at every output step), each (s,) [m, deg].
    """

    case: str
    wind: float
    settings: SimulationSettings
    time: np.ndarray
    histories: dict[str, dict[str, np.ndarray]]
    snapshot_time: np.ndarray
    snapshots: np.ndarray
    snapshot_velocities: np.ndarray
    static_state: np.ndarray
    model: Model = field(repr=False)
    mass: object = field(repr=False, default=None)
    stats: dict = field(default_factory=dict)
    case_text: str = ""
    settling: dict = field(default_factory=dict)
    wind_histories: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    turbulence: dict = field(default_factory=dict)
    load_record: LoadRecord | None = field(repr=False, default=None)
    envelope: dict[str, np.ndarray] = field(repr=False, default_factory=dict)

    @property
    def span_max(self) -> dict[str, float]:
        """The largest peak-to-peak of the tail along the line and where it is (the
        antinode): ``{component}_ptp_{unit}`` and ``{component}_at_m`` (:meth:`Model.span_max
        <icegallop.models.base.Model.span_max>`); empty for a run without an envelope."""
        return self.model.span_max(self.envelope) if self.envelope else {}

    @cached_property
    def loads(self) -> LoadHistory | None:
        """Tensions at the supports and stations and the support reactions at every
        output time (:class:`~icegallop.analysis.loads.LoadHistory`); None for a run that
        recorded none."""
        return None if self.load_record is None else self.load_record.history()

    def load_summary(self) -> dict:
        """Tensions and support reactions over the settled tail (``mean``, ``min``,
        ``max``, ``ptp`` [N]): ``{"tensions": ..., "reactions": ...}`` of
        :meth:`LoadHistory.summary <icegallop.analysis.loads.LoadHistory.summary>`
        (empty dicts for a run that recorded none)."""
        if self.loads is None:
            return {"tensions": {}, "reactions": {}}
        return self.loads.summary(self.tail_mask())

    @property
    def structure(self):
        """The form-found span (a span model's)."""
        return self.model.structure

    def energy(self) -> np.ndarray:
        """Kinetic plus potential (strain and gravity) energy at every snapshot [J]."""
        kinetic = np.array([0.5 * np.sum(v * self.mass.matvec(v))
                            for v in self.snapshot_velocities])
        potential = np.array([self.model.energy(u) for u in self.snapshots])
        return kinetic + potential

    def tail_mask(self) -> np.ndarray:
        """Output samples of the settled tail."""
        t0 = self.time[-1] - self.settings.tail * (self.time[-1] - self.time[0])
        return self.time >= t0 - 1e-9

    def summary(self) -> dict[str, dict]:
        """Statistics of the settled tail at every station.

        Per station: ``{vertical,horizontal,rotation}_{ptp,mean}_{m,deg}`` over the whole
        tail, the mean and standard deviation of the wind there over the tail
        (``{normal,vertical}_wind_{mean,std}_m_s``), the dominant ``frequency_hz``,
        ``settled`` and ``windows``.

        ``settled`` is the test of a steady oscillation: for every component, the
        peak-to-peak of the first and of the second half of the tail agree within 5 % (a
        component smaller than 1e-6 counts as settled). ``windows`` describes how the motion
        wanders when it has not settled: the tail cut into successive windows of about
        ten periods (at least four windows), with the median, smallest and largest
        peak-to-peak of each component over them and ``spread = (max − min)/median``; for a
        settled limit cycle the spread is small and the median is the whole-tail value.
        """
        mask = self.tail_mask()
        out = {}
        t = self.time[mask]
        dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
        for name, h in self.histories.items():
            d: dict = {}
            main = self.model.dominant_component({c: np.ptp(h[c][mask]) for c in COMPONENTS})
            freq = dominant_frequency(t, h[main][mask])
            stats, settled, windows = tail_statistics(
                t, {comp: h[comp][mask] for comp in COMPONENTS},
                freq if np.isfinite(freq) else 1.0 / dt)
            d.update(stats)
            for comp, x in self.wind_histories.get(name, {}).items():
                d[f"{comp}_wind_mean_m_s"] = float(x[mask].mean())
                d[f"{comp}_wind_std_m_s"] = float(x[mask].std())
            d["frequency_hz"] = freq
            d["settled"] = settled
            d["windows"] = windows
            out[name] = d
        return out

    @property
    def settled(self) -> bool:
        """Every station's motion has settled (see :meth:`summary`)."""
        return all(d["settled"] for d in self.summary().values())

    @property
    def diagnostics(self) -> Diagnostics:
        """Converged (a run that does not converge raises), settling, cost counters."""
        if self.settled:
            message = "settled at every station"
        else:
            message = "not settled: " + (self.settling.get("advice") or
                                         "the peak-to-peak still changes over the tail")
        return Diagnostics(True, message, {**self.stats, "settled": self.settled})

    def to_dict(self) -> dict:
        """JSON-ready content: statistics per station, settling, cost counters, settings."""
        return {"case": self.case, "model": self.model.kind, "wind_m_s": self.wind,
                "duration_s": self.settings.duration,
                "dt_s": self.settings.dt, "turbulence": self.turbulence or None,
                "stations": self.summary(), "span_max": self.span_max,
                **self.load_summary(),
                "settled": self.settled, "settling": self.settling, **self.stats,
                "settings": dataclasses.asdict(self.settings),
                "diagnostics": self.diagnostics.to_dict()}

    def to_xarray(self):
        """The run as an :class:`xarray.Dataset` (see :meth:`to_dataset`)."""
        return self.to_dataset()

    def to_dataset(self):
        """The run as an :class:`xarray.Dataset` (attributes: case, settings, version)."""
        import xarray as xr

        from icegallop import __version__
        from icegallop.conventions import DOF_NAMES

        names = list(self.histories)
        units = {"vertical": "m", "horizontal": "m", "rotation": "deg"}
        data = {}
        for comp in COMPONENTS:
            data[comp] = (("station", "time"),
                          np.array([self.histories[s][comp] for s in names]),
                          {"units": units[comp], "long_name": f"{comp} motion of the bundle "
                                                              "centre from the no-wind state"})
        for comp, what in (("normal", "normal to the span"), ("vertical", "vertical")):
            if all(comp in self.wind_histories.get(s, {}) for s in names):
                data[f"{comp}_wind"] = (("station", "time"),
                                        np.array([self.wind_histories[s][comp] for s in names]),
                                        {"units": "m/s", "long_name": f"wind {what} at the "
                                                                      "station"})
        summ = self.summary()
        for key, value in next(iter(summ.values())).items():
            if key == "windows":  # vertical_ptp_m -> vertical_ptp_window_median_m, ...
                for comp in (k for k, v in value.items() if isinstance(v, dict)):
                    base, unit = comp.rsplit("_", 1)
                    for stat in ("median", "min", "max", "spread"):
                        name = f"{base}_window_{stat}" + ("" if stat == "spread" else f"_{unit}")
                        data[name] = (("station",),
                                      np.array([summ[s]["windows"][comp][stat] for s in names]),
                                      {"units": "1" if stat == "spread" else unit_of(comp)})
                continue
            data[key] = (("station",), np.array([summ[s][key] for s in names]),
                         {"units": unit_of(key)})
        coords_loads: dict = {}
        if self.loads is not None:
            load_vars, coords_loads = self.loads.dataset_variables()
            data.update(load_vars)
            data.update(load_statistics(self.load_summary(), self.model))
        coords_env: dict = {}
        if self.envelope:
            for comp in COMPONENTS:
                data[f"envelope_{comp}"] = (("section",), self.envelope[comp],
                                            {"units": units[comp], "long_name": f"{comp} "
                                             "peak-to-peak of the tail along the line"})
            for key, value in self.span_max.items():
                data[f"span_max_{key}"] = ((), value, {"units": unit_of(key)})
            coords_env = {"section_x": ("section", self.model.x - self.model.x[0],
                                        {"units": "m"})}
        data["snapshot"] = (("snapshot_time", "x", "dof"), self.snapshots,
                            {"units": "m (ux, uy, uz), rad (rx, ry, rz)"})
        data["snapshot_velocity"] = (("snapshot_time", "x", "dof"), self.snapshot_velocities,
                                     {"units": "m/s, rad/s"})
        data["static_state"] = (("x", "dof"), self.static_state,
                                {"units": "m (ux, uy, uz), rad (rx, ry, rz)",
                                 "long_name": "static equilibrium in the mean wind"})
        ds = xr.Dataset(
            data,
            coords={"time": ("time", self.time, {"units": "s"}),
                    "station": names,
                    "station_x": ("station", [self.model.station(n).position for n in names],
                                  {"units": "m"}),
                    "snapshot_time": ("snapshot_time", self.snapshot_time, {"units": "s"}),
                    "x": ("x", self.model.X[:, 0], {"units": "m"}),
                    "dof": list(DOF_NAMES), **coords_loads, **coords_env},
            attrs={"title": f"icegallop time-domain simulation of {self.case}",
                   "case": self.case_text, "model": self.model.kind, "wind_m_s": self.wind,
                   "settings": json.dumps(dataclasses.asdict(self.settings)),
                   "stats": json.dumps(self.stats), "settling": json.dumps(self.settling),
                   "turbulence": json.dumps(self.turbulence),
                   "icegallop_version": __version__,
                   "conventions": "x along span, y downwind, z up; rotation positive nose up"})
        return ds

    def save(self, path: str | Path) -> Path:
        """Write the run to netCDF atomically (temporary file, then rename)."""
        return write_netcdf_atomic(self.to_dataset(), path)

    def plot(self):
        """Time histories, midspan orbit and envelope along the span."""
        from icegallop.plot.timedomain import plot_simulation

        return plot_simulation(self)


def tail_statistics(t: np.ndarray, components: dict[str, np.ndarray], frequency_hz: float
                    ) -> tuple[dict, bool, dict]:
    """Statistics of a record's tail (see :meth:`SimulationResult.summary`).

    Parameters
    ----------
    t : ndarray, shape (s,)
        Sample times of the tail [s], evenly spaced.
    components : dict of str to ndarray, shape (s,)
        ``vertical``, ``horizontal`` [m] and ``rotation`` [deg] over the tail.
    frequency_hz : float
        Dominant frequency [Hz]: the windows span about ten of its periods.

    Returns
    -------
    stats : dict
        ``{comp}_ptp_{unit}`` and ``{comp}_mean_{unit}`` of every component.
    settled : bool
        The peak-to-peak of the two halves agree within 5 % for every component (a
        component below 1e-6 counts as settled).
    windows : dict
        ``count``, ``length_s`` and per ``{comp}_ptp_{unit}`` the ``median``, ``min``,
        ``max`` and ``spread`` of the peak-to-peak over the windows.
    """
    unit = {"vertical": "m", "horizontal": "m", "rotation": "deg"}
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    edges = _window_edges(len(t), dt, frequency_hz)
    windows: dict = {"count": len(edges) - 1,
                     "length_s": float((edges[1] - edges[0]) * dt) if len(t) > 1 else 0.0}
    stats: dict = {}
    settled = True
    for comp, x in components.items():
        key = f"{comp}_ptp_{unit[comp]}"
        stats[key] = float(x.max() - x.min())
        stats[f"{comp}_mean_{unit[comp]}"] = float(x.mean())
        half = len(x) // 2
        p1, p2 = np.ptp(x[:half]), np.ptp(x[half:])
        if max(p1, p2) > 1e-6 and abs(p1 - p2) > 0.05 * max(p1, p2):
            settled = False
        w = np.array([np.ptp(x[a:b]) for a, b in itertools.pairwise(edges)])
        med = float(np.median(w))
        windows[key] = {"median": med, "min": float(w.min()), "max": float(w.max()),
                        "spread": float((w.max() - w.min()) / med) if med > 0 else 0.0}
    return stats, settled, windows


def _window_edges(n: int, dt: float, frequency_hz: float, periods: int = 10,
                  minimum: int = 4) -> np.ndarray:
    """Sample indices cutting ``n`` samples into windows of about ``periods`` periods.

    At least ``minimum`` windows (shorter ones when the record is short); the last window
    takes the remainder.
    """
    if not np.isfinite(frequency_hz) or frequency_hz <= 0:
        count = minimum
    else:
        count = max(minimum, int(n * dt * frequency_hz / periods))
    count = max(1, min(count, n // 2))
    return np.linspace(0, n, count + 1).round().astype(int)


def dominant_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Frequency [Hz] of the largest spectral peak of a uniformly sampled signal."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    if len(x) < 8 or not np.any(x):
        return float("nan")
    dt = float(t[1] - t[0])
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    k = int(np.argmax(spec[1:]) + 1)
    if 1 <= k < len(spec) - 1 and spec[k - 1] > 0 and spec[k + 1] > 0:
        a, b, c = np.log(spec[k - 1]), np.log(spec[k]), np.log(spec[k + 1])
        shift = 0.5 * (a - c) / (a - 2 * b + c)
    else:
        shift = 0.0
    return float((k + shift) / (len(x) * dt))


def _perturbation(model: Model, state: np.ndarray, settings: SimulationSettings):
    """A seeded random mix of the model's galloping modes about ``state`` whose largest
    sub-conductor displacement is ``settings.perturbation``."""
    if settings.perturbation == 0.0:
        return model.zeros()
    modes = modal_analysis(model, count=40, state=state)
    low = modes.shapes[modes.frequency_hz < model.modal_cutoff_hz]
    rng = np.random.default_rng(settings.seed)
    mix = np.tensordot(rng.standard_normal(len(low)), low, axes=1)
    return mix * (settings.perturbation / model.largest_displacement(mix))


def simulate(line, wind: float, settings: SimulationSettings | None = None, *,
             turbulence: float | None = None, wind_seed: int | None = None,
             field: WindField | None = None, progress: bool | Callable = False,
             initial=None, structural_damping: bool = True, aerodynamics: bool = True,
             structure=None, estimate_settling: bool = True) -> SimulationResult:
    """Integrate the nonlinear model in time in the line's wind.

    The mean wind has the line's profile and yaw; in turbulence (the case's
    ``[wind.turbulence]`` with a non-zero intensity, or ``turbulence``) a field is
    synthesised for the run and the stepper applies it at every node and step (see the
    module notes).

    Parameters
    ----------
    line : Line, SectionLine or Model
    wind : float
        Reference wind speed [m/s] (the mean; at ``wind.reference_height`` for a profile).
    settings : SimulationSettings, optional
    turbulence : float, optional
        Override the longitudinal turbulence intensity ``σ_u / U`` [-], 0 to 0.5
        (:func:`~icegallop.aero.wind.with_turbulence`: a case without
        ``[wind.turbulence]`` gets Kaimal spectra, ``L_u`` = 150 m, ``c`` = 10 and
        ``σ_w = σ_u / 2``; 0 is the steady mean wind).
    wind_seed : int, optional
        Override the seed of the turbulent field (default: the case's
        ``[wind.turbulence] seed``).
    field : WindField, optional
        Use this field instead of synthesising one (its mean and fluctuations at the nodes
        of the model; the start is still the static state in the mean wind of the line).
    progress : bool or callable
        Show the progress (a bar on a terminal, a log line every few seconds otherwise)
        where the program has not set up :mod:`icegallop.progress` itself; the run reports
        to it in any case. A function is called instead after every simulated second as
        ``progress(time_s, duration_s, times, histories)`` with the output samples recorded
        since its previous call (``times`` [s] and ``histories`` shaped like
        :attr:`SimulationResult.histories`), e.g. to draw the run live (a model integrated
        by DOP853 calls it once, at the end).
    initial : (u, v) or mapping, optional
        Start from this displacement [m, rad] and velocity instead of the perturbed static
        state (both shape (n, 6), relative to the no-wind equilibrium); or a mapping of the
        model's named DoF to displacements from the static state, at rest
        (:meth:`~icegallop.models.base.Model.displacement`: a section's ``heave``, ``sway``
        [m] and ``twist`` [deg, nose up]).
    structural_damping, aerodynamics : bool
        Switch the structural damping or the aerodynamic forces off (verification runs).
    structure : Structure, optional
        Reuse a built structure (a span's).
    estimate_settling : bool
        When a run in a steady wind has not settled, estimate from the stability analysis
        how long it would need (:func:`settling_estimate`; about a second for the
        benchmark).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ConvergenceError
        When a step does not converge even with the step halved ``max_halvings`` times
        (its ``partial`` attribute then holds the run up to the last output before it,
        when there is one), or when more than :data:`MAX_HALVED_SHARE` of the steps need
        halving (the step is too large for the motion: no partial run is kept, its steps
        were not sound). A state gone to NaN or infinity
        fails its step the same way: the compiled kernels never index out of their
        tables, whatever the state.
    CaseError
        For a bad speed, turbulence override or field.
    """
    from icegallop.aero.wind import check_speed

    s = settings or SimulationSettings()
    wind = check_speed(wind)
    base = as_model(line, structure)
    turbulent = with_turbulence(base.line.wind, turbulence, wind_seed)
    model = base if turbulent == base.line.wind else as_model(
        dataclasses.replace(base.line, wind=turbulent), getattr(base, "structure", None))
    if model.integrator == "ode" and (is_turbulent(model.line.wind) or field is not None):
        raise CaseError("turbulence", f"does not apply to a {model.kind}: its integrator "
                                      "(DOP853) runs in a steady wind")
    if field is not None and field.n_nodes != model.n_nodes:
        raise CaseError("field", f"has {field.n_nodes} nodes, the model {model.n_nodes}")
    if field is None and aerodynamics and is_turbulent(model.line.wind):
        field = synthesize(model.line.wind, wind, model.X, s.duration)
    arrays = field.arrays() if field is not None and aerodynamics else None
    if aerodynamics:
        static = solve_wind_state(model, wind)[0] if wind > 0 else model.zeros()
    else:
        static = model.zeros()
    u, v = _initial(model, static, s, initial)
    run = _run_ode if model.integrator == "ode" else _run_newmark
    label = f"simulate {model.name} @ {wind:g} m/s"
    if arrays is not None and model.line.wind.turbulence is not None:
        label += f", I_u = {model.line.wind.turbulence.intensity:g}"
    shown = contextlib.nullcontext()
    report = progress if callable(progress) else None
    if progress and report is None and not _progress.configured():
        shown = _progress.display("auto")

    def result(out: dict) -> SimulationResult:
        return _result(model, wind, s, static, out, arrays, field)

    try:
        with shown, _progress.task(label, total=s.duration, unit="s") as bar:
            out = run(model, wind, s, static, u, v, arrays, bar=bar, report=report,
                      structural_damping=structural_damping, aerodynamics=aerodynamics)
    except ConvergenceError as exc:
        partial = getattr(exc, "partial_run", None)
        if partial is not None:
            try:
                exc.partial = result(partial)
            except CaseError:  # too short a record for the statistics
                pass
        raise
    res = result(out)
    if res.settled:
        return res
    if arrays is not None:
        advice = ("the response to turbulence is random: the peak-to-peak of one record "
                  "depends on its seed and length; compare an ensemble of seeds (icegallop "
                  "sweep --seeds)")
        return dataclasses.replace(res, settling={"advice": advice})
    if estimate_settling and aerodynamics and wind > 0:
        res = dataclasses.replace(res, settling=settling_estimate(model, res))
    return res


def _initial(model: Model, static: np.ndarray, s: SimulationSettings, initial):
    """The start of a run: the perturbed static state at rest, or ``initial``."""
    # a linear shape added to a state opens the pins of spacer-damper arms at second
    # order in its arm rotations: the model's Newton update closes them
    if initial is None:
        u, v = model.newton_update(static, _perturbation(model, static, s)), model.zeros()
    elif isinstance(initial, Mapping):
        u, v = model.newton_update(static, model.displacement(initial)), model.zeros()
    else:
        u, v = (np.array(x, dtype=float) for x in initial)
        for name, x in (("displacements", u), ("velocities", v)):
            if x.shape != static.shape:
                raise CaseError("initial", f"{name} must have shape {static.shape}, "
                                f"got {x.shape}")
            if not np.all(np.isfinite(x)):
                raise CaseError("initial", f"{name} hold non-finite values")
    u[~model.free] = 0.0
    v[~model.free] = 0.0
    return u, v


#: the default :attr:`SimulationSettings.slow_iterations` of the block-tridiagonal model
SLOW_ITERATIONS = 4
#: ... and of a banded mesh (sub-conductors between spacers)
SLOW_ITERATIONS_BANDED = 6


def _run_newmark(model: Model, wind: float, s: SimulationSettings, static: np.ndarray,
                 u: np.ndarray, v: np.ndarray, arrays, *, bar: _progress.Task,
                 report: Callable | None, structural_damping: bool,
                 aerodynamics: bool) -> dict:
    """A run with the compiled Newmark / HHT-α stepper (see the module notes), reporting
    the simulated time to ``bar`` and the new samples to ``report``."""
    kernel, ops, M = mesh_system(model, wind, static, structural_damping=structural_damping,
                                 aerodynamics=aerodynamics)
    free = model.free

    def set_wind(t: float) -> None:
        """The wind of time ``t`` into the model (in turbulence)."""
        if arrays is not None:
            normal_wind_into(arrays, t, kernel.wind)
            vertical_wind_into(arrays, t, kernel.wind_w)

    set_wind(0.0)
    a, rprev = initial_acceleration(u, v, kernel, ops, M, free)
    # the stepper works on flat views of the state: C-contiguous arrays
    u, v, a = (np.ascontiguousarray(x) for x in (u, v, a))
    beta, gamma, alpha_h = s.newmark_coefficients
    tol_r = s.residual_tol * model.force_scale
    names, st_nodes, st_w = station_arrays(model, sections=True)
    n_out = s.steps // s.output_every
    hist = np.zeros((n_out + 1, st_nodes.shape[0], 3))  # the stations, then the sections
    newmark._record(u, st_nodes, st_w, hist, 0)
    n_snap = s.steps // s.snapshot_every
    snaps = np.zeros((n_snap + 1, model.n_nodes, 6))
    snaps_v = np.zeros_like(snaps)
    snaps[0] = u
    snaps_v[0] = v
    loads = recorder_for(model, n_out + 1)
    record_loads(model.mesh, u, v, a, loads, 0)
    stats = np.array([0, 0, 1, 1, 0], dtype=np.int64)

    slow = s.slow_iterations
    if slow is None:
        slow = SLOW_ITERATIONS_BANDED if ops.MB.shape[0] > 0 else SLOW_ITERATIONS

    def scheme(dt: float) -> newmark.Scheme:
        return newmark.Scheme(dt, beta, gamma, alpha_h, tol_r, s.increment_tol,
                              s.max_iterations, slow)

    def factors_for(dt: float, t: float):
        """The iteration matrix at the current state, with the wind of the next step."""
        set_wind(t + dt)
        c_k = 1.0 - alpha_h
        return newmark.iteration_factors(u, v, kernel, ops, c_k, c_k * gamma / (beta * dt),
                                         1.0 / (beta * dt * dt))

    past = np.zeros((s.predictor, model.n_nodes, 6))
    npast = np.zeros(1, dtype=np.int64)

    def advance(nsteps: int, dt: float, facs, record: bool, offset: int, hist_u, hist_n,
                t0: float):
        rec = newmark.Recorder(s.output_every if record else 0,
                               s.snapshot_every if record else 0, offset, st_nodes, st_w, hist,
                               snaps, snaps_v, loads)
        wind_args = () if arrays is None else (arrays, t0)  # the field and the start time
        return newmark.run_steps(nsteps, scheme(dt), kernel, ops, u, v, a, rprev, facs, rec,
                                 stats, hist_u, hist_n, *wind_args)

    deepest = [0]  # the most halvings a step has needed

    def substep(t: float, dt: float, level: int) -> bool:
        """Cover the step of size 2·dt from time ``t`` with two steps of dt (recursively)."""
        if level > s.max_halvings:
            return False
        deepest[0] = max(deepest[0], level)
        facs = factors_for(dt, t)
        for k in range(2):
            tk = t + k * dt
            done, _ = advance(1, dt, facs, False, 0, past[:1].copy(), np.zeros(1, np.int64), tk)
            if done == 0 and not substep(tk, 0.5 * dt, level + 1):
                return False
        return True

    def raw(step: int, halved: int, wall: float, duration: float) -> dict:
        """The run up to ``step``, as :func:`_result` reads it."""
        counters = {"steps": int(step), "newton_iterations": int(stats[0]),
                    "residual_evaluations": int(stats[4]), "refactorisations": int(stats[1]),
                    "halved_steps": halved, "wall_time_s": wall,
                    "real_time_factor": duration / wall if wall > 0 else float("inf")}
        return {"histories": hist[: int(stats[2])].copy(),
                "snapshots": snaps[: int(stats[3])].copy(),
                "snapshot_velocities": snaps_v[: int(stats[3])].copy(), "mass": M,
                "stats": counters, "wind": kernel.wind.copy(), "wind_w": kernel.wind_w.copy(),
                "duration": duration,
                "loads": (kernel, ops, loads) if has_loads(model) else None}

    def failure(step: int, halved: int, res: float) -> ConvergenceError:
        """The error of a step that converged with no halving, and the run up to it."""
        t = step * s.dt
        what = ("the Newton iteration ran to a non-finite state (NaN or infinity)"
                if not math.isfinite(res) else
                f"residual {res:.3g} N after {s.max_iterations} Newton iterations")
        err = ConvergenceError(
            f"time step at t = {t:.4f} s did not converge: {what}, and not with the step "
            f"halved {s.max_halvings} times either (to {s.dt / 2**s.max_halvings:.3g} s; wind "
            f"{wind:g} m/s, dt = {s.dt:g} s)", iterations=s.max_iterations, residual=res)
        # the run so far is sound (its steps converged): kept when it has an output record
        done = (step // s.output_every) * s.output_every
        if done * s.dt >= 4 * s.output_dt and stats[2] == done // s.output_every + 1:
            err.partial_run = raw(done, halved, _time.perf_counter() - t_wall, done * s.dt)
        return err

    facs = factors_for(s.dt, 0.0)
    t_wall = _time.perf_counter()
    chunk = max(1, min(s.steps, round(1.0 / s.dt)))
    step = 0
    halved = 0
    sent = 0  # output samples given to ``report``
    while step < s.steps:
        interrupt.check()
        n = min(chunk, s.steps - step)
        done, res = advance(n, s.dt, facs, True, step, past, npast, step * s.dt)
        step += done
        if done < n:
            if not substep(step * s.dt, 0.5 * s.dt, 1):
                raise failure(step, halved, res)
            halved += 1
            step += 1
            if step >= MIN_JUDGED_STEPS and _too_many(halved, step):
                raise _step_too_large(s, step, halved, deepest[0], wind)
            past[npast[0] % s.predictor] = u
            npast[0] += 1
            if step % s.output_every == 0:
                newmark._record(u, st_nodes, st_w, hist, stats[2])
                record_loads(model.mesh, u, v, a, loads, stats[2])
                stats[2] += 1
            if step % s.snapshot_every == 0:
                snaps[stats[3]] = u
                snaps_v[stats[3]] = v
                stats[3] += 1
            facs = factors_for(s.dt, step * s.dt)
        bar.set(step * s.dt)
        if report is not None:
            rows = int(stats[2])
            report(step * s.dt, s.duration, np.arange(sent, rows) * s.output_dt,
                   _histories(hist[sent:rows], names))
            sent = rows
    if _too_many(halved, step):  # a short run of few, mostly halved, steps
        raise _step_too_large(s, step, halved, deepest[0], wind)
    return raw(step, halved, _time.perf_counter() - t_wall, s.duration)


#: a run whose steps need halving this often has a step too large for its motion: more
#: than this share of the steps so far, once at least MAX_HALVED_STEPS were halved and
#: after MIN_JUDGED_STEPS steps. The benchmark at 20 m/s over 100 s: none at dt = 0.1 s;
#: up to 47 % at 0.2 s and 89 % at 0.5 s; at most 33 % (9 % at the end) at 40 ms with only
#: 3 Newton iterations per step, a run the halvings carry through within 0.5 % of the
#: plain one (tests/test_timedomain.py)
MAX_HALVED_SHARE = 0.4
MAX_HALVED_STEPS = 5
MIN_JUDGED_STEPS = 20


def _too_many(halved: int, steps: int) -> bool:
    return halved >= MAX_HALVED_STEPS and halved > MAX_HALVED_SHARE * steps


def _step_too_large(s: SimulationSettings, step: int, halved: int, deepest: int,
                    wind: float) -> ConvergenceError:
    """The error of a run whose steps keep failing at ``s.dt`` (see MAX_HALVED_SHARE)."""
    advice = s.dt / 2 ** (deepest + 1)  # a margin below the halved step that converged
    nice = 10.0 ** math.floor(math.log10(advice))
    for m in (5.0, 2.0, 1.0):
        if m * nice <= advice:
            nice *= m
            break
    return ConvergenceError(
        f"time step dt = {s.dt:g} s is too large for this motion: {halved} of the first "
        f"{step} steps did not converge in {s.max_iterations} Newton iterations and had to "
        f"be halved (down to {s.dt / 2**deepest:.3g} s; wind {wind:g} m/s); use --dt "
        f"{nice:g} or less (Table 1: 0.001 s)", iterations=s.max_iterations)


def _run_ode(model: Model, wind: float, s: SimulationSettings, static: np.ndarray,
             u: np.ndarray, v: np.ndarray, arrays, *, bar: _progress.Task,
             report: Callable | None, structural_damping: bool,
             aerodynamics: bool) -> dict:
    """A run with DOP853 on the model's first-order equations (:class:`OdeSystem`),
    relative tolerance :data:`ODE_RTOL`, sampled at the output and snapshot steps."""
    from scipy.integrate import solve_ivp

    system = OdeSystem(model, wind, static, structural_damping=structural_damping,
                       aerodynamics=aerodynamics)
    t0 = _time.perf_counter()
    x0 = system.pack(u, v)
    n = round(s.duration / s.output_dt)
    t_eval = np.linspace(0.0, n * s.output_dt, n + 1)
    t_end = float(t_eval[-1])
    calls = [0]

    def rhs(t, x):
        calls[0] += 1
        if calls[0] % 2000 == 0:
            interrupt.check()
            bar.set(min(t, t_end))
        return system.rhs(x)

    sol = solve_ivp(rhs, (0.0, t_end), x0, method="DOP853", t_eval=t_eval, rtol=ODE_RTOL,
                    atol=system.scales * ODE_RTOL, dense_output=True)
    if not sol.success:
        raise ConvergenceError(f"time integration of the {model.kind} at {wind:g} m/s "
                               f"failed: {sol.message}")
    states = [system.unpack(x) for x in sol.y.T]
    U = np.array([a for a, _ in states])
    V = np.array([b for _, b in states])
    names, st_nodes, st_w = station_arrays(model, sections=True)
    hist = np.zeros((len(states), st_nodes.shape[0], 3))  # the stations, then the sections
    for i in range(st_nodes.shape[0]):
        for c, d in enumerate((1, 2, 3)):
            hist[:, i, c] = U[:, st_nodes[i], d] @ st_w[i]
    n_snap = round(s.duration / s.snapshot_dt)
    snap = sol.sol(np.linspace(0.0, n_snap * s.snapshot_dt, n_snap + 1)).T
    snaps = np.array([system.unpack(x)[0] for x in snap])
    snaps_v = np.array([system.unpack(x)[1] for x in snap])
    wall = _time.perf_counter() - t0
    if report is not None:
        report(s.duration, s.duration, t_eval[:hist.shape[0]], _histories(hist, names))
    counters = {"steps": len(sol.sol.ts) - 1,
                "rhs_evaluations": int(sol.nfev), "wall_time_s": wall,
                "real_time_factor": s.duration / max(wall, 1e-9)}
    loads = None
    if has_loads(model):
        A = np.array([system.nodal(system.rhs(x)[system.k:]) for x in sol.y.T])
        kernel, ops, _ = mesh_system(model, wind, static,
                                     structural_damping=structural_damping,
                                     aerodynamics=aerodynamics)
        rec = recorder_for(model, U.shape[0])
        for i in range(U.shape[0]):
            record_loads(model.mesh, U[i], V[i], A[i], rec, i)
        loads = (kernel, ops, rec)
    return {"histories": hist, "snapshots": snaps, "snapshot_velocities": snaps_v,
            "mass": model.mass(static), "stats": counters, "wind": system.normal,
            "wind_w": np.zeros(model.n_nodes), "duration": s.duration,
            "loads": loads}


def _histories(hist: np.ndarray, names) -> dict[str, dict[str, np.ndarray]]:
    """Station histories ``(samples, stations, 3)`` (uy, uz, θx) as the result's dict."""
    return {name: {"horizontal": hist[:, i, 0], "vertical": hist[:, i, 1],
                   "rotation": rotation_deg_from_theta_x(hist[:, i, 2])}
            for i, name in enumerate(names)}


def _result(model: Model, wind: float, s: SimulationSettings, static: np.ndarray, out: dict,
            arrays, field: WindField | None) -> SimulationResult:
    """The result of a run from what the integrator returned (``out``; a partial run has a
    shorter ``duration`` than ``s``)."""
    names = [st.name for st in model.stations]
    hist = out["histories"]
    times = np.arange(hist.shape[0]) * s.output_dt
    histories = _histories(hist, names)
    settings = (s if out["duration"] == s.duration
                else dataclasses.replace(s, duration=out["duration"]))
    envelope = {}
    if hist.shape[1] > len(names) and times.size:
        tail = times >= times[-1] - settings.tail * (times[-1] - times[0]) - 1e-9
        sec = hist[tail, len(names):]
        envelope = {"horizontal": np.ptp(sec[..., 0], axis=0),
                    "vertical": np.ptp(sec[..., 1], axis=0),
                    "rotation": np.ptp(rotation_deg_from_theta_x(sec[..., 2]), axis=0)}
    return SimulationResult(case=model.name, wind=float(wind), settings=settings, time=times,
                            histories=histories,
                            snapshot_time=np.arange(out["snapshots"].shape[0]) * s.snapshot_dt,
                            snapshots=out["snapshots"],
                            snapshot_velocities=out["snapshot_velocities"],
                            static_state=static, model=model, mass=out["mass"],
                            stats=out["stats"], case_text=model.case_text(),
                            wind_histories=_station_wind(model, out["wind"], out["wind_w"],
                                                         arrays, times),
                            turbulence=_turbulence_record(model.line, arrays, field),
                            load_record=None if out["loads"] is None
                            else LoadRecord(model, *out["loads"], times, arrays),
                            envelope=envelope)


#: relative tolerance of DOP853 in the time domain (absolute: the state's scales times it)
ODE_RTOL = 1e-10


def _station_wind(model: Model, normal: np.ndarray, vertical: np.ndarray, arrays,
                  times: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
    """The normal and vertical wind at the stations at ``times``, as the stepper saw it:
    ``normal`` and ``vertical`` (n,) are the steady wind at the nodes, ``arrays`` the
    turbulent field (or None)."""
    n = normal.shape[0]
    if arrays is None:  # steady: the model's mean wind
        normal = np.broadcast_to(normal, (times.size, n))
        vertical = np.broadcast_to(vertical, (times.size, n))
    else:
        normal, vertical = np.empty((times.size, n)), np.empty((times.size, n))
        sample_field(arrays, np.ascontiguousarray(times, dtype=float), normal, vertical)
    return {s.name: {"normal": normal[:, s.nodes] @ s.weights,
                     "vertical": vertical[:, s.nodes] @ s.weights} for s in model.stations}


def _turbulence_record(line, arrays, field: WindField | None) -> dict:
    """What the result says of the run's turbulence (empty in a steady wind)."""
    if arrays is None:
        return {}
    t = line.wind.turbulence
    if t is None or field.seed != t.seed:
        return {"field": "given", "seed": field.seed}
    return {**dataclasses.asdict(t), "vertical_length_scale": t.vertical_scale
            if t.vertical_intensity is not None else None}


def settling_estimate(line, run: SimulationResult, structure=None) -> dict:
    """How long a run needs to settle, from the linear growth rate at its wind.

    The least stable complex mode of the stability analysis at the run's wind grows (or
    decays) as ``exp(σ t)``. A motion that starts at the perturbation ``a0`` and reaches
    a limit cycle of amplitude ``A`` grows for ``ln(A/a0)/σ``; near a supercritical Hopf
    point the amplitude then relaxes onto the cycle at the rate ``2σ``, so that the test of
    :meth:`SimulationResult.summary` (the two halves of the tail within 5 %) passes after
    a further ``ln(50)/(2σ)``. The statistics need that much time before the tail starts:
    ``needed_duration_s = (growth + relaxation)/(1 − tail)``. With several unstable modes
    the estimate is a lower bound: a motion that does not settle in a run of that length is
    not a limit cycle (see :mod:`icegallop.analysis.periodic`). A decaying motion
    (``σ < 0``) falls to 1 % of its start in ``ln(100)/|σ|``.

    Parameters
    ----------
    line : Line, SectionLine or Model
    run : SimulationResult
    structure : Structure, optional

    Returns
    -------
    dict
        ``growth_rate_per_s``, ``time_constant_s``, ``needed_duration_s``, ``advice``.
    """
    from icegallop.analysis.stability import growth_rates

    rates = growth_rates(as_model(line, structure), run.wind, run.static_state)
    sigma = float(rates.max())
    unstable = int(np.sum(rates > 0.0))
    tail = run.settings.tail
    out = {"growth_rate_per_s": sigma, "time_constant_s": 1.0 / abs(sigma) if sigma else None,
           "unstable_modes": unstable}
    if sigma > 0:
        summ = run.summary()
        a_end = max(d["vertical_ptp_m"] for d in summ.values()) / 2.0
        a0 = max(run.settings.perturbation, 1e-6)
        growth = max(0.0, math.log(max(a_end, a0) / a0)) / sigma
        relax = math.log(50.0) / (2.0 * sigma)
        need = (growth + relax) / (1.0 - tail) if tail < 1.0 else growth + relax
        out["needed_duration_s"] = need
        more = ("" if unstable <= 1 else
                f"; {unstable} modes are unstable, so this is a lower bound: a motion that "
                "does not settle in that time is no limit cycle (try icegallop orbits)")
        out["advice"] = (f"the least stable mode grows at {sigma:.3g} 1/s (time constant "
                         f"{1 / sigma:.0f} s); a run of about {need:.0f} s is needed for "
                         f"the last {100 * tail:g} % to be settled{more}")
    else:
        need = math.log(100.0) / abs(sigma) if sigma else float("inf")
        out["needed_duration_s"] = need
        out["advice"] = (f"every mode is damped (slowest decay {abs(sigma):.3g} 1/s): the "
                         f"motion is dying out and falls to 1 % of its start in {need:.0f} s")
    return out
