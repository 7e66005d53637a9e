"""Branches of periodic orbits in wind speed: Hopf points and pseudo-arclength continuation.

Hopf points
    The onsets of the static state, where a complex mode's growth rate ``Re λ`` crosses
    zero, refined on the model by the stability analysis
    (:func:`~icegallop.analysis.stability.stability`): speed, frequency, shape and
    ``d Re λ / dU``.

Continuation
    Pseudo-arclength continuation of ``(x₀, T, U)`` from a Hopf point: the first two points
    are parametrised by their amplitude along the real part of the Hopf mode (small cycles
    just above or below the onset, whichever side the branch leaves to), then secant
    predictors and arclength correctors with a step adapted to the Newton iterations.
    ``∂Φ/∂U`` is a forward difference (the static state, mass and damping move with ``U``).
    Along the branch: the largest Floquet moduli, folds (turning points in ``U``) and the
    speeds where multipliers cross the unit circle, classified by where they cross.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from icegallop import interrupt, progress
from icegallop.analysis.periodic.floquet import complex_list, margin, split_trivial
from icegallop.analysis.periodic.flows import Coords
from icegallop.analysis.periodic.orbits import (
    UNITS,
    PeriodicOrbit,
    amplitudes,
    make_orbit,
    motion,
)
from icegallop.analysis.periodic.shooting import (
    Context,
    OrbitSettings,
    Solution,
    amplitude,
    multipliers,
    newton,
)
from icegallop.errors import CaseError, ConvergenceError
from icegallop.models import Model, as_model
from icegallop.results import Diagnostics, Result


@dataclass(frozen=True, eq=False)
class HopfPoint:
    """Where a complex mode of the linearised static state crosses into instability.

    Attributes
    ----------
    label : str
        Label of the tracked mode (e.g. ``"1-loop vertical"``).
    speed : float
        Onset speed [m/s], where ``Re λ = 0`` (secant iterations on the full model).
    frequency_hz : float
        ``Im λ / 2π`` there [Hz].
    shape : ndarray of complex, shape (n, 6)
        Complex mode shape, its largest translation 1 m (real and positive).
    growth_slope : float
        ``d Re λ / dU`` [1/s per m/s] (positive: the mode loses its damping as ``U`` grows).
    static_state : ndarray, shape (n, 6)
        The static equilibrium at the onset [m, rad].
    """

    label: str
    speed: float
    frequency_hz: float
    shape: np.ndarray
    growth_slope: float
    static_state: np.ndarray

    @property
    def omega(self) -> float:
        """``Im λ`` [rad/s]."""
        return 2.0 * math.pi * self.frequency_hz


def hopf_points(line, speeds, *, modes=None, stab=None, structure=None) -> list[HopfPoint]:
    """The Hopf points of the static state in a speed range (first crossing of every mode).

    Parameters
    ----------
    line : Line, SectionLine or Model
    speeds : (float, float) or sequence of float
        The range [m/s]; a pair is sampled every 0.5 m/s by the stability analysis, a longer
        sequence is used as given.
    modes : sequence of str, optional
        Only these mode labels.
    stab : StabilityResult, optional
        Reuse a stability analysis over the range (its onsets are refined where needed).
    structure : Structure, optional

    Returns
    -------
    list of HopfPoint
        In increasing onset speed. A mode already unstable at the lowest speed has no Hopf
        point in the range and is left out, as is a static divergence (a real eigenvalue
        crossing zero).
    """
    from icegallop.analysis.stability import refine_onsets, stability

    lo, hi = _speed_range(speeds)
    model = as_model(line, structure)
    grid = (np.linspace(lo, hi, max(2, math.ceil((hi - lo) / 0.5) + 1))
            if len(speeds) == 2 else np.asarray(speeds, dtype=float))
    stab = stab or stability(model, grid, refine=False)
    wanted = [m.label for m in stab.modes
              if (modes is None or m.label in modes) and m.onset_speed is not None
              and m.onset_kind == "galloping" and lo < m.onset_speed <= hi]
    stab = refine_onsets(stab, wanted)
    out = []
    for m in stab.modes:
        if m.label not in wanted or m.label not in stab.onsets:
            continue
        found = stab.onsets[m.label]
        full = np.zeros(model.n_nodes * 6, dtype=complex)
        full[model.free.ravel()] = found["shape"]
        phi = model.cycle_scale(full.reshape(model.n_nodes, 6))[0]
        trans = np.abs(phi[:, :3])
        j = (np.unravel_index(np.argmax(trans), trans.shape) if trans.max() > 0
             else np.unravel_index(np.argmax(np.abs(phi)), phi.shape))
        phi = phi * (abs(phi[j]) / phi[j])
        lam = found["eigenvalue"]
        out.append(HopfPoint(label=m.label, speed=found["speed"],
                             frequency_hz=abs(lam.imag) / (2 * math.pi), shape=phi,
                             growth_slope=found["growth_slope"],
                             static_state=found["static_state"]))
    return sorted(out, key=lambda h: h.speed)


def _speed_range(speeds) -> tuple[float, float]:
    try:
        arr = np.asarray(speeds, dtype=float).ravel()
    except (TypeError, ValueError):
        raise CaseError("speeds", f"must be a (low, high) pair or a sequence of speeds in "
                                  f"m/s, got {speeds!r}") from None
    if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise CaseError("speeds", f"need at least two non-negative speeds, got {speeds!r}")
    if np.any(np.diff(arr) <= 0):
        raise CaseError("speeds", f"must increase, got {speeds!r}")
    return float(arr[0]), float(arr[-1])


@dataclass(frozen=True)
class ContinuationSettings:
    """Settings of the pseudo-arclength continuation.

    The arclength is measured in the shooting unknowns with the RMS of the state change (in
    metres for a span, in diameters for a sectional model), the speed change [m/s] and the
    relative period change counted alike.

    Parameters
    ----------
    first_amplitude, second_amplitude : float
        Amplitude along the Hopf mode of the first two cycles: of its largest translation
        [m] for a span, in diameters for a sectional model.
    max_step, min_step : float
        Largest and smallest arclength step.
    max_speed_step : float
        Largest speed change between two points [m/s].
    max_points : int
        Points per branch.
    floor_speed : float
        Stop a branch that goes this far below the range [m/s].
    max_amplitude : float
        Stop a branch whose motion from the static state exceeds this [m, rad].
    """

    first_amplitude: float = 0.02
    second_amplitude: float = 0.05
    max_step: float = 0.5
    min_step: float = 2e-3
    max_speed_step: float = 0.5
    max_points: int = 100
    floor_speed: float = 1.0
    max_amplitude: float = 50.0

    def __post_init__(self) -> None:
        for key in ("first_amplitude", "second_amplitude", "max_step", "min_step",
                    "max_speed_step", "floor_speed", "max_amplitude"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise CaseError(f"continuation.{key}", f"must be positive, got {v!r}")
        if self.second_amplitude <= self.first_amplitude:
            raise CaseError("continuation.second_amplitude", "must exceed first_amplitude")
        if self.max_points < 3:
            raise CaseError("continuation.max_points", "must be at least 3")


#: non-trivial multipliers kept per branch point
KEEP_MULTIPLIERS = 20


@dataclass(frozen=True, eq=False)
class BranchPoint:
    """One orbit of a branch.

    Attributes
    ----------
    wind : float
        [m/s]
    period : float
        [s]
    stable : bool
    max_floquet_modulus : float
        Largest non-trivial modulus [-].
    unstable_multipliers : int
        Non-trivial multipliers outside the unit circle.
    multipliers : ndarray of complex, shape (k,)
        The largest non-trivial multipliers, by decreasing modulus.
    trivial_multiplier : complex
    margin : float
    stations : dict
        Peak-to-peak at every station (``vertical_ptp_m``, ``horizontal_ptp_m``,
        ``rotation_ptp_deg``), from the no-wind equilibrium.
    span_max : dict
        Largest peak-to-peak along the span, per component.
    state, velocity : ndarray, shape (n, 6)
        The orbit's initial state: ``(state, velocity, period)`` restarts it
        (:func:`periodic_orbit`).
    steps : int
        Steps per period.
    iterations : int
        Newton iterations of its corrector.
    """

    wind: float
    period: float
    stable: bool
    max_floquet_modulus: float
    unstable_multipliers: int
    multipliers: np.ndarray
    trivial_multiplier: complex
    margin: float
    stations: dict
    span_max: dict
    state: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    steps: int = 0
    iterations: int = 0

    @property
    def start(self) -> tuple[np.ndarray, np.ndarray, float]:
        """``(state, velocity, period)``, a ``start`` of :func:`periodic_orbit`."""
        return self.state, self.velocity, self.period

    def to_dict(self) -> dict:
        """JSON-ready content."""
        return {"wind_m_s": self.wind, "period_s": self.period,
                "frequency_hz": 1.0 / self.period, "stable": self.stable,
                "max_floquet_modulus": self.max_floquet_modulus,
                "unstable_multipliers": self.unstable_multipliers,
                "multipliers": complex_list(self.multipliers),
                "trivial_multiplier": [self.trivial_multiplier.real,
                                       self.trivial_multiplier.imag],
                "stations": self.stations, "span_max": self.span_max, "steps": self.steps,
                "newton_iterations": self.iterations}


def _branch_point(ctx: Context, sol: Solution) -> BranchPoint:
    # all multipliers, from the dense monodromy matrix: the bifurcations follow each one from
    # point to point as the nearest one, and with only the leading few (multipliers(count=),
    # Arnoldi, ~2x cheaper) the +10 deg benchmark branch reports one Neimark-Sacker crossing
    # fewer (benchmarks/PROFILE.md)
    mu = multipliers(ctx, sol)
    trivial, others = split_trivial(mu)
    mg = margin(trivial)
    hist, env = motion(ctx.model, sol.trajectory)
    stations, span_max = amplitudes(ctx.model, hist, env)
    u0, v0 = sol.state()
    return BranchPoint(wind=sol.wind, period=sol.period,
                       stable=bool(np.all(np.abs(others) < 1.0 - mg)),
                       max_floquet_modulus=float(np.abs(others).max()),
                       unstable_multipliers=int(np.sum(np.abs(others) > 1.0 + mg)),
                       multipliers=others[:KEEP_MULTIPLIERS], trivial_multiplier=trivial,
                       margin=mg, stations=stations, span_max=span_max, state=u0,
                       velocity=v0, steps=sol.steps, iterations=sol.iterations)


@dataclass(frozen=True, eq=False)
class Bifurcation:
    """A fold or a change of stability along a branch.

    Attributes
    ----------
    type : str
        ``"fold"`` (turning point in speed, a multiplier through +1), ``"branch_point"``
        (a real multiplier through +1 without a fold), ``"period_doubling"`` (through −1)
        or ``"neimark_sacker"`` (a complex pair: a torus).
    speed : float
        Interpolated speed [m/s] (linear in ``|μ| − 1`` of the crossing multiplier, followed
        from point to point as the nearest one; for a fold the vertex of the parabola
        through three points).
    branch : int
        Index of the branch.
    label : str
        Its Hopf mode.
    change : str
        ``"loss"`` or ``"gain"`` of stability going along the branch (``""``: the number of
        unstable multipliers changes but the orbit stays unstable).
    multiplier : complex or None
        The crossing multiplier at the point after the crossing.
    after_point : int
        The crossing lies between points ``after_point`` and ``after_point + 1``.
    period : float
        Interpolated period there [s].
    direction : str
        ``"outward"`` or ``"inward"``: where the multiplier goes (``""`` for a fold).
    """

    type: str
    speed: float
    branch: int
    label: str
    change: str
    multiplier: complex | None
    after_point: int
    period: float
    direction: str = ""

    def to_dict(self) -> dict:
        """JSON-ready content."""
        mu = self.multiplier
        return {"type": self.type, "speed_m_s": self.speed, "branch": self.branch,
                "label": self.label, "change": self.change,
                "multiplier": None if mu is None else [mu.real, mu.imag],
                "direction": self.direction, "after_point": self.after_point,
                "period_s": self.period}


@dataclass(frozen=True, eq=False)
class Branch:
    """A branch of periodic orbits continued in wind speed from a Hopf point.

    Attributes
    ----------
    label : str
        The Hopf mode (or where a branch through an orbit starts).
    hopf : HopfPoint or None
        Its Hopf point (None for a branch continued from an orbit).
    points : list of BranchPoint
        In the order of the continuation.
    end : str
        Why the continuation stopped.
    """

    label: str
    hopf: HopfPoint | None
    points: list[BranchPoint]
    end: str

    @property
    def speeds(self) -> np.ndarray:
        """Speeds of the points [m/s], shape (p,)."""
        return np.array([p.wind for p in self.points])

    @property
    def periods(self) -> np.ndarray:
        """Periods of the points [s], shape (p,)."""
        return np.array([p.period for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        """Stability of the points, shape (p,)."""
        return np.array([p.stable for p in self.points])

    def ptp(self, station: str, key: str) -> np.ndarray:
        """Peak-to-peak ``key`` (e.g. ``"vertical_ptp_m"``) at a station (or ``"span_max"``)
        along the branch, shape (p,)."""
        if station == "span_max":
            return np.array([p.span_max[key] for p in self.points])
        return np.array([p.stations[station][key] for p in self.points])


def _fold_speed(y0, y1, y2) -> tuple[float, float]:
    """Vertex in speed (and period) of the parabola through three points by arclength."""
    s = np.cumsum([0.0, np.linalg.norm(y1 - y0), np.linalg.norm(y2 - y1)])
    U = np.array([y0[-1], y1[-1], y2[-1]])
    T = np.array([y0[-2], y1[-2], y2[-2]])
    c = np.polyfit(s, U, 2)
    sv = -c[1] / (2 * c[0]) if c[0] != 0 else s[1]
    sv = float(np.clip(sv, s[0], s[2]))
    return float(np.polyval(c, sv)), float(np.interp(sv, s, T))


def _bifurcations(index: int, branch: Branch, ys: list[np.ndarray]) -> list[Bifurcation]:
    out = []
    pts = branch.points
    folds = set()
    for i in range(1, len(pts) - 1):
        if (pts[i + 1].wind - pts[i].wind) * (pts[i].wind - pts[i - 1].wind) < 0:
            speed, period = _fold_speed(ys[i - 1], ys[i], ys[i + 1])
            folds.update((i - 1, i))
            a, b = pts[i - 1].stable, pts[i + 1].stable
            change = "loss" if a and not b else "gain" if b and not a else ""
            out.append(Bifurcation("fold", float(speed), index, branch.label, change, None, i,
                                   float(period), ""))
    for i in range(len(pts) - 1):
        p, q = pts[i], pts[i + 1]
        change = ("loss" if p.stable and not q.stable else
                  "gain" if q.stable and not p.stable else "")
        # follow every kept multiplier from p to q (nearest in the complex plane)
        k = min(p.multipliers.size, q.multipliers.size)
        rows, cols = linear_sum_assignment(np.abs(p.multipliers[:k, None]
                                                  - q.multipliers[None, :k]))
        crossings = []
        for r, c in zip(rows, cols, strict=True):
            mp, mq = complex(p.multipliers[r]), complex(q.multipliers[c])
            rp, rq = abs(mp), abs(mq)
            if (rp - 1.0) * (rq - 1.0) >= 0.0:
                continue
            mu = mq if rq > 1.0 else mp  # where it is outside
            if abs(mu.imag) > 1e-6 * abs(mu):
                if mu.imag < 0:
                    continue  # the conjugate of a pair counted once
                kind = "neimark_sacker"
            else:
                kind = ("period_doubling" if mu.real < 0 else
                        "fold" if i in folds else "branch_point")
            w = (1.0 - rp) / (rq - rp)
            crossings.append((w, kind, mu, "outward" if rq > 1.0 else "inward"))
        for w, kind, mu, direction in sorted(crossings, key=lambda x: x[0]):
            if kind != "fold":  # a fold is reported with its turning point
                out.append(Bifurcation(kind, float(p.wind + w * (q.wind - p.wind)), index,
                                       branch.label, change, mu, i,
                                       float(p.period + w * (q.period - p.period)),
                                       direction))
            change = ""
    return sorted(out, key=lambda b: (b.after_point, b.speed))


def _arclength(ctx: Context, coords: Coords, theta: np.ndarray, points: list, ys: list,
               sols: list, lo: float, hi: float, cont: ContinuationSettings, label: str, bar):
    """Pseudo-arclength continuation from the last two points of a branch (``ys``: the
    unknowns ``(z, T, U)``, ``theta`` their weights in the arclength) until it reaches
    ``hi`` (the last point put exactly there), leaves the range, grows beyond
    ``max_amplitude`` or shrinks to the static state, or ``max_points``.

    Returns
    -------
    points, ys, end, last
        The branch's points and unknowns, why it ended, the last solution.
    """
    m = coords.size

    def norm(y):
        return float(np.sqrt(np.sum(theta * y * y)))

    def solve(z, T, U, constraint, what):
        return newton(ctx, coords, ctx.steps_for(T), z, T, U, free_speed=True,
                      constraint=constraint, what=what)

    ds = norm(ys[-1] - ys[-2])
    end = f"stopped after {cont.max_points} points"
    last = sols[-1]
    while len(points) < cont.max_points:
        t = _tangent(last, ys[-1] - ys[-2], m)
        t = t / norm(t)
        ds = min(ds, cont.max_step)
        if abs(t[-1]) * ds > cont.max_speed_step:
            ds = cont.max_speed_step / abs(t[-1])
        pred = ys[-1] + ds * t
        ell = theta * t
        try:
            sol = solve(pred[:m], pred[m], pred[m + 1], (ell, float(ell @ pred)),
                        f"branch point of {label} near {pred[m + 1]:.4g} m/s")
        except ConvergenceError as exc:
            ds *= 0.5
            if ds < cont.min_step:
                end = f"the step fell below {cont.min_step:g}: {exc}"
                break
            continue
        y = np.concatenate([sol.z, [sol.period, sol.wind]])
        ahead = _tangent(sol, y - ys[-1], m)
        if norm(y - pred) > ds or np.sum(theta * ahead * t) < 0.5 * norm(ahead):
            # the corrector wandered off to another part of the branch (across a fold)
            ds *= 0.5
            if ds < cont.min_step:
                end = f"the step fell below {cont.min_step:g} at {sol.wind:.4g} m/s"
                break
            continue
        if sol.wind > hi:
            # the last point exactly at the top of the range, interpolated and corrected
            w = (hi - ys[-1][-1]) / (sol.wind - ys[-1][-1])
            yi = ys[-1] + w * (y - ys[-1])
            try:
                sol = newton(ctx, coords, ctx.steps_for(yi[m]), yi[:m], yi[m], hi,
                             what=f"branch point of {label} at {hi:g} m/s")
                end = f"reached {hi:g} m/s"
            except ConvergenceError as exc:
                end = f"passed {hi:g} m/s, where no orbit was found: {exc}"
            y = np.concatenate([sol.z, [sol.period, sol.wind]])
        points.append(_branch_point(ctx, sol))
        ys.append(y)
        last = sol
        interrupt.check()
        if bar is not None:
            bar.note(f"{label} at {sol.wind:.3g} m/s, {len(points)} orbits")
        if sol.wind >= hi:
            break
        amp = amplitude(sol.flow, sol.state()[0])
        if amp > cont.max_amplitude:
            end = f"the motion exceeded {cont.max_amplitude:g} m"
            break
        if amp < 0.5 * cont.first_amplitude * _unit(ctx.model):
            end = f"the orbit shrank to the static state at {sol.wind:.4g} m/s (a Hopf point)"
            break
        if sol.wind < lo - cont.floor_speed:
            end = f"left the range below {lo - cont.floor_speed:g} m/s"
            break
        factor = {0: 2.0, 1: 2.0, 2: 1.6, 3: 1.2, 4: 1.0}.get(sol.iterations, 0.6)
        ds *= factor
    return points, ys, end, last


def _tangent(sol: Solution, secant: np.ndarray, m: int) -> np.ndarray:
    """The branch's direction at its last point: the null vector of the shooting equations'
    Jacobian (without the arclength row) when the Newton solve had it dense — exact, which
    matters at a fold, where the secant of the last two points misses the branch's turn —
    oriented along the secant; otherwise the secant."""
    J = sol.jacobian
    if J is None or J.shape != (m + 2, m + 2):
        return secant
    t = np.linalg.svd(J[:-1])[2][-1]
    return t if t @ secant >= 0 else -t


def _unit(model: Model) -> float:
    """The length unit of a continuation [m]: of its first cycles' amplitudes and of the
    states in its arclength — 1 m for a span, the model's length scale when it is smaller
    (a section's diameter: its orbits' amplitudes are a few diameters)."""
    return min(1.0, model.length_scale)


def _follow(ctx: Context, hopf: HopfPoint, lo: float, hi: float, cont: ContinuationSettings,
            bar=None):
    """Continue the branch of ``hopf`` up to ``hi``; returns (points, ys, end, last
    solution)."""
    model = ctx.model
    T0 = 1.0 / hopf.frequency_hz
    coords = Coords(model.free, T0 / (2.0 * math.pi))
    m = coords.size
    us = hopf.static_state
    phi = hopf.shape
    zs = coords.pack(us, model.zeros())
    e = coords.pack(phi.real, model.zeros())
    ell_amp = np.concatenate([e, [0.0, 0.0]])
    theta = np.concatenate([np.full(m, 1.0 / (m * _unit(model) ** 2)), [1.0 / T0**2, 1.0]])

    def norm(y):
        return float(np.sqrt(np.sum(theta * y * y)))

    def solve(z, T, U, constraint, what):
        return newton(ctx, coords, ctx.steps_for(T), z, T, U, free_speed=True,
                       constraint=constraint, what=what)

    points: list[BranchPoint] = []
    ys: list[np.ndarray] = []
    sols = []
    prev = None
    eps_prev = 0.0
    unit = _unit(model)
    for eps in (cont.first_amplitude * unit, cont.second_amplitude * unit):
        for _attempt in range(4):
            if prev is None:
                z = coords.pack(us + eps * phi.real, -eps * hopf.omega * phi.imag)
                T, U = T0, hopf.speed
            else:
                r = eps / eps_prev
                z = zs + (prev.z - zs) * r
                T = T0 + (prev.period - T0) * r**2
                U = hopf.speed + (prev.wind - hopf.speed) * r**2
            c = float(e @ zs + eps * (e @ e))
            try:
                sol = solve(z, T, U, (ell_amp, c),
                            f"cycle of amplitude {eps:.3g} m near the Hopf point of "
                            f"{hopf.label} at {hopf.speed:.4g} m/s")
                break
            except ConvergenceError:
                if prev is not None:
                    raise
                eps *= 0.5
        else:
            raise ConvergenceError(f"no small cycle found near the Hopf point of {hopf.label} "
                                   f"at {hopf.speed:.4g} m/s")
        prev, eps_prev = sol, eps
        sols.append(sol)
        points.append(_branch_point(ctx, sol))
        ys.append(np.concatenate([sol.z, [sol.period, sol.wind]]))
    points, ys, end, last = _arclength(ctx, coords, theta, points, ys, sols, lo, hi, cont,
                                       hopf.label, bar)
    return points, ys, end, last


@dataclass(frozen=True, eq=False)
class BranchResult(Result):
    """Branches of periodic orbits from the Hopf points in a speed range.

    Attributes
    ----------
    case : str
    speed_range : (float, float)
        [m/s]
    hopf : list of HopfPoint
        The Hopf points in the range (a branch starts at each followed one).
    branches : list of Branch
    bifurcations : list of Bifurcation
        Folds and stability changes of all branches.
    failures : list of (str, str)
        Hopf points whose branch could not be started, with the reason.
    diagnostics : Diagnostics
    model : Model
        The model the branches belong to.
    """

    case: str
    speed_range: tuple[float, float]
    hopf: list[HopfPoint]
    branches: list[Branch]
    bifurcations: list[Bifurcation]
    failures: list[tuple[str, str]]
    diagnostics: Diagnostics
    model: Model

    @property
    def fold_speeds(self) -> list[float]:
        """Speeds of the folds of all branches [m/s] (where a branch turns back in wind)."""
        return [b.speed for b in self.bifurcations if b.type == "fold"]

    def to_dict(self) -> dict:
        """JSON-ready content: ``{"case", "speed_range_m_s", "branches": [{"label",
        "hopf_speed_m_s", "points": [...]}], "bifurcations": [...]}``."""
        return {"case": self.case, "model": self.model.kind,
                "speed_range_m_s": list(self.speed_range),
                "hopf_points": [{"label": h.label, "speed_m_s": h.speed,
                                 "frequency_hz": h.frequency_hz} for h in self.hopf],
                "branches": [{"label": b.label,
                              "hopf_speed_m_s": b.hopf.speed if b.hopf else None,
                              "hopf_frequency_hz": b.hopf.frequency_hz if b.hopf else None,
                              "end": b.end,
                              "points": [p.to_dict() for p in b.points]}
                             for b in self.branches],
                "bifurcations": [b.to_dict() for b in self.bifurcations],
                "failures": [{"label": s, "reason": r} for s, r in self.failures],
                "diagnostics": self.diagnostics.to_dict()}

    def to_xarray(self):
        """All points on one ``point`` dimension, with their branch index."""
        import xarray as xr

        pts = [(i, p) for i, b in enumerate(self.branches) for p in b.points]
        names = [n for n, _ in self.branches[0].points[0].stations.items()] if pts else []
        data = {"branch": (("point",), [i for i, _ in pts]),
                "wind": (("point",), [p.wind for _, p in pts], {"units": "m/s"}),
                "period": (("point",), [p.period for _, p in pts], {"units": "s"}),
                "stable": (("point",), [int(p.stable) for _, p in pts]),
                "max_floquet_modulus": (("point",), [p.max_floquet_modulus for _, p in pts])}
        for comp in UNITS:
            key = f"{comp}_ptp_{UNITS[comp]}"
            data[key] = (("point", "station"),
                         np.array([[p.stations[s][key] for s in names] for _, p in pts]
                                  ).reshape(len(pts), len(names)), {"units": UNITS[comp]})
            data[f"span_max_{key}"] = (("point",), [p.span_max[key] for _, p in pts],
                                       {"units": UNITS[comp]})
            data[f"span_max_{comp}_at_m"] = (("point",),
                                             [p.span_max[f"{comp}_at_m"] for _, p in pts],
                                             {"units": "m"})
        return xr.Dataset(data, coords={"point": np.arange(len(pts)), "station": names,
                                        "branch_label": ("branch_index",
                                                         [b.label for b in self.branches])},
                          attrs={"case": self.case, "speed_range_m_s": list(self.speed_range)})

    def plot(self, **options):
        """Bifurcation diagram: peak-to-peak vs wind, stable solid, unstable dashed."""
        from icegallop.plot.periodic import plot_branches

        return plot_branches(self, **options)


def orbit_branches(line, speeds, *, modes=None, settings: OrbitSettings | None = None,
                   continuation: ContinuationSettings | None = None, stab=None,
                   structure=None) -> BranchResult:
    """Branches of periodic orbits continued in wind speed from every Hopf point in a range.

    Parameters
    ----------
    line : Line, SectionLine or Model
    speeds : (float, float) or sequence of float
        The speed range [m/s] (see :func:`hopf_points`); branches are followed up to its
        top.
    modes : sequence of str, optional
        Follow only the Hopf points of these modes (default: all in the range).
    settings : OrbitSettings, optional
    continuation : ContinuationSettings, optional
    stab : StabilityResult, optional
        Reuse a stability analysis over the range.
    structure : Structure, optional

    Returns
    -------
    BranchResult
        With the folds and stability changes in ``bifurcations``; a branch that cannot be
        started is listed in ``failures``.
    """
    lo, hi = _speed_range(speeds)
    cont = continuation or ContinuationSettings()
    ctx = Context(as_model(line, structure), settings or OrbitSettings())
    hopf = hopf_points(ctx.model, speeds, modes=modes, stab=stab)
    branches, bifs, failures = [], [], []
    with progress.task(f"{ctx.model.name}: orbit branches in [{lo:g}, {hi:g}] m/s",
                       total=len(hopf), unit="branch") as bar:
        for h in hopf:
            bar.note(f"{h.label} from {h.speed:.3g} m/s")
            try:
                points, ys, end, _ = _follow(ctx, h, lo, hi, cont, bar)
            except ConvergenceError as exc:
                failures.append((h.label, str(exc)))
                bar.advance()
                continue
            b = Branch(label=h.label, hopf=h, points=points, end=end)
            bifs += _bifurcations(len(branches), b, ys)
            branches.append(b)
            bar.advance()
    diag = ctx.diagnostics(not failures, _message(branches, hopf, (lo, hi), bifs),
                           branches=len(branches), points=sum(len(b.points) for b in branches))
    return BranchResult(case=ctx.model.name, speed_range=(lo, hi), hopf=hopf,
                        branches=branches, bifurcations=bifs, failures=failures,
                        diagnostics=diag, model=ctx.model)


def _message(branches, hopf, speeds: tuple[float, float], bifs) -> str:
    return (f"{len(branches)} branches from {len(hopf)} Hopf points in "
            f"[{speeds[0]:g}, {speeds[1]:g}] m/s, {len(bifs)} bifurcations")


def merge_branches(results: list[BranchResult]) -> BranchResult:
    """One result from several :func:`orbit_branches` calls over the same speed range
    (e.g. one per Hopf point, run in parallel), laid out as a single call following all
    their Hopf points in that order — the branches numbered in order, their bifurcations
    renumbered, the failures and Hopf points listed together, the cost counters summed.
    A single call shares its cached flows between the branches, so its points agree with
    separate calls' to the shooting's tolerance, not bit for bit.

    Parameters
    ----------
    results : list of BranchResult
        Of the same model and speed range.

    Returns
    -------
    BranchResult
    """
    if not results:
        raise ValueError("no branch results to merge")
    first = results[0]
    if any(r.speed_range != first.speed_range for r in results):
        raise ValueError("branch results over different speed ranges cannot be merged")
    branches, bifs, failures, hopf = [], [], [], []
    counters: dict = {}
    for r in results:
        bifs += [replace(b, branch=b.branch + len(branches)) for b in r.bifurcations]
        branches += r.branches
        failures += r.failures
        hopf += r.hopf
        for k, v in r.diagnostics.counters.items():
            counters[k] = counters.get(k, 0) + v if isinstance(v, int | float) else v
    diag = Diagnostics(converged=all(r.diagnostics.converged for r in results),
                       message=_message(branches, hopf, first.speed_range, bifs),
                       counters=counters)
    return BranchResult(case=first.case, speed_range=first.speed_range, hopf=hopf,
                        branches=branches, bifurcations=bifs, failures=failures,
                        diagnostics=diag, model=first.model)


def hopf_orbit(ctx: Context, wind: float, mode: str | None,
               cont: ContinuationSettings) -> PeriodicOrbit:
    """The orbit at ``wind`` on the branch from the Hopf point of ``mode`` (default: the
    first below ``wind``)."""
    sol, label = hopf_solution(ctx, wind, mode, cont)
    return make_orbit(ctx, sol, label)


def hopf_solution(ctx: Context, wind: float, mode: str | None,
                  cont: ContinuationSettings) -> tuple[Solution, str]:
    """The shooting solution at ``wind`` on the branch from a Hopf point (see
    :func:`hopf_orbit`) and its label (``"hopf:<mode>"``)."""
    grid = np.arange(0.0, wind + 1e-9, 1.0)
    grid = np.unique(np.r_[grid, wind]) if grid.size > 1 else np.array([0.0, wind])
    hopf = hopf_points(ctx.model, grid, modes=[mode] if mode else None)
    if not hopf:
        which = f"of {mode!r} " if mode else ""
        raise ConvergenceError(f"no Hopf point {which}below {wind:g} m/s to start from")
    h = hopf[0]
    _, _, end, last = _follow(ctx, h, h.speed, wind, cont)
    if abs(last.wind - wind) > 1e-9:
        raise ConvergenceError(f"the branch from the Hopf point of {h.label} at {h.speed:.4g} "
                               f"m/s did not reach {wind:g} m/s: {end}")
    return last, f"hopf:{h.label}"


def follow_orbit(line, orbit: PeriodicOrbit, speeds, *, direction: int = 1,
                 continuation: ContinuationSettings | None = None,
                 structure=None) -> BranchResult:
    """Continue the branch through a periodic orbit in wind speed, through its folds.

    The second point is the orbit at a nearby speed (``direction`` says which side); from
    the two the branch is followed by pseudo-arclength continuation until it leaves the
    range, shrinks to the static state (a Hopf point) or reaches the top of the range.

    Parameters
    ----------
    line : Line, SectionLine or Model
    orbit : PeriodicOrbit
        Where the branch starts.
    speeds : (float, float)
        The range [m/s].
    direction : {1, -1}
        First towards higher (1) or lower (-1) wind.
    continuation : ContinuationSettings, optional
    structure : Structure, optional

    Returns
    -------
    BranchResult
        One branch (its ``hopf`` is None).
    """
    lo, hi = _speed_range(speeds)
    if direction not in (1, -1):
        raise CaseError("direction", f"must be 1 or -1, got {direction!r}")
    cont = continuation or ContinuationSettings()
    ctx = Context(as_model(line, structure), orbit.settings)
    model = ctx.model
    T0 = orbit.period
    coords = Coords(model.free, T0 / (2.0 * math.pi))
    m = coords.size
    theta = np.concatenate([np.full(m, 1.0 / (m * _unit(model) ** 2)), [1.0 / T0**2, 1.0]])
    steps = orbit.time.size - 1
    first = newton(ctx, coords, steps, coords.pack(orbit.state, orbit.velocity), T0,
                   orbit.wind, what=f"orbit at {orbit.wind:g} m/s")
    dU = direction * min(cont.max_speed_step, 0.01 * max(orbit.wind, 1.0))
    second = newton(ctx, coords, steps, first.z, first.period, orbit.wind + dU,
                    what=f"orbit at {orbit.wind + dU:g} m/s")
    sols = [first, second]
    points = [_branch_point(ctx, s) for s in sols]
    ys = [np.concatenate([s.z, [s.period, s.wind]]) for s in sols]
    label = f"from {orbit.started_from} at {orbit.wind:g} m/s"
    with progress.task(f"{model.name}: branch {label}", unit="orbit") as bar:
        points, ys, end, _ = _arclength(ctx, coords, theta, points, ys, sols,
                                        lo if direction > 0 else lo + cont.floor_speed, hi,
                                        cont, label, bar)
    b = Branch(label=label, hopf=None, points=points, end=end)
    bifs = _bifurcations(0, b, ys)
    diag = ctx.diagnostics(True, f"{len(points)} orbits, {len(bifs)} bifurcations ({end})",
                           branches=1, points=len(points))
    return BranchResult(case=model.name, speed_range=(lo, hi), hopf=[], branches=[b],
                        bifurcations=bifs, failures=[], diagnostics=diag, model=model)
