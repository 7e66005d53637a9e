"""Finding the periodic orbits of a model at one wind speed: starting guesses and shooting.

The limit cycles are those of exactly the model the time domain integrates — the same
structure, force law, damping of the static state and time integrator
(:mod:`~icegallop.analysis.periodic.flows`) — found by shooting
(:mod:`~icegallop.analysis.periodic.shooting`) from starting guesses:

``"time_domain"``
    The end of a time-domain run in the mean wind. A slowly growing motion (a lightly damped
    line just above its onset) may not have left the static state in the default run: the run
    is then continued for as long as the stability analysis's growth rate says it needs to
    grow to a cycle and settle (up to :data:`MAX_START_DURATION`), and a run that still stays
    at the static state falls back on the Hopf branch.
``"hopf"``
    The branch continued from the Hopf point of a mode (the first onset by default) up to
    the speed (:mod:`~icegallop.analysis.periodic.continuation`).
``"energy"``
    Every limit cycle of the energy method, ``x(t) = x_s + γ Re(φ e^{iωt})`` at ``t = 0``
    (a stable one with its second harmonic, at its corrected amplitude). On a lightly
    damped line such a guess may lie outside the basin of Newton's method — many Floquet
    multipliers crowd near 1, and a few per cent of error in the other modes is a large
    residual after one period — so when shooting fails from a stable cycle, a time-domain
    run from the guess relaxes it onto the attracting orbit first (:data:`RELAX_PERIODS`
    periods, continued while its peak-to-peak still changes), and shooting starts again
    from the run's end. Not when a ``"time_domain"`` start is among the starts of
    :func:`periodic_orbits`: that run has gone where a relaxing run goes (the attracting
    orbit, or a motion that does not settle), and a relaxation would repeat it at the
    cost of a long run per cycle.

:func:`periodic_orbits` tries several and keeps the distinct orbits, with the multipliers of
each (:mod:`~icegallop.analysis.periodic.floquet`) and what every failed start reached.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from icegallop.analysis.periodic.continuation import (
    BranchPoint,
    ContinuationSettings,
    hopf_solution,
)
from icegallop.analysis.periodic.orbits import (
    UNITS,
    Candidate,
    Guess,
    PeriodicOrbit,
    cycle_guess,
    make_orbit,
    same_orbit,
    solve_guess,
)
from icegallop.analysis.periodic.shooting import Context, OrbitSettings
from icegallop.errors import CaseError, ConvergenceError
from icegallop.models import Model, as_model
from icegallop.results import Diagnostics, Result

#: longest time-domain run a ``"time_domain"`` start continues to [s]
MAX_START_DURATION = 10000.0
#: a time-domain start is not tried when the least stable mode grows slower than this
#: e-folding time [s] (so close to its onset that the branch from the Hopf point is nearer)
SLOW_GROWTH = 2000.0
#: the step of a time-domain start's runs when it is not given [s] (the shooting refines
#: the end state with its own map)
START_DT = 0.02
#: the first run of a time-domain start when it is not given [s]
START_DURATION = 300.0
#: a time-domain start runs at least for the least stable mode to grow this many times
#: and its growth to slow down by 50 (``(ln GROWTH + ln 50 / 2) / σ``): a motion growing
#: by e in half an hour has not left the static state after the default run
GROWTH = 20.0
#: periods of the first relaxing run from an energy-method guess; it is continued in runs
#: as long while the peak-to-peak of its last ten periods differs from the ten before by
#: more than :data:`RELAX_CHANGE`, up to :data:`MAX_START_DURATION`
RELAX_PERIODS = 40
RELAX_CHANGE = 0.02


class StaysAtRest(ConvergenceError):
    """A time-domain start whose motion does not leave the static state."""


def _start_run(ctx: Context, wind: float, settings):
    """The time-domain run of a ``"time_domain"`` start: ``settings`` (default 300 s at
    Δt = :data:`START_DT`), continued while the motion still grows — when the stability
    analysis's least stable mode grows, in runs at least as long as all before and three
    time constants of that growth — until the peak-to-peak of its last ten periods has
    grown over the ten before by less than 10 %, or less than half the mode's linear growth
    where that is smaller (:func:`_growing`: the motion has reached its cycle, if not
    settled on it, and shooting does the rest), or until it has grown in one run and shrunk
    in the next (or the other way: a motion whose size fluctuates, which does not settle),
    or :data:`MAX_START_DURATION`.

    Returns
    -------
    run : SimulationResult
        The last run.
    total : float
        The simulated time [s].
    """
    from dataclasses import replace

    from icegallop.analysis.stability import growth_rates
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    model = ctx.model
    settings = settings or SimulationSettings(duration=START_DURATION, dt=START_DT)
    if not isinstance(settings, SimulationSettings):
        raise CaseError("simulation", "must be SimulationSettings or a SimulationResult")
    sigma = float(growth_rates(model, wind).max())
    if 0.0 < sigma < 1.0 / SLOW_GROWTH:
        raise StaysAtRest(f"the time domain would stay near the static state for "
                               f"thousands of seconds at {wind:g} m/s: its least stable mode "
                               f"grows by e in {1.0 / sigma:.0f} s")
    if sigma > 0:  # at least the time to grow GROWTH times and settle half-way (see module)
        need = (math.log(GROWTH) + 0.5 * math.log(50.0)) / sigma
        need = settings.dt * round(min(need, MAX_START_DURATION) / settings.dt)
        if need > settings.duration:
            settings = replace(settings, duration=need)
    # the orbit is one of the mean wind: the start runs without the case's turbulence
    res = simulate(model, wind, settings, turbulence=0.0, estimate_settling=False)
    total = settings.duration
    if res.settled:
        return res, total
    trend = 0  # the direction the motion's size changed in the last run: +1, −1
    while sigma > 0 and total < MAX_START_DURATION and (now := _growing(res, sigma)):
        if trend and now != trend:
            # it grew and then shrank (or the other way): its size fluctuates, as that of a
            # motion that does not settle does, rather than approaching a cycle; running on
            # (to 10 000 s) would only change which of its states the shooting starts from
            break
        trend = now
        more = min(max(total, 3.0 / sigma), MAX_START_DURATION - total)
        more = settings.dt * max(4, round(more / settings.dt))
        res = simulate(model, wind, replace(settings, duration=more),
                       initial=(res.snapshots[-1], res.snapshot_velocities[-1]),
                       turbulence=0.0, estimate_settling=False)
        total += more
    return res, total


def _ten_period_ratio(run) -> tuple[float, float]:
    """The peak-to-peak of a run's largest component over its last ten periods over that
    of the ten before (inf when the run is shorter than twenty periods, NaN when it has no
    dominant frequency), and the dominant frequency [Hz]."""
    from icegallop.analysis.timedomain import dominant_frequency

    h = run.histories
    name, comp = max(((s, c) for s in h for c in ("vertical", "horizontal")),
                     key=lambda sc: np.ptp(h[sc[0]][sc[1]]))
    x = h[name][comp]
    f = dominant_frequency(run.time, x)
    if not (math.isfinite(f) and f > 0):
        return math.nan, f
    n = round(10.0 / f / run.settings.output_dt)
    if 2 * n > x.size:
        return math.inf, f
    return float(np.ptp(x[-n:]) / max(np.ptp(x[-2 * n:-n]), 1e-300)), f


def _growing(run, sigma: float) -> int:
    """Whether a run's motion has not reached its cycle yet, with the least stable mode
    growing at ``sigma`` [1/s]: over its last ten periods the peak-to-peak grew by more
    than 10 %, or by more than half what that growth gives in ten periods when that is less
    (a slow growth just above the onset): +1 — or it still decays (the perturbation's other
    modes die out before the growing one shows): −1; 0 when it has reached it."""
    r, f = _ten_period_ratio(run)
    if not math.isfinite(f) or f <= 0:
        return 0
    tol = min(0.1, 0.5 * math.expm1(10.0 * max(sigma, 0.0) / f))
    return 1 if r > 1.0 + tol else -1 if r < 1.0 - tol else 0


def _changing(run, change: float) -> bool:
    """Whether a run's motion still changes by more than ``change`` over ten periods."""
    r, _ = _ten_period_ratio(run)
    return (math.isfinite(r) and abs(r - 1.0) > change) or r == math.inf


def _time_domain_guess(ctx: Context, wind: float, simulation) -> Guess:
    from icegallop.analysis.timedomain import SimulationResult

    if isinstance(simulation, SimulationResult):
        res, total = simulation, simulation.settings.duration
        if abs(res.wind - wind) > 1e-9 * max(1.0, wind):
            raise CaseError("start", f"the time-domain run is at {res.wind:g} m/s, the orbit "
                                     f"is wanted at {wind:g} m/s")
    else:
        res, total = _start_run(ctx, wind, simulation)
    asked = START_DURATION if simulation is None else simulation.settings.duration \
        if isinstance(simulation, SimulationResult) else simulation.duration
    label = "time_domain" if total <= asked + 1e-9 else f"time_domain ({total:g} s)"
    return _run_guess(ctx, wind, res, total, label)


def _run_guess(ctx: Context, wind: float, res, total: float, label: str) -> Guess:
    """The end state of a time-domain run and the dominant period of its tail."""
    from icegallop.analysis.timedomain import dominant_frequency

    u, v = res.snapshots[-1], res.snapshot_velocities[-1]
    static = ctx.static(wind)
    amp = float(np.abs((u - static)[ctx.model.free]).max())
    if amp < 1e-4 * min(ctx.model.length_scale, 1.0):
        raise StaysAtRest(f"the time-domain run at {wind:g} m/s stayed at the static "
                               f"state for {total:g} s (largest motion {amp:.2g} m): no cycle "
                               "to start from")
    mask = res.tail_mask()
    h = res.histories
    name = max(h, key=lambda s: max(np.ptp(h[s][c][mask]) for c in ("vertical", "horizontal")))
    comp = ctx.model.dominant_component({c: np.ptp(h[name][c][mask]) for c in UNITS})
    f = dominant_frequency(res.time[mask], h[name][comp][mask])
    if not (math.isfinite(f) and f > 0):
        raise ConvergenceError(f"no dominant frequency in the tail of the time-domain run at "
                               f"{wind:g} m/s to guess the period from")
    return Guess(u.copy(), v.copy(), 1.0 / f, label)


def _relaxed_guess(ctx: Context, wind: float, guess: Guess) -> Guess:
    """A time-domain run from ``guess`` until its motion stops changing (see the module)."""
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    duration = START_DT * max(4, round(RELAX_PERIODS * guess.period / START_DT))
    settings = SimulationSettings(duration=duration, dt=START_DT)
    u, v, total = guess.u, guess.v, 0.0
    while True:
        res = simulate(ctx.model, wind, settings, initial=(u, v), turbulence=0.0,
                       estimate_settling=False)
        total += duration
        if total >= MAX_START_DURATION or not _changing(res, RELAX_CHANGE):
            break
        u, v = res.snapshots[-1], res.snapshot_velocities[-1]
    return _run_guess(ctx, wind, res, total, f"{guess.label}, relaxed {total:g} s")


def _solve_relaxing(ctx: Context, wind: float, guess: Guess, relax: bool = True):
    """Shoot from ``guess``; from a relaxed guess when that fails and the guess allows it
    (and ``relax``).

    Returns
    -------
    sol : Solution
    label : str
        Where the orbit came from (the relaxed guess's label says for how long it ran).
    """
    try:
        return solve_guess(ctx, wind, guess), guess.label
    except ConvergenceError as exc:
        if not guess.relax:
            raise
        if not relax:
            raise ConvergenceError(f"{exc} (not relaxed in the time domain: the "
                                   "time_domain start has run the time domain to where the "
                                   "motion goes)", iterations=exc.iterations,
                                   residual=exc.residual) from None
        first = str(exc)
    try:
        relaxed = _relaxed_guess(ctx, wind, guess)
        return solve_guess(ctx, wind, relaxed), relaxed.label
    except ConvergenceError as exc:
        raise ConvergenceError(f"{first}; and after a time-domain run from it: {exc}",
                               iterations=exc.iterations, residual=exc.residual) from None


def _energy_guesses(ctx: Context, wind: float, label: str | None) -> list[Guess]:
    from icegallop.analysis.energy import energy_balance

    en = energy_balance(ctx.model, [wind], verdict=False)
    guesses = []
    for mode in en.modes:
        if label is not None and mode.label != label:
            continue
        for c in sorted(mode.all_cycles[0], key=lambda c: not c.amplitude_stable):
            kind = "" if c.amplitude_stable else " (amplitude-unstable cycle)"
            guesses.append(_energy_guess(en.cycle(mode.label, 0), c,
                                         f"energy:{mode.label}{kind}"))
    if not guesses:
        which = f"mode {label!r}" if label else "any mode"
        raise ConvergenceError(f"the energy method has no limit cycle of {which} at "
                               f"{wind:g} m/s to start from")
    return guesses


def _energy_guess(ce, cycle, label: str) -> Guess:
    """The start of an energy-method cycle: a stable one with its second harmonic, at the
    amplitude of the balance that dissipates it too (:meth:`~icegallop.analysis.energy.
    CycleEnergy.corrected`: within a few per cent of the orbit where the plain balance is 20 %
    off, on a lightly damped single conductor); an unstable one as it is."""
    if not cycle.amplitude_stable:
        return cycle_guess(ce, cycle.gamma, label)
    g = ce.corrected(cycle.gamma) or cycle.gamma
    X2, _ = ce.second_harmonic_response(g)
    guess = cycle_guess(ce, g, label)
    w2 = 2.0 * ce.omega  # x₂(0) = Re X₂, ẋ₂(0) = −2ω Im X₂
    return Guess(guess.u + X2.real, guess.v - w2 * X2.imag, guess.period, label, relax=True)


def _explicit_guess(ctx: Context, start) -> Guess:
    from icegallop.analysis.energy import CycleEnergy

    if isinstance(start, PeriodicOrbit):
        return Guess(start.state, start.velocity, start.period, "orbit", start.time.size - 1)
    if isinstance(start, BranchPoint):
        return Guess(start.state, start.velocity, start.period, "orbit", start.steps)
    if isinstance(start, CycleEnergy):
        stable = [c for c in start.cycles() if c.stable]
        if not stable:
            raise ConvergenceError(f"the energy balance of {start.label} has no stable limit "
                                   "cycle to start from")
        return cycle_guess(start, stable[0].gamma, f"energy:{start.label}")
    if isinstance(start, tuple) and len(start) == 3:
        u, v, T = start
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        shape = (ctx.model.n_nodes, 6)
        if u.shape != shape or v.shape != shape:
            raise CaseError("start", f"state and velocity must have shape {shape}, got "
                                     f"{u.shape} and {v.shape}")
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            raise CaseError("start", "the state holds non-finite values")
        if not (math.isfinite(float(T)) and float(T) > 0):
            raise CaseError("start", f"the period must be positive, got {T!r}")
        return Guess(u, v, float(T), "state")
    raise CaseError("start", f"unknown start {start!r}: give 'time_domain', 'hopf', 'energy', "
                             "a PeriodicOrbit, a BranchPoint, a SimulationResult, a "
                             "CycleEnergy or (state, velocity, period)")


def periodic_orbit(line, wind: float, start="time_domain", *,
                   settings: OrbitSettings | None = None, simulation=None,
                   mode: str | None = None, continuation=None,
                   structure=None) -> PeriodicOrbit:
    """A periodic orbit of the full nonlinear model at one wind speed, by shooting.

    Parameters
    ----------
    line : Line, SectionLine or Model
    wind : float
        Mean wind speed [m/s].
    start : str or object
        The starting guess:

        ``"time_domain"``
            The end state of a time-domain run (:func:`~icegallop.analysis.timedomain.
            simulate`, ``simulation`` settings, default 300 s at Δt = 0.01 s, continued while
            the motion is still growing, see the module) and the dominant frequency of its
            tail; the run is in the mean wind (orbits are those of the mean wind: a case's
            turbulence is left out).
        ``"hopf"``
            The branch continued from the Hopf point of ``mode`` (default: the first onset)
            up to ``wind`` (:func:`~icegallop.analysis.periodic.continuation.orbit_branches`).
        ``"energy"``
            The energy method's first limit cycle of ``mode`` (default: the first mode with
            one), ``x(t) = x_s + γ Re(φ e^{iωt})``.
        a :class:`PeriodicOrbit` or :class:`~icegallop.analysis.periodic.continuation.
        BranchPoint` (restarted with its own steps per period when they give a step within
        10 % of ``settings.dt``), a :class:`~icegallop.analysis.timedomain.SimulationResult`,
        a :class:`~icegallop.analysis.energy.CycleEnergy`, or ``(state, velocity, period)``
        with arrays of shape (n, 6) [m, rad; m/s, rad/s] and the period [s].
    settings : OrbitSettings, optional
    simulation : SimulationSettings or SimulationResult, optional
        The time-domain run of a ``"time_domain"`` start.
    mode : str, optional
        Label of the mode of a ``"hopf"`` or ``"energy"`` start (e.g. ``"1-loop vertical"``).
    continuation : ContinuationSettings, optional
        The continuation of a ``"hopf"`` start.
    structure : Structure, optional
        Reuse a built structure (a span's).

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    ConvergenceError
        When shooting does not converge (the message says from where, how many iterations,
        the residual and the period), or converges on the static state.
    CaseError
        For a negative wind or an invalid start.
    """
    from icegallop.aero.wind import check_speed

    wind = check_speed(wind)
    ctx = Context(as_model(line, structure), settings or OrbitSettings())
    sol, label = _solve_start(ctx, wind, start, simulation, mode,
                              continuation or ContinuationSettings())
    return make_orbit(ctx, sol, label)


def _solve_start(ctx: Context, wind: float, start, simulation, mode: str | None,
                 cont: ContinuationSettings):
    """The converged shooting from one start of :func:`periodic_orbit`, and its label."""
    from icegallop.analysis.timedomain import SimulationResult

    if isinstance(start, str) and start == "hopf":
        return hopf_solution(ctx, wind, mode, cont)
    if isinstance(start, str) and start == "time_domain":
        try:
            guess = _time_domain_guess(ctx, wind, simulation)
        except StaysAtRest:
            sol, label = hopf_solution(ctx, wind, mode, cont)
            return sol, f"{label} (the time domain stayed at the static state)"
    elif isinstance(start, SimulationResult):
        guess = _time_domain_guess(ctx, wind, start)
    elif isinstance(start, str) and start == "energy":
        guess = _energy_guesses(ctx, wind, mode)[0]
    else:
        guess = _explicit_guess(ctx, start)
    return _solve_relaxing(ctx, wind, guess)


@dataclass(frozen=True, eq=False)
class OrbitsResult(Result):
    """The distinct periodic orbits found from several starts at one wind speed.

    Attributes
    ----------
    case : str
    wind : float
        [m/s]
    orbits : list of PeriodicOrbit
        Distinct orbits, stable ones first, then by decreasing midspan vertical motion.
    failures : list of (str, str)
        Starts that gave no orbit, with the reason.
    duplicates : dict
        For every orbit, the other starts that converged on it.
    diagnostics : Diagnostics
    """

    case: str
    wind: float
    orbits: list[PeriodicOrbit]
    failures: list[tuple[str, str]]
    duplicates: dict[int, list[str]]
    diagnostics: Diagnostics
    model: Model = field(repr=False, default=None)

    @property
    def stable_orbits(self) -> list[PeriodicOrbit]:
        """The stable ones."""
        return [o for o in self.orbits if o.stable]

    def to_dict(self) -> dict:
        """JSON-ready content: ``{"case", "wind_m_s", "orbits": [...], "failures"}``."""
        orbits = []
        for i, o in enumerate(self.orbits):
            d = o.to_dict()
            d.pop("case")
            d.pop("wind_m_s")
            d["also_started_from"] = self.duplicates.get(i, [])
            orbits.append(d)
        return {"case": self.case, "model": self.model.kind, "wind_m_s": self.wind,
                "orbits": orbits,
                "failures": [{"start": s, "reason": r} for s, r in self.failures],
                "diagnostics": self.diagnostics.to_dict()}

    def to_xarray(self):
        """Summary per orbit (period, stability, peak-to-peak at the stations)."""
        import xarray as xr

        names = [s.name for s in self.model.stations]
        data = {"period": (("orbit",), [o.period for o in self.orbits], {"units": "s"}),
                "stable": (("orbit",), [int(o.stable) for o in self.orbits]),
                "max_floquet_modulus": (("orbit",), [o.max_floquet_modulus
                                                     for o in self.orbits]),
                "started_from": (("orbit",), [o.started_from for o in self.orbits])}
        for comp in UNITS:
            key = f"{comp}_ptp_{UNITS[comp]}"
            data[key] = (("orbit", "station"),
                         np.array([[o.stations[s][key] for s in names] for o in self.orbits]
                                  ).reshape(len(self.orbits), len(names)),
                         {"units": UNITS[comp]})
        return xr.Dataset(data, coords={"orbit": np.arange(len(self.orbits)), "station": names},
                          attrs={"case": self.case, "wind_m_s": self.wind})

    def plot(self, **options):
        """Midspan projections of all orbits and their multipliers."""
        from icegallop.plot.periodic import plot_orbits

        return plot_orbits(self, **options)


def periodic_orbits(line, wind: float, starts=("time_domain", "energy"), *,
                    settings: OrbitSettings | None = None, simulation=None,
                    structure=None) -> OrbitsResult:
    """The distinct periodic orbits reached from several starting guesses at one speed.

    Parameters
    ----------
    line : Line, SectionLine or Model
    wind : float
        Mean wind speed [m/s].
    starts : sequence
        Starts as for :func:`periodic_orbit`; ``"energy"`` tries every limit cycle of the
        energy method, ``("hopf", label)`` and ``("energy", label)`` pick a mode. A
        ``"hopf"`` start continues a branch from its onset (about 3 minutes from 14 to
        20 m/s for the benchmark); the others cost one shooting each (5–30 s).
    settings : OrbitSettings, optional
    simulation : SimulationSettings or SimulationResult, optional
        The time-domain run of a ``"time_domain"`` start.
    structure : Structure, optional

    Returns
    -------
    OrbitsResult
        Starts that fail are listed in ``failures`` with what they reached.
    """
    from icegallop import progress
    from icegallop.aero.wind import check_speed
    from icegallop.analysis.timedomain import SimulationResult

    wind = check_speed(wind)
    t0 = time.perf_counter()
    model = as_model(line, structure)
    settings = settings or OrbitSettings()
    found: list[PeriodicOrbit] = []
    dups: dict[int, list[str]] = {}
    failures = []
    jobs: list = []
    for s in starts:
        kind, label = (s if isinstance(s, tuple) and len(s) == 2 and isinstance(s[0], str)
                       else (s, None))
        if isinstance(kind, str) and kind == "energy":
            try:
                jobs += [("energy", g) for g in _energy_guesses(Context(model, settings), wind,
                                                                label)]
            except ConvergenceError as exc:
                failures.append(("energy", str(exc)))
        else:
            jobs.append((kind, label))
    # energy guesses are relaxed in the time domain only without a time-domain start
    relax = not any(isinstance(k, SimulationResult) or (isinstance(k, str)
                                                       and k == "time_domain")
                    for k, _ in jobs)
    with progress.task(f"{model.name}: periodic orbits at {wind:g} m/s", total=len(jobs),
                       unit="start") as bar:
        for kind, arg in jobs:
            name = arg.label if isinstance(arg, Guess) else (
                kind if isinstance(kind, str) else type(kind).__name__)
            bar.note(f"start {name}")
            ctx = Context(model, settings)
            try:
                if isinstance(arg, Guess):
                    sol, label = _solve_relaxing(ctx, wind, arg, relax)
                else:
                    sol, label = _solve_start(ctx, wind, kind, simulation, arg,
                                              ContinuationSettings())
            except ConvergenceError as exc:
                failures.append((name, str(exc)))
                bar.advance()
                continue
            bar.advance()
            # an orbit found already: its multipliers are known (the dense monodromy of a
            # span costs as much as the shooting)
            same = [i for i, o in enumerate(found) if same_orbit(o, Candidate.of(ctx, sol))]
            if same:
                dups.setdefault(same[0], []).append(label)
            else:
                found.append(make_orbit(ctx, sol, label))
    order = sorted(range(len(found)), key=lambda i: (not found[i].stable,
                                                     -next(iter(found[i].stations.values()))
                                                     ["vertical_ptp_m"]))
    orbits = [found[i] for i in order]
    dups = {order.index(i): v for i, v in dups.items()}
    n_stable = sum(o.stable for o in orbits)
    diag = Diagnostics(converged=not failures,
                       message=f"{len(orbits)} distinct orbits ({n_stable} stable) from "
                               f"{len(jobs)} starts, {len(failures)} failed",
                       counters={"starts": len(jobs), "failed_starts": len(failures),
                                 "wall_time_s": time.perf_counter() - t0})
    return OrbitsResult(case=model.name, wind=wind, orbits=orbits, failures=failures,
                        duplicates=dups, diagnostics=diag, model=model)
