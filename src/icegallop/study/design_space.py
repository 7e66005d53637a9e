"""The design space of the device search: how a search vector becomes devices.

A search places ``count`` devices of one kind; every kind is one small frozen dataclass
here (:data:`KINDS`), built from the problem (:meth:`of`: its candidate places and the
bounds of its sizes, checked) and telling the search two things only:

:meth:`variables`
    the variables of one device (:class:`Variable`: name, bounds, integer or not; a
    variable whose bounds coincide is fixed and not searched);
:meth:`device`
    the :class:`~icegallop.model.devices.Device` of their values;

and how several devices of one design that land on the same place combine
(:meth:`merged`). The search itself (:mod:`icegallop.study.design`) knows nothing of the
kinds.

``pendulum``
    place (a spacer of a span with spacers, the node at every twentieth of a span
    without; on every phase of a circuit), mass [kg], arm [m];
``mass``
    place, mass [kg];
``interphase``
    place (one of those places that every phase has: the rod needs a node on both
    phases), the phase pair it joins (among the circuit's adjacent pairs,
    :func:`adjacent_pairs`), mass [kg] and (fixed unless given bounds) axial stiffness [N];
``spoiler``
    where it starts (the twentieths of a span, from the left support; on every phase of
    a circuit) and its length as a fraction of the span (continuous, snapped to the same
    twentieths, clipped at the span's end), with the one coefficient table of the search.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from icegallop.errors import CaseError
from icegallop.model.devices import MAX_ARM, MAX_MASS, Device

if TYPE_CHECKING:
    from icegallop.model.line import Line


class DesignProblem(Protocol):
    """What a design space reads of the search's problem
    (:class:`icegallop.study.design.DesignProblem`, which imports this module)."""

    line: Line
    mass_bounds: tuple[float, float] | None
    arm_bounds: tuple[float, float] | None
    stiffness_bounds: tuple[float, float] | None
    length_bounds: tuple[float, float] | None
    coefficients: Any

#: a candidate place: the phase (None on one bundle, and for an interphase spacer, which
#: is on two), the span (from 1) and the distance from its left support [m]
Place = tuple[str | None, int, float]

#: default bounds of a pendulum's or an added mass's mass [kg] (detuning pendulums
#: weigh 5 to 60 kg) and of a pendulum's arm [m] (real ones: 0.2 to 0.6 m)
MASS_BOUNDS = (2.0, 40.0)
ARM_BOUNDS = (0.2, 0.6)
#: default bounds of an interphase spacer's mass [kg]: a composite interphase spacer is a
#: fibreglass rod of 25-40 mm with silicone sheds, 3 to 10 m long between its hinged end
#: fittings, about 1.5 to 3 kg/m with them: some 5 kg for a short light one to 40 kg for
#: a long one between the phases of an EHV circuit
INTERPHASE_MASS_BOUNDS = (5.0, 40.0)
#: default axial stiffness of an interphase spacer [N], fixed (not searched) unless bounds
#: are given: a 30 mm fibreglass core (E about 45 GPa) has EA = pi 0.015^2 45e9 = 3.2e7 N;
#: over 3 to 10 m that is 3e6 to 1e7 N/m, three orders above what a span's conductors
#: offer against a midspan point (the tension over a quarter span, some 1e3 N/m per
#: sub-conductor), so any real rod is practically rigid and the stiffness a variable the
#: objective hardly sees: searching it would only enlarge the population
INTERPHASE_STIFFNESS = 3.2e7
#: default bounds of a spoiler's length as a fraction of its span: from one twentieth
#: (the grid of its ends) to the whole span (spoilers are fitted over a third of a span
#: or more in practice; the search may find less is as good)
LENGTH_BOUNDS = (0.05, 1.0)
#: the grid of a spoiler's ends and of the places of a span without spacers: every
#: twentieth of the span (to the nearest node)
GRID = 20


@dataclass(frozen=True)
class Variable:
    """One variable of one device.

    Attributes
    ----------
    name : str
    low, high : float
        Its bounds (equal: fixed, not searched).
    integer : bool
        An index (of a place, of a phase pair).
    """

    name: str
    low: float
    high: float
    integer: bool = False

    @property
    def fixed(self) -> bool:
        """Whether it is not searched (its bounds coincide)."""
        return self.low == self.high


def _checked(key: str, bounds: tuple[float, float], low: float, high: float,
             what: str) -> tuple[float, float]:
    """Bounds ``lo <= hi`` within ``[low, high]``, or a CaseError naming ``key``."""
    lo, hi = (float(b) for b in bounds)
    if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high):
        raise CaseError(key, f"bounds must satisfy {low:g} <= LOW <= HIGH <= {high:g} "
                             f"({what}), got {lo:g}:{hi:g}")
    return lo, hi


# ----------------------------------------------------------------------------- places
def _bundles(line: Line) -> list[tuple[str | None, Line]]:
    """Every phase of a circuit as a line of its own (phase None: one bundle)."""
    return ([(p.name, line.phase_line(i)) for i, p in enumerate(line.phases)]
            or [(None, line)])


def grid(span) -> tuple[float, ...]:
    """The positions of a span's :data:`GRID` twentieths, to the nearest node, from the
    left support to the right one inclusive [m]."""
    n = span.n_elements
    step = max(1, round(n / GRID))
    return (*(span.length * k / n for k in range(0, n, step)), float(span.length))


def clamp_places(line: Line) -> tuple[Place, ...]:
    """Where a device clamped to a bundle can sit: every spacer of a span with spacers,
    the interior twentieths of a span without; on every phase of a circuit."""
    out: list[Place] = []
    for phase, one in _bundles(line):
        for i, sp in enumerate(one.all_spans):
            spacers = one.span_spacers(i)
            if spacers is not None:
                out += [(phase, i + 1, float(x)) for x in spacers.layout_positions(sp.length)]
            else:
                out += [(phase, i + 1, x) for x in grid(sp)[1:-1]]
    return tuple(out)


def common_places(line: Line) -> tuple[Place, ...]:
    """The places every phase of a circuit has (those of the first phase that each other
    phase has too, to 1e-6 m), phase None: where an interphase spacer can sit."""
    mine: dict[str | None, set] = {}
    for phase, span, x in clamp_places(line):
        mine.setdefault(phase, set()).add((span, round(x, 6)))
    first = line.phases[0].name
    return tuple((None, span, x) for phase, span, x in clamp_places(line)
                 if phase == first and all((span, round(x, 6)) in s for s in mine.values()))


def adjacent_pairs(line: Line) -> tuple[tuple[str, str], ...]:
    """The pairs of a circuit's phases an interphase spacer may join: the neighbours.

    Two phases are neighbours unless a third lies inside the circle whose diameter joins
    their attachments at the supports (the Gabriel graph of the attachments): a third
    phase there sees them under an obtuse angle, so it lies between them and a rod from
    one to the other would pass it closer than either end, through its clearance. A
    vertical circuit A, B, C gives A-B and B-C (A-C would pass through B); a triangle
    gives its three sides. No parameter to choose, and no rod a line would not have.
    """
    at = [(p.name, p.y, p.z) for p in line.phases]
    out = []
    for i, (a, ya, za) in enumerate(at):
        for b, yb, zb in at[i + 1:]:
            my, mz, r = 0.5 * (ya + yb), 0.5 * (za + zb), 0.5 * math.hypot(yb - ya, zb - za)
            between = any(math.hypot(yc - my, zc - mz) < r * (1.0 - 1e-9)
                          for c, yc, zc in at if c not in (a, b))
            if not between:
                out.append((a, b))
    return tuple(out)


def _place(places: tuple[Place, ...], v: float) -> Place:
    return places[round(float(v))]


def _place_variable(places: tuple[Place, ...]) -> Variable:
    return Variable("place", 0.0, len(places) - 1.0, integer=True)


def _no_places(places: tuple[Place, ...], why: str) -> None:
    if not places:
        raise CaseError("--device", why)


# ----------------------------------------------------------------------------- kinds
@dataclass(frozen=True)
class Pendulum:
    """Detuning pendulums: place, mass, arm."""

    name: ClassVar[str] = "pendulum"
    #: the problem's fields it reads (the others must be left unset)
    options: ClassVar[tuple[str, ...]] = ("mass_bounds", "arm_bounds")
    places: tuple[Place, ...]
    mass: tuple[float, float] = MASS_BOUNDS
    arm: tuple[float, float] = ARM_BOUNDS

    @classmethod
    def of(cls, problem: DesignProblem) -> Pendulum:
        """The space of ``problem`` (its bounds checked)."""
        places = clamp_places(problem.line)
        _no_places(places, "the line has no place for a device (no spacer and no interior "
                           "node)")
        arm = _checked("--arm", problem.arm_bounds or ARM_BOUNDS, 1e-3, MAX_ARM,
                       "an arm's length, m")
        return cls(places, _mass(problem, MASS_BOUNDS), arm)

    def variables(self) -> tuple[Variable, ...]:
        """Place, mass [kg], arm [m]."""
        return (_place_variable(self.places), Variable("mass", *self.mass),
                Variable("arm", *self.arm))

    def device(self, v: dict[str, float], key: str) -> Device:
        """The pendulum of the values ``v``."""
        phase, span, x = _place(self.places, v["place"])
        return Device(type="pendulum", span=span, position=x, phase=phase,
                      mass=float(v["mass"]), arm=float(v["arm"]), key=key)

    @staticmethod
    def merged(devices: list[Device]) -> tuple[Device, ...]:
        """Pendulums on one place: one of their summed mass at the mean arm weighted by
        mass (the same rotary inertia about the clamp to first order)."""
        out = []
        for group in _grouped(devices, lambda d: (d.phase, d.span, d.position)):
            m = sum(d.mass for d in group)
            arm = sum(d.mass * d.arm for d in group) / m if m > 0 else group[0].arm
            out.append(dataclasses.replace(group[0], mass=m, arm=arm))
        return tuple(out)

    def spec(self) -> dict:
        """What the space adds to the journal's identity."""
        return {"mass_bounds": list(self.mass), "arm_bounds": list(self.arm)}

    @staticmethod
    def describe(d: dict) -> str:
        """One device of a design's JSON in words."""
        return f"{_on(d)}span {d['span']} at {d['position']:g} m: {d['mass']:.2f} kg, arm " \
               f"{d['arm']:.3f} m"


@dataclass(frozen=True)
class AddedMass:
    """Added masses: place, mass."""

    name: ClassVar[str] = "mass"
    options: ClassVar[tuple[str, ...]] = ("mass_bounds",)
    places: tuple[Place, ...]
    mass: tuple[float, float] = MASS_BOUNDS

    @classmethod
    def of(cls, problem: DesignProblem) -> AddedMass:
        """The space of ``problem``."""
        places = clamp_places(problem.line)
        _no_places(places, "the line has no place for a device (no spacer and no interior "
                           "node)")
        return cls(places, _mass(problem, MASS_BOUNDS))

    def variables(self) -> tuple[Variable, ...]:
        """Place, mass [kg]."""
        return (_place_variable(self.places), Variable("mass", *self.mass))

    def device(self, v: dict[str, float], key: str) -> Device:
        """The added mass of the values ``v``."""
        phase, span, x = _place(self.places, v["place"])
        return Device(type="mass", span=span, position=x, phase=phase, mass=float(v["mass"]),
                      key=key)

    @staticmethod
    def merged(devices: list[Device]) -> tuple[Device, ...]:
        """Masses on one place: one of their summed mass."""
        return tuple(dataclasses.replace(g[0], mass=sum(d.mass for d in g))
                     for g in _grouped(devices, lambda d: (d.phase, d.span, d.position)))

    def spec(self) -> dict:
        """What the space adds to the journal's identity (the arm's default bounds too, as
        the journals of added masses have always held them)."""
        return {"mass_bounds": list(self.mass), "arm_bounds": list(ARM_BOUNDS)}

    @staticmethod
    def describe(d: dict) -> str:
        """One device of a design's JSON in words."""
        return f"{_on(d)}span {d['span']} at {d['position']:g} m: {d['mass']:.2f} kg"


@dataclass(frozen=True)
class Interphase:
    """Interphase spacers: place, phase pair, mass, axial stiffness."""

    name: ClassVar[str] = "interphase"
    options: ClassVar[tuple[str, ...]] = ("mass_bounds", "stiffness_bounds")
    places: tuple[Place, ...]
    pairs: tuple[tuple[str, str], ...]
    mass: tuple[float, float] = INTERPHASE_MASS_BOUNDS
    stiffness: tuple[float, float] = (INTERPHASE_STIFFNESS, INTERPHASE_STIFFNESS)

    @classmethod
    def of(cls, problem: DesignProblem) -> Interphase:
        """The space of ``problem`` (a circuit)."""
        line = problem.line
        if len(line.phases) < 2:
            raise CaseError("--device", "interphase spacers join two phases: the case needs "
                                        "[[phase]] entries (two or more)")
        places = common_places(line)
        _no_places(places, "the phases have no place in common (no spacer or twentieth of "
                           "a span that every phase has)")
        st = _checked("--stiffness", problem.stiffness_bounds
                      or (INTERPHASE_STIFFNESS, INTERPHASE_STIFFNESS), 1.0, 1e12,
                      "a rod's axial stiffness EA, N, positive")
        return cls(places, adjacent_pairs(line), _mass(problem, INTERPHASE_MASS_BOUNDS), st)

    def variables(self) -> tuple[Variable, ...]:
        """Place, pair (an index into :attr:`pairs`), mass [kg], axial stiffness [N]."""
        return (_place_variable(self.places),
                Variable("pair", 0.0, len(self.pairs) - 1.0, integer=True),
                Variable("mass", *self.mass), Variable("axial_stiffness", *self.stiffness))

    def device(self, v: dict[str, float], key: str) -> Device:
        """The interphase spacer of the values ``v``."""
        _, span, x = _place(self.places, v["place"])
        return Device(type="interphase", span=span, position=x,
                      phases=self.pairs[round(float(v["pair"]))], mass=float(v["mass"]),
                      axial_stiffness=float(v["axial_stiffness"]), key=key)

    @staticmethod
    def merged(devices: list[Device]) -> tuple[Device, ...]:
        """Rods between the same phases at one place: one rod of their summed mass and
        axial stiffness (bars side by side)."""
        return tuple(dataclasses.replace(g[0], mass=sum(d.mass for d in g),
                                         axial_stiffness=sum(d.axial_stiffness for d in g))
                     for g in _grouped(devices, lambda d: (d.phases, d.span, d.position)))

    def spec(self) -> dict:
        """What the space adds to the journal's identity."""
        return {"mass_bounds": list(self.mass), "stiffness_bounds": list(self.stiffness),
                "pairs": [list(p) for p in self.pairs]}

    @staticmethod
    def describe(d: dict) -> str:
        """One device of a design's JSON in words."""
        a, b = d["phases"]
        return f"{a}-{b}, span {d['span']} at {d['position']:g} m: {d['mass']:.2f} kg, EA " \
               f"{d['axial_stiffness']:.3g} N"


@dataclass(frozen=True)
class Spoiler:
    """Air-flow spoilers: start, length, with the search's coefficient table."""

    name: ClassVar[str] = "spoiler"
    options: ClassVar[tuple[str, ...]] = ("coefficients", "length_bounds")
    #: where a spoiler may start: every grid point of every span but its right end
    places: tuple[Place, ...]
    #: every span's grid, by (phase, span)
    grids: dict[tuple[str | None, int], tuple[float, ...]]
    coefficients: str
    length: tuple[float, float] = LENGTH_BOUNDS

    @classmethod
    def of(cls, problem: DesignProblem) -> Spoiler:
        """The space of ``problem`` (its table read now)."""
        from icegallop.aero.table import load_table

        c = problem.coefficients
        if c is None or c == "":
            raise CaseError("--coefficients", "a spoiler search needs the coefficient table "
                                              "of the conductor with the spoiler (a built-in "
                                              "name or a CSV path)")
        if not isinstance(c, str):  # the journal and the workers take the table by name
            raise CaseError("--coefficients", f"must be a built-in table's name or a CSV "
                                              f"path, got {c!r}")
        try:
            load_table(c)
        except CaseError as exc:
            raise CaseError("--coefficients", exc.problem) from None
        grids = {(phase, i + 1): grid(sp) for phase, one in _bundles(problem.line)
                 for i, sp in enumerate(one.all_spans)}
        places = tuple((phase, span, x) for (phase, span), g in grids.items() for x in g[:-1])
        length = _checked("--length", problem.length_bounds or LENGTH_BOUNDS, 1e-9, 1.0,
                          "a fraction of the span")
        return cls(places, grids, c, length)

    def variables(self) -> tuple[Variable, ...]:
        """Start (an index into :attr:`places`) and length (a fraction of the span)."""
        return (_place_variable(self.places), Variable("length", *self.length))

    def device(self, v: dict[str, float], key: str) -> Device:
        """The spoiler of the values ``v``: from its start over the grid points nearest
        ``length`` of the span on (at least one interval), to the span's end at most."""
        phase, span, x = _place(self.places, v["place"])
        g = self.grids[(phase, span)]
        i = g.index(x)
        n = len(g) - 1
        j = min(i + max(1, round(float(v["length"]) * n)), n)
        return Device(type="spoiler", span=span, position=x, end=g[j], phase=phase,
                      coefficients=self.coefficients, key=key)

    @staticmethod
    def merged(devices: list[Device]) -> tuple[Device, ...]:
        """Spoilers that overlap or touch on one span of one phase: one over their union
        (they have the same table, and a point of the model has one table: a spoiler
        wound over another is not another profile)."""
        out = []
        for group in _grouped(devices, lambda d: (d.phase, d.span)):
            group = sorted(group, key=lambda d: d.position)
            cur = group[0]
            for d in group[1:]:
                if d.position <= cur.end:
                    cur = dataclasses.replace(cur, end=max(cur.end, d.end))
                else:
                    out.append(cur)
                    cur = d
            out.append(cur)
        return tuple(out)

    def spec(self) -> dict:
        """What the space adds to the journal's identity: the table by name and, for a
        file, by content (an edited file is another search)."""
        c = self.coefficients
        digest = hashlib.sha256(Path(c).read_bytes()).hexdigest()[:16] \
            if Path(c).is_file() else None
        return {"coefficients": c, "table_sha256": digest,
                "length_bounds": list(self.length)}

    @staticmethod
    def describe(d: dict) -> str:
        """One device of a design's JSON in words."""
        return f"{_on(d)}span {d['span']} from {d['position']:g} m to {d['end']:g} m " \
               f"({d['coefficients']})"


def _mass(problem: DesignProblem, default: tuple[float, float]) -> tuple[float, float]:
    return _checked("--mass", problem.mass_bounds or default, 0.0, MAX_MASS,
                    "a device's mass, kg")


def _grouped(devices: list[Device], key) -> list[list[Device]]:
    by: dict[Any, list[Device]] = {}
    for d in devices:
        by.setdefault(key(d), []).append(d)
    return list(by.values())


def _on(d: dict) -> str:
    return f"phase {d['phase']}, " if d.get("phase") else ""


#: what a search may place, by the name of ``--device``
KINDS: dict[str, type] = {k.name: k for k in (Pendulum, AddedMass, Interphase, Spoiler)}
#: the options of a problem some kind reads, with the command-line option naming each
OPTIONS = {"mass_bounds": "--mass", "arm_bounds": "--arm", "stiffness_bounds": "--stiffness",
           "length_bounds": "--length", "coefficients": "--coefficients"}


__all__ = ["ARM_BOUNDS", "INTERPHASE_MASS_BOUNDS", "INTERPHASE_STIFFNESS", "KINDS",
           "LENGTH_BOUNDS", "MASS_BOUNDS", "OPTIONS", "AddedMass", "Interphase", "Pendulum",
           "Spoiler", "Variable", "adjacent_pairs", "clamp_places", "common_places", "grid"]
