"""Designing anti-galloping devices: where to put them and how large, searched.

:func:`design` searches the positions and sizes of ``count`` devices of one type on a line
for the best value of an objective:

``onset``
    the wind speed at which the line first becomes unstable (the linear stability analysis
    over the given speeds, its onset refined; a design stable over all of them scores the
    top speed): the cheap screening objective, maximised;
``amplitude``
    the largest vertical peak-to-peak along the line in a time-domain run at the top speed
    (wherever the antinode is), minimised;
``clearance``
    a circuit's smallest surface-to-surface distance between two phases over the tail of
    a time-domain run at the top speed (:func:`~icegallop.analysis.phase_clearance.
    phase_clearance`), maximised.

The devices are pendulums, added masses, interphase spacers (a circuit) or air-flow
spoilers (with a given coefficient table): the kinds differ only in how a search vector
decodes into devices (:mod:`icegallop.study.design_space`: the variables of one device,
their bounds, the decoding), everything below is the same for all.

The search is SciPy's differential evolution (:func:`scipy.optimize.differential_evolution`:
a global, derivative-free search that copes with the integer choice of places and phase
pairs and with the discontinuities an onset jumping between modes makes), the places and
pairs integers, the sizes continuous within bounds. Every generation's candidates are
evaluated together — in local worker processes, or on a Dask cluster given its scheduler
address, as a sweep is — and every evaluation is written to the journal
``DIR/design.json`` (atomically): a search started again with the same problem replays its
candidates from the journal and computes only the new ones, so an interrupted search
resumes; candidates that decode to a design already computed (a spoiler's length snapped
to the same grid point, two devices swapped into the same merged design) are not computed
again. The best designs are then verified in the time domain at the top speed against the
line without the devices (the runs journalled too).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import itertools
import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from icegallop import interrupt
from icegallop.errors import CaseError
from icegallop.io.atomic import write_json_atomic
from icegallop.io.case import case_to_toml, parse_case_text
from icegallop.model.devices import Device
from icegallop.model.line import Line
from icegallop.results import Diagnostics, Result
from icegallop.study.design_space import KINDS, OPTIONS, Variable

#: what a search may place (:data:`~icegallop.study.design_space.KINDS`)
DEVICES = tuple(KINDS)
#: what it may optimise
OBJECTIVES = ("onset", "amplitude", "clearance")
#: objectives that are maximised
MAXIMISED = ("onset", "clearance")


@dataclass(frozen=True)
class DesignProblem:
    """What to search.

    Parameters
    ----------
    line : Line
        The line without the devices to design (devices it has stay).
    device : {"pendulum", "mass", "interphase", "spoiler"}
    count : int
        How many devices.
    objective : {"onset", "amplitude", "clearance"}
    speeds : tuple of float
        The wind speeds of the stability analysis; the top one is the design wind of the
        ``amplitude`` and ``clearance`` objectives and of the verification [m/s].
    mass_bounds : (float, float), optional
        Bounds of every device's mass [kg] (pendulum, mass, interphase; default: the
        kind's, :mod:`~icegallop.study.design_space`).
    arm_bounds : (float, float), optional
        Bounds of a pendulum's arm [m].
    stiffness_bounds : (float, float), optional
        Bounds of an interphase spacer's axial stiffness [N] (default: fixed at
        :data:`~icegallop.study.design_space.INTERPHASE_STIFFNESS`).
    length_bounds : (float, float), optional
        Bounds of a spoiler's length, fractions of its span.
    coefficients : str, optional
        The spoilers' coefficient table (a built-in name or a CSV path); required for
        spoilers.
    duration, dt : float
        Time-domain runs of the ``amplitude`` and ``clearance`` objectives and of the
        verification [s].

    Bounds whose low and high coincide fix the variable (it is not searched).
    """

    line: Line
    device: str = "pendulum"
    count: int = 1
    objective: str = "onset"
    speeds: tuple[float, ...] = ()
    mass_bounds: tuple[float, float] | None = None
    arm_bounds: tuple[float, float] | None = None
    stiffness_bounds: tuple[float, float] | None = None
    length_bounds: tuple[float, float] | None = None
    coefficients: Any = None
    duration: float = 300.0
    dt: float = 0.01
    #: the design space of the device kind (built from the rest)
    space: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.device not in KINDS:
            raise CaseError("--device", f"must be one of {', '.join(DEVICES)}, got "
                                        f"{self.device!r}")
        if self.objective not in OBJECTIVES:
            raise CaseError("--objective", f"must be one of {', '.join(OBJECTIVES)}, got "
                                           f"{self.objective!r}")
        c = self.count
        if isinstance(c, bool) or not isinstance(c, int) or not 1 <= c <= 8:
            raise CaseError("--count", f"must be a whole number from 1 to 8, got {c!r}")
        speeds = tuple(float(s) for s in (self.speeds or self.line.wind.speeds))
        if len(speeds) < 2 or any(b <= a for a, b in itertools.pairwise(speeds)):
            raise CaseError("--speeds", "needs at least two increasing wind speeds")
        object.__setattr__(self, "speeds", speeds)
        kind = KINDS[self.device]
        for name, option in OPTIONS.items():
            if name not in kind.options and getattr(self, name) is not None:
                raise CaseError(option, f"does not apply to --device {self.device} (its "
                                        f"options: {', '.join(OPTIONS[n] for n in kind.options)})")
        if self.objective == "clearance" and len(self.line.phases) < 2:
            raise CaseError("--objective", "the clearance between phases needs a circuit "
                                           "([[phase]] entries, two or more)")
        space = kind.of(self)
        object.__setattr__(self, "space", space)
        if not self.free:
            raise CaseError("--device", "nothing to search: every variable is fixed (one "
                                        "place, one pair, bounds LOW = HIGH)")

    @property
    def places(self) -> tuple[tuple[str | None, int, float], ...]:
        """Candidate places ``(phase, span, position)`` of the kind (``phase`` None on a
        line of one bundle and for interphase spacers; a spoiler's: where it may start)."""
        return self.space.places

    @property
    def variables(self) -> tuple[Variable, ...]:
        """The variables of one device, fixed ones included."""
        return self.space.variables()

    @property
    def free(self) -> tuple[str, ...]:
        """The names of the search vector's entries: ``designK.VARIABLE`` of the variables
        that are not fixed."""
        return tuple(f"design{k + 1}.{v.name}" for k in range(self.count)
                     for v in self.variables if not v.fixed)

    @property
    def size(self) -> int:
        """Searched variables per device."""
        return sum(not v.fixed for v in self.variables)

    def bounds(self) -> list[tuple[float, float]]:
        """Bounds of the search vector (a place, a pair: indices)."""
        return [(v.low, v.high) for v in self.variables if not v.fixed] * self.count

    def integrality(self) -> list[bool]:
        """Which entries are integers (the indices)."""
        return [v.integer for v in self.variables if not v.fixed] * self.count

    def values(self, x) -> list[dict[str, float]]:
        """Every device's variables of a search vector (the fixed ones at their value)."""
        it = iter(float(v) for v in x)
        return [{v.name: (v.low if v.fixed else next(it)) for v in self.variables}
                for _ in range(self.count)]

    def devices(self, x) -> tuple[Device, ...]:
        """The devices of a search vector (several on one place combined by the kind)."""
        return self.space.merged([self.space.device(v, f"design{k + 1}")
                                  for k, v in enumerate(self.values(x))])

    def spec(self) -> dict:
        """What determines the evaluations (the journal's identity)."""
        return {"case": case_to_toml(self.line), "device": self.device, "count": self.count,
                "objective": self.objective, "speeds": list(self.speeds),
                **self.space.spec(), "duration": self.duration, "dt": self.dt}


def score(problem_spec: dict, devices: list[dict]) -> dict:
    """Evaluate one design (in a worker): the objective and what it came from.

    Parameters
    ----------
    problem_spec : dict
        :meth:`DesignProblem.spec`.
    devices : list of dict
        The design's devices (their fields).

    Returns
    -------
    dict
        ``value`` (the objective: onset [m/s] or amplitude [m]), ``onset_mode`` or
        ``station``, and ``stable`` (no onset within the speeds); a design whose static
        state or analysis fails scores the worst (onset 0, amplitude
        :data:`FAILED_AMPLITUDE`) with the reason in ``failed``.
    """
    from icegallop.errors import ConvergenceError

    try:
        return _score(problem_spec, devices)
    except (CaseError, ConvergenceError) as exc:  # a design the model cannot carry
        worst = {"onset": 0.0, "amplitude": FAILED_AMPLITUDE,
                 "clearance": -FAILED_AMPLITUDE}[problem_spec["objective"]]
        return {"value": worst, "failed": str(exc), "stable": False}


#: the amplitude a design scores when its analysis fails [m] (worse than any motion)
FAILED_AMPLITUDE = 1.0e6


def _score(problem_spec: dict, devices: list[dict]) -> dict:
    line = parse_case_text(problem_spec["case"])
    line = dataclasses.replace(line, devices=line.devices + tuple(Device(**d) for d in devices))
    speeds = problem_spec["speeds"]
    if problem_spec["objective"] == "onset":
        from icegallop.analysis.stability import stability

        st = stability(line, speeds)
        onset = st.onset_speed
        return {"value": float(speeds[-1] if onset is None else onset),
                "onset_mode": st.onset_mode, "stable": onset is None}
    if problem_spec["objective"] == "clearance":
        gap, pair = clearance(line, speeds[-1], problem_spec["duration"], problem_spec["dt"])
        return {"value": gap, "station": pair, "stable": False}
    amp, station, settled = amplitude(line, speeds[-1], problem_spec["duration"],
                                      problem_spec["dt"])
    return {"value": amp, "station": station, "settled": settled, "stable": False}


def clearance(line, wind: float, duration: float, dt: float) -> tuple[float, str]:
    """A circuit's smallest clearance between two phases over a run's tail [m], and the
    pair with where and when."""
    from icegallop.analysis.phase_clearance import phase_clearance
    from icegallop.analysis.timedomain import SimulationSettings

    settings = SimulationSettings(duration=duration, dt=dt, snapshot_dt=SNAPSHOT_DT)
    res = phase_clearance(line, wind, methods=("motion",), settings=settings)
    m = res.motion_clearance.minimum
    return float(m.distance), f"{m.pair[0]}-{m.pair[1]} at {m.x[0]:.0f} m, {m.time:.1f} s"


#: snapshots of the clearance objective's runs [s] (the phases compared at them)
SNAPSHOT_DT = 0.2


def amplitude(line, wind: float, duration: float, dt: float) -> tuple[float, str, bool]:
    """The largest vertical peak-to-peak along the line over a run's tail [m] (at the
    antinode, which a device may move: a pendulum at midspan can leave the 1-loop motion
    to a 2-loop one, larger at quarter span), where it is, and whether the run settled (if
    not, the tail's peak-to-peak spans a motion that still changes)."""
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    res = simulate(line, wind, SimulationSettings(duration=duration, dt=dt))
    top = res.span_max
    if top:
        return float(top["vertical_ptp_m"]), f"{top['vertical_at_m']:g} m", bool(res.settled)
    best, where = -1.0, ""
    for name, v in res.summary().items():
        if isinstance(v, dict) and "vertical_ptp_m" in v and v["vertical_ptp_m"] > best:
            best, where = float(v["vertical_ptp_m"]), name
    return best, where, bool(res.settled)


def _key(x) -> str:
    return json.dumps([round(float(v), 9) for v in x])


@dataclass(frozen=True, eq=False)
class DesignResult(Result):
    """Result of :func:`design`.

    Attributes
    ----------
    problem : DesignProblem
    devices : tuple of Device
        The best design.
    before, after : dict
        The objective without the searched devices and with the best design (``value``
        and what it came from).
    evaluations : list of dict
        Every design evaluated: ``devices`` and the objective's ``value``.
    verification : list of dict
        The best designs and the line without them in the time domain at the top speed:
        ``devices``, ``vertical_ptp_m``, its ``station`` and whether the run ``settled``.
    diagnostics : Diagnostics
        ``evaluations``, ``generations``, ``resumed`` (evaluations read from the journal).
    """

    problem: DesignProblem
    devices: tuple[Device, ...]
    before: dict
    after: dict
    evaluations: list[dict]
    verification: list[dict]
    diagnostics: Diagnostics = field(default_factory=Diagnostics)

    @property
    def improves(self) -> bool:
        """Whether the best design is better than the line without it."""
        better = self.after["value"] > self.before["value"] if self.problem.objective in \
            MAXIMISED else self.after["value"] < self.before["value"]
        return bool(better)

    def to_dict(self) -> dict:
        """JSON-ready content: the search's ``variables`` (the names of the search
        vector's entries, each evaluation's ``vector``) and ``space`` (the kind's bounds,
        its phase pairs or its table) beside the design and the objective."""
        return {"case": self.problem.line.name, "device": self.problem.device,
                "count": self.problem.count, "objective": self.problem.objective,
                "speeds_m_s": list(self.problem.speeds),
                "space": self.problem.space.spec(),
                "variables": [dataclasses.asdict(v) for v in self.problem.variables],
                "vector": list(self.problem.free),
                "design": [_device_dict(d) for d in self.devices],
                "before": self.before, "after": self.after, "improves": self.improves,
                "verification": self.verification, "evaluations": self.evaluations,
                "diagnostics": self.diagnostics.to_dict()}

    def to_xarray(self):
        """Every evaluated design's objective and search vector (``design`` dimension, in
        evaluation order, the line without the searched devices first with a vector of
        NaN; ``variable`` the vector's entries, ``design1.place``, ...) as an
        :class:`xarray.Dataset`."""
        import xarray as xr

        unit = "m/s" if self.problem.objective == "onset" else "m"
        values = np.array([e["value"] for e in self.evaluations], dtype=float)
        names = list(self.problem.free)
        vectors = np.array([e.get("vector") or [np.nan] * len(names)
                            for e in self.evaluations], dtype=float).reshape(-1, len(names))
        return xr.Dataset(
            {"objective": ("design", values, {"units": unit,
                                              "long_name": self.problem.objective}),
             "vector": (("design", "variable"), vectors),
             "devices": ("design", [json.dumps(e["devices"]) for e in self.evaluations])},
            coords={"design": np.arange(values.size), "variable": names},
            attrs={"case": self.problem.line.name, "device": self.problem.device,
                   "count": self.problem.count, "before": float(self.before["value"]),
                   "after": float(self.after["value"]),
                   "space": json.dumps(self.problem.space.spec())})

    def plot(self):
        """The objective of every evaluated design in evaluation order, with the line
        without the searched devices and the best design marked."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(6.4, 3.6), layout="constrained")
        ax = fig.add_subplot()
        values = [e["value"] for e in self.evaluations]
        ax.plot(range(len(values)), values, "o", ms=3, color="C0", label="designs")
        ax.axhline(self.before["value"], color="0.4", lw=0.8, label="without the devices")
        ax.axhline(self.after["value"], color="C3", lw=0.8, ls="--", label="best")
        unit = "m/s" if self.problem.objective == "onset" else "m"
        ax.set(xlabel="design (evaluation order)", ylabel=f"{self.problem.objective} [{unit}]",
               title=f"{self.problem.line.name}: {self.problem.count} "
                     f"{self.problem.device}(s) by {self.problem.objective}")
        ax.legend(fontsize=8)
        return fig


def _device_dict(d: Device) -> dict:
    return {f.name: getattr(d, f.name) for f in dataclasses.fields(d)
            if (not f.metadata.get("internal") and getattr(d, f.name) not in (None, 0.0))
            or f.name in ("type", "span", "position", "mass")}


class _Journal:
    """The evaluations of a search, kept in ``DIR/design.json``: by search vector
    (``evaluations``; several vectors may decode to one design, computed once) and the
    time-domain verification runs by design (``verification``)."""

    def __init__(self, out: Path, spec: dict) -> None:
        self.path = out / "design.json"
        self.spec = spec
        self.done: dict[str, dict] = {}
        self.checked: dict[str, dict] = {}
        self.resumed = 0
        self.computed = 0
        if self.path.exists():
            old = json.loads(self.path.read_text())
            if old.get("spec") != spec:
                raise CaseError("--out", f"{out} holds another design search (its case or "
                                         "options differ): choose another directory")
            self.done = old.get("evaluations", {})
            self.checked = old.get("verification", {})
            self.resumed = len(self.done)
        self.designs = {_key_of(r["devices"]): r for r in self.done.values()}

    def write(self) -> None:
        write_json_atomic(self.path, {"spec": self.spec, "evaluations": self.done,
                                      "verification": self.checked})


@contextlib.contextmanager
def _evaluator(scheduler: str | None, workers: int) -> Iterator[Callable]:
    """A function evaluating a list of ``score`` calls: in this process (one worker), in
    local worker processes kept for the whole search, or on a Dask cluster."""
    if scheduler:
        from icegallop.study.sweep import connect

        client = connect(scheduler)
        try:
            yield lambda calls: client.gather([client.submit(score, *c, pure=False)
                                               for c in calls])
        finally:
            client.close()
        return
    if workers <= 1:
        def serial(calls: list[tuple]) -> list[dict]:
            out = []
            for c in calls:
                interrupt.check()
                out.append(score(*c))
            return out

        yield serial
        return
    from icegallop.study.pool import as_finished, worker_pool

    with worker_pool(workers) as pool:
        def parallel(calls: list[tuple]) -> list[dict]:
            out: list[dict] = [{}] * len(calls)
            for i, res in as_finished(pool, [(score, tuple(c)) for c in calls]):
                out[i] = res
            return out

        yield parallel


def design(problem: DesignProblem, out: str | Path, *, scheduler: str | None = None,
           workers: int | None = None, generations: int = 6, population: int = 6,
           seed: int = 0, verify: int = 2, progress=None) -> DesignResult:
    """Search the devices of ``problem`` (see the module).

    Parameters
    ----------
    problem : DesignProblem
    out : str or Path
        Directory of the journal (created; a search there with another problem is refused).
    scheduler : str, optional
        A Dask scheduler address (``tcp://HOST:PORT``): evaluate there.
    workers : int, optional
        Local worker processes (default: the cores).
    generations, population : int
        Differential evolution's ``maxiter`` and ``popsize`` (the population is
        ``population`` times the number of variables).
    seed : int
        Seed of the search (the same seed replays the same candidates: resumable).
    verify : int
        How many of the best designs to verify in the time domain.
    progress : callable, optional
        Called with ``(evaluated, total_estimate)`` after every generation.

    Returns
    -------
    DesignResult
    """
    from scipy.optimize import differential_evolution

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    spec = problem.spec()
    journal = _Journal(out, spec)
    sign = -1.0 if problem.objective in MAXIMISED else 1.0
    nvar = len(problem.bounds())
    total = (generations + 1) * population * nvar

    with _evaluator(scheduler, workers or os.cpu_count() or 1) as run:
        def evaluate(xs: list) -> list[float]:
            keys = [_key(x) for x in xs]
            todo: dict[str, tuple[list[str], list[dict]]] = {}
            new = any(k not in journal.done for k in keys)
            for k, x in zip(keys, xs, strict=True):
                if k in journal.done:
                    continue
                devs = json.loads(json.dumps([_device_dict(d) for d in problem.devices(x)]))
                same = journal.designs.get(_key_of(devs))
                if same is not None:  # another vector of a design already computed
                    journal.done[k] = same
                    continue
                todo.setdefault(_key_of(devs), ([], devs))[0].append(k)
            if todo:
                got = run([(spec, devs) for _, devs in todo.values()])
                for (dk, (ks, devs)), r in zip(todo.items(), got, strict=True):
                    journal.designs[dk] = {"devices": devs, **r}
                    for k in ks:
                        journal.done[k] = journal.designs[dk]
                journal.computed += len(todo)
            if new:
                journal.write()
            if progress is not None:
                progress(len(journal.done), total)
            return [sign * journal.done[k]["value"] for k in keys]

        def mapper(_func, xs):
            return evaluate(list(xs))

        if "baseline" not in journal.done:
            journal.done["baseline"] = {"devices": [], **run([(spec, [])])[0]}
            journal.designs[_key_of([])] = journal.done["baseline"]
            journal.computed += 1
            journal.write()
        before = {k: v for k, v in journal.done["baseline"].items() if k != "devices"}
        res = differential_evolution(lambda x: 0.0, problem.bounds(), maxiter=generations,
                                     popsize=population, seed=seed, polish=False,
                                     integrality=problem.integrality(), updating="deferred",
                                     workers=mapper, tol=0.0)
        ranked = sorted((r for k, r in journal.designs.items() if k != _key_of([])),
                        key=lambda r: sign * r["value"])
        best = ranked[0]
        chosen: list = [[]]
        for r in ranked:
            if len(chosen) > verify:
                break
            if r["devices"] not in chosen:
                chosen.append(r["devices"])
        amp = dict(spec, objective="amplitude")
        todo = [devs for devs in chosen if _key_of(devs) not in journal.checked]
        if todo:
            for devs, r in zip(todo, run([(amp, devs) for devs in todo]), strict=True):
                journal.checked[_key_of(devs)] = r
            journal.computed += len(todo)
            journal.write()
        runs = [journal.checked[_key_of(devs)] for devs in chosen]
    objective = {_key_of(r["devices"]): r["value"] for r in ranked}
    checks = [{"devices": devs, "objective": objective.get(_key_of(devs)),
               "wind_m_s": problem.speeds[-1], "vertical_ptp_m": r["value"],
               "station": r.get("station"), "settled": r.get("settled"),
               "failed": r.get("failed")} for devs, r in zip(chosen, runs, strict=True)]
    devices = tuple(Device(**d) for d in best["devices"])
    evaluations = [{**r, "vector": None if k == "baseline" else json.loads(k)}
                   for k, r in journal.done.items()]
    return DesignResult(problem=problem, devices=devices, before=before,
                        after={k: v for k, v in best.items() if k != "devices"},
                        evaluations=evaluations, verification=checks,
                        diagnostics=Diagnostics(counters={
                            "evaluations": len(journal.done), "resumed": journal.resumed,
                            "designs": len(journal.designs) - 1,
                            "computed": journal.computed,
                            "generations": int(res.nit), "journal": str(journal.path),
                            "search_key": hashlib.sha256(json.dumps(spec).encode())
                            .hexdigest()[:12]}))


def _key_of(devices: list[dict]) -> str:
    return json.dumps(devices, sort_keys=True)


def describe(device: dict) -> str:
    """One device of a design's JSON (``design``, a verification's ``devices``) in words."""
    return KINDS[device["type"]].describe(device)


__all__ = ["DEVICES", "OBJECTIVES", "DesignProblem", "DesignResult", "describe", "design",
           "score"]
