"""Anti-galloping devices fitted to a line: ``[[device]]`` entries of a case.

A device sits on the bundle at one place of one span (on a spacer, or on the equivalent
model's section node) and is rigidly clamped to it (a torsional damper: hinged to it):

``type = "pendulum"`` — a detuning pendulum
    a mass ``mass`` at the end of an arm of length ``arm`` from the clamp, hanging down
    (``direction = 0``) or turned by ``direction`` degrees about the line (positive:
    towards ``+y``, downwind, for a positive rotation ``θx`` of the arm). Clamped to the
    bundle, it adds the rotary inertia ``m r²`` about the clamp and, through its weight
    on the lever arm, the gravity stiffness ``m g r cos(direction)``; turned off the
    vertical its weight twists the span by ``m g r sin(direction)`` over the span's
    torsional stiffness there.
``type = "mass"`` — an added mass
    ``mass`` at the bundle centre with the rotary inertia ``rotary_inertia`` about the line
    (e.g. a heavier spacer, or a ring of lead on a clamp).
``type = "torsional_damper"`` — a tuned torsional damper
    a body of ``mass`` turning about the line on its own hinge at the bundle centre, held
    by an elastomer joint of torsional ``stiffness`` [N·m/rad] and ``damping``
    [N·m·s/rad] about the line (or the ``frequency`` [Hz] and ``damping_ratio`` it is
    tuned to); its centre of mass ``arm`` from the hinge (0: a balanced rotor), hanging
    down or turned by ``direction`` as a pendulum's, its ``rotary_inertia`` about the
    hinge [kg·m²]. Unlike the clamped devices it has a rotation of its own: the
    bundle's twist drives it through the joint, whose dashpot takes energy from the
    twist (a tuned mass damper on the torsional modes). ``frequency`` is its own
    frequency on a bundle held still, ``√((k + m g r cos φ)/J)/2π``, and
    ``damping_ratio`` its joint's ``c/(2 J ω)`` at that frequency.
``type = "interphase"`` — an interphase spacer
    an insulating rod between the bundle centres of two ``phases`` of a circuit at the same
    place, hinged at both ends: a bar of axial stiffness ``axial_stiffness`` (N; in
    tension and in compression) and ``mass``, half of which hangs on either end, unstressed
    at the phases' no-wind positions.

``type = "spoiler"`` — an air-flow spoiler
    from ``position`` to ``end`` (m from the span's left support) the conductor carries
    a spoiler (a helical rod that breaks up the flow over the ice) and the wind sees the
    coefficient table ``coefficients`` there instead of the ice's (the same reference
    diameter, the same angle of attack); no mass.

In a circuit of several phases a pendulum, an added mass, a torsional damper or a
spoiler names its
``phase`` (default: the first).

Devices are fitted after the line is strung: the tension or sag of the case is that of
the line without them, their weight then loads it (the unstressed lengths kept) and the
no-wind equilibrium with them is the reference of every analysis.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from icegallop.errors import CaseError

#: device types and the keys each takes besides ``type``, ``span`` and ``position``
DEVICE_KEYS: dict[str, tuple[str, ...]] = {
    "pendulum": ("mass", "arm", "direction"),
    "mass": ("mass", "rotary_inertia"),
    "interphase": ("phases", "mass", "axial_stiffness"),
    "spoiler": ("end", "coefficients"),
    "torsional_damper": ("mass", "arm", "direction", "rotary_inertia", "stiffness",
                         "damping", "frequency", "damping_ratio"),
}
#: the keys of a torsional damper's joint: either its stiffness and damping or the
#: frequency and damping ratio it is tuned to
JOINT_KEYS = ("stiffness", "damping", "frequency", "damping_ratio")
#: largest arm of a detuning pendulum [m] (real ones: 0.2 to 0.6 m)
MAX_ARM = 2.0
#: largest mass of one device [kg] (detuning pendulums: 5 to 60 kg)
MAX_MASS = 500.0


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise CaseError(key, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise CaseError(key, f"must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class Device:
    """One anti-galloping device (see the module).

    Parameters
    ----------
    type : {"pendulum", "mass", "torsional_damper", "interphase", "spoiler"}
    span : int
        The span it is on, from 1 (left to right; a single ``[span]`` is span 1).
    position : float
        Distance from the span's left support [m]: at a spacer on a span with spacers, at
        a node of the span otherwise (none on a rigid section, which has no span).
    mass : float
        [kg] (0 allowed: a device that changes nothing).
    arm : float
        Pendulum (torsional damper): from the clamp (the hinge) on the bundle axis to the
        mass's centre [m] (a damper's may be 0: a balanced rotor).
    direction : float
        Pendulum or torsional damper: the arm's angle from hanging straight down, about
        the line [deg].
    rotary_inertia : float
        Added mass: its rotary inertia about the bundle axis [kg·m²]. Torsional damper:
        its rotary inertia about its hinge (the bundle axis), ``J₀ + m r²`` with ``J₀``
        its own about its centre of mass, which must be positive [kg·m²].
    stiffness, damping : float, optional
        Torsional damper: its joint's torsional stiffness [N·m/rad] (``inf``: rigid) and
        damping [N·m·s/rad] about the line.
    frequency, damping_ratio : float, optional
        Torsional damper, instead of ``stiffness`` and ``damping``: its own frequency on a
        bundle held still [Hz] and its joint's damping ratio at it (see the module).
    phase : str, optional
        Pendulum, added mass or torsional damper in a circuit: the phase it is on
        (default: the first).
    phases : tuple of str
        Interphase spacer: the two phases it joins.
    axial_stiffness : float
        Interphase spacer: ``EA`` of the rod [N].
    end : float
        Spoiler: where it ends [m from the span's left support] (it starts at
        ``position``).
    coefficients : str or PolynomialLaw
        Spoiler: the table of the conductor with the spoiler (a built-in name or a CSV
        path, as ``[ice] coefficients``).
    key : str
        The entry's name in messages (``device2``).
    """

    type: str
    position: float | None = None
    span: int = 1
    mass: float = 0.0
    arm: float = 0.0
    direction: float = 0.0
    rotary_inertia: float = 0.0
    phase: str | None = None
    phases: tuple[str, ...] | None = None
    axial_stiffness: float = 0.0
    end: float | None = None
    coefficients: Any = None
    stiffness: float | None = None
    damping: float | None = None
    frequency: float | None = None
    damping_ratio: float | None = None
    key: str = field(default="device", compare=False, repr=False,
                     metadata={"internal": True})

    def __post_init__(self) -> None:
        k = self.key
        if self.type not in DEVICE_KEYS:
            raise CaseError(f"{k}.type", f"must be one of {', '.join(map(repr, DEVICE_KEYS))}, "
                                         f"got {self.type!r}")
        s = self.span
        if isinstance(s, bool) or not isinstance(s, int) or s < 1:
            raise CaseError(f"{k}.span", f"must be a span number from 1, got {s!r}")
        if self.position is not None:
            object.__setattr__(self, "position", _number(f"{k}.position", self.position))
        m = _number(f"{k}.mass", self.mass)
        if m < 0.0:
            raise CaseError(f"{k}.mass", f"must not be negative, got {m:g} kg")
        if m > MAX_MASS:
            raise CaseError(f"{k}.mass", f"{m:g} kg on one clamp is more than any device "
                                         f"(icegallop takes up to {MAX_MASS:g} kg)")
        object.__setattr__(self, "mass", m)
        if self.type in ("pendulum", "torsional_damper"):
            a = _number(f"{k}.arm", self.arm)
            if not (0.0 < a <= MAX_ARM or (a == 0.0 and self.type == "torsional_damper")):
                low = "[0" if self.type == "torsional_damper" else "(0"
                raise CaseError(f"{k}.arm", f"must be a length in {low}, {MAX_ARM:g}] m, got "
                                            f"{a:g}")
            object.__setattr__(self, "arm", a)
            d = _number(f"{k}.direction", self.direction)
            if abs(d) >= 90.0:
                raise CaseError(f"{k}.direction", f"must be within (-90, 90) deg of hanging "
                                                  f"down, got {d:g} (an arm above the clamp "
                                                  "topples)")
            object.__setattr__(self, "direction", d)
            if self.type == "torsional_damper":
                self._check_joint()
        elif self.type == "mass":
            j = _number(f"{k}.rotary_inertia", self.rotary_inertia)
            if j < 0.0:
                raise CaseError(f"{k}.rotary_inertia", f"must not be negative, got {j:g}")
            object.__setattr__(self, "rotary_inertia", j)
        elif self.type == "spoiler":
            if self.position is None or self.end is None:
                raise CaseError(f"{k}.end", "a spoiler needs where it starts (position) and "
                                            "where it ends (end), in m from the span's left "
                                            "support")
            e = _number(f"{k}.end", self.end)
            if not e > self.position:
                raise CaseError(f"{k}.end", f"must lie beyond the start ({self.position:g} m), "
                                            f"got {e:g}")
            object.__setattr__(self, "end", e)
            c = self.coefficients
            if isinstance(c, Mapping):
                from icegallop.aero.polynomial import PolynomialLaw

                c = PolynomialLaw.from_mapping(c, f"{k}.coefficients")
                object.__setattr__(self, "coefficients", c)
            if not (hasattr(c, "table") or (isinstance(c, str) and c)):
                raise CaseError(f"{k}.coefficients", "a spoiler needs the coefficient table "
                                                     "of the conductor with it (a built-in "
                                                     "name or a CSV path)")
            if m != 0.0:
                raise CaseError(f"{k}.mass", "a spoiler's mass is not modelled (give an "
                                             "added mass beside it)")
        else:
            ph = self.phases
            if isinstance(ph, list):
                ph = tuple(ph)
            if not (isinstance(ph, tuple) and len(ph) == 2
                    and all(isinstance(p, str) for p in ph)):
                raise CaseError(f"{k}.phases", f"must name the two phases it joins, e.g. "
                                               f"[\"A\", \"B\"], got {self.phases!r}")
            if ph[0] == ph[1]:
                raise CaseError(f"{k}.phases", f"ties phase {ph[0]!r} to itself")
            object.__setattr__(self, "phases", ph)
            ea = _number(f"{k}.axial_stiffness", self.axial_stiffness)
            if ea <= 0.0:
                raise CaseError(f"{k}.axial_stiffness", f"must be positive (N), got {ea:g}")
            object.__setattr__(self, "axial_stiffness", ea)
            if self.phase is not None:
                raise CaseError(f"{k}.phase", "does not apply to an interphase spacer (it "
                                              "names its two phases)")
        if self.phase is not None and not isinstance(self.phase, str):
            raise CaseError(f"{k}.phase", f"must be a phase's name, got {self.phase!r}")
        if self.type != "interphase" and self.phases is not None:
            raise CaseError(f"{k}.phases", f"does not apply to a {self.type!r} device")
        for name in ("end", "coefficients", *JOINT_KEYS):
            if name not in DEVICE_KEYS[self.type] and getattr(self, name) is not None:
                raise CaseError(f"{k}.{name}", f"does not apply to a {self.type!r} device "
                                               f"(its keys: type, span, position, "
                                               f"{', '.join(DEVICE_KEYS[self.type])})")
        for name in ("arm", "direction", "rotary_inertia", "axial_stiffness"):
            if name not in DEVICE_KEYS[self.type] and getattr(self, name) != 0.0:
                raise CaseError(f"{k}.{name}", f"does not apply to a {self.type!r} device "
                                               f"(its keys: type, span, position, "
                                               f"{', '.join(DEVICE_KEYS[self.type])})")

    def _check_joint(self) -> None:
        """A torsional damper's rotary inertia and joint (see the class)."""
        k = self.key
        m = self.mass
        j = _number(f"{k}.rotary_inertia", self.rotary_inertia)
        if m == 0.0 and j == 0.0:  # nothing on the joint: a device that changes nothing
            pass
        elif m == 0.0:
            raise CaseError(f"{k}.mass", "a torsional damper with a rotary inertia is a body "
                                         "with a mass: give it (kg)")
        elif not j > m * self.arm ** 2:
            raise CaseError(f"{k}.rotary_inertia",
                            f"must exceed m r² = {m * self.arm ** 2:.4g} kg·m² (the inertia "
                            f"about the hinge of {m:g} kg at {self.arm:g} m, plus the body's "
                            f"own about its centre of mass), got {j:g}")
        object.__setattr__(self, "rotary_inertia", j)
        given = {n: getattr(self, n) for n in JOINT_KEYS if getattr(self, n) is not None}
        for n, v in given.items():
            v = float("inf") if n == "stiffness" and v == float("inf") else \
                _number(f"{k}.{n}", v)
            if v < 0.0 or (n == "frequency" and v == 0.0):
                sign = "positive" if n == "frequency" else "zero or positive"
                raise CaseError(f"{k}.{n}", f"must be {sign}, got {v:g}")
            object.__setattr__(self, n, v)
        if "stiffness" in given and "frequency" in given:
            raise CaseError(f"{k}.frequency", "give the joint's stiffness (and damping) or the "
                                              "frequency (and damping ratio) it is tuned to, "
                                              "not both")
        if "stiffness" not in given and "frequency" not in given:
            raise CaseError(f"{k}.stiffness", "a torsional damper needs its joint: stiffness "
                                              "[N·m/rad] and damping [N·m·s/rad], or the "
                                              "frequency [Hz] and damping_ratio it is tuned to")
        if "stiffness" in given and "damping_ratio" in given:
            raise CaseError(f"{k}.damping_ratio", "goes with frequency (with stiffness give "
                                                  "damping, N·m·s/rad)")
        if "frequency" in given and "damping" in given:
            raise CaseError(f"{k}.damping", "goes with stiffness (with frequency give "
                                            "damping_ratio)")
        if math.isinf(self.stiffness or 0.0) and (self.damping or 0.0) > 0.0:
            raise CaseError(f"{k}.damping", "a rigid joint (stiffness = inf) does not move: "
                                            "its dashpot would do nothing")

    def joint(self, gravity: float) -> tuple[float, float]:
        """A torsional damper's joint: its stiffness [N·m/rad] (``inf``: rigid) and damping
        [N·m·s/rad] about the line, from the keys given (``frequency`` and
        ``damping_ratio`` through ``ω² J = k + m g r cos φ`` and ``c = 2 ζ J ω``).

        Raises
        ------
        CaseError
            ``deviceN.frequency`` below what the arm's weight alone gives, or
            ``deviceN.stiffness`` zero on a balanced damper.
        """
        J = self.rotary_inertia
        weight = self.mass * gravity * self.arm * math.cos(math.radians(self.direction))
        if self.frequency is None:
            if not self.stiffness + weight > 0.0:
                raise CaseError(f"{self.key}.stiffness", "zero with a balanced damper (arm "
                                                         "0) holds nothing: the damper "
                                                         "would spin freely")
            return float(self.stiffness), float(self.damping or 0.0)
        w = 2.0 * math.pi * self.frequency
        k = w * w * J - weight
        if k < 0.0:
            own = math.sqrt(weight / J) / (2.0 * math.pi)
            raise CaseError(f"{self.key}.frequency",
                            f"{self.frequency:g} Hz is below the {own:.4g} Hz the arm's "
                            "weight alone gives (the joint's stiffness would be negative)")
        return k, 2.0 * (self.damping_ratio or 0.0) * J * w

    @property
    def offset(self) -> tuple[float, float, float]:
        """Centre of the device's mass from the bundle axis in the untwisted section [m]."""
        if self.type not in ("pendulum", "torsional_damper"):
            return (0.0, 0.0, 0.0)
        d = math.radians(self.direction)
        return (0.0, self.arm * math.sin(d), -self.arm * math.cos(d))


#: the devices clamped to the bundle (material points and bodies of the mesh)
CLAMPED = ("pendulum", "mass")


def clamped(devices) -> tuple[Device, ...]:
    """The devices clamped to the bundle: pendulums and added masses."""
    return tuple(d for d in devices if d.type in CLAMPED)


def hinged(devices) -> tuple[Device, ...]:
    """The devices turning on a joint of their own: torsional dampers (those with a mass:
    a massless one holds nothing)."""
    return tuple(d for d in devices if d.type == "torsional_damper" and d.mass > 0.0)


def spoilers(devices) -> tuple[Device, ...]:
    """The air-flow spoilers."""
    return tuple(d for d in devices if d.type == "spoiler")


def check_devices(devices, spans: list[float], phases: tuple[str, ...] = ()
                  ) -> tuple[Device, ...]:
    """The devices of a line with ``spans`` (their lengths [m]), each inside its span and
    on phases that exist (``phases``: the names of a circuit's phases, none for one
    bundle).

    Raises
    ------
    CaseError
        Naming ``deviceN.span``, ``deviceN.position``, ``deviceN.phase`` or
        ``deviceN.phases``.
    """
    out = tuple(devices)
    for d in out:
        if not isinstance(d, Device):
            raise CaseError("device", "must be [[device]] entries")
        if d.type == "interphase" and not phases:
            raise CaseError(f"{d.key}.type", "an interphase spacer joins two phases: the "
                                             "case needs [[phase]] entries")
        for p in (d.phases or ()) + ((d.phase,) if d.phase is not None else ()):
            if p not in phases:
                which = "phases" if d.phases else "phase"
                raise CaseError(f"{d.key}.{which}", f"no phase {p!r} (phases: "
                                                    f"{', '.join(phases) or 'none'})")
        if d.span > len(spans):
            raise CaseError(f"{d.key}.span", f"span {d.span} does not exist (the line has "
                                             f"{len(spans)} span{'s' * (len(spans) > 1)})")
        length = spans[d.span - 1]
        if d.position is None:
            raise CaseError(f"{d.key}.position", "missing required key (the distance from "
                                                 "the span's left support, m)")
        if not 0.0 < d.position < length and not (d.type == "spoiler" and d.position == 0.0):
            raise CaseError(f"{d.key}.position", f"{d.position:g} m is not inside span "
                                                 f"{d.span} (0 to {length:g} m)")
        if d.end is not None and d.end > length:
            raise CaseError(f"{d.key}.end", f"{d.end:g} m is beyond span {d.span} (0 to "
                                            f"{length:g} m)")
    return out


def check_section_devices(devices) -> tuple[Device, ...]:
    """The devices of a rigid section: on its one node, so without span or position.

    Raises
    ------
    CaseError
        Naming ``deviceN.position`` or ``deviceN.span``.
    """
    out = tuple(devices)
    for d in out:
        if not isinstance(d, Device):
            raise CaseError("device", "must be [[device]] entries")
        if d.position is not None:
            raise CaseError(f"{d.key}.position", "does not apply to a rigid section (its "
                                                 "devices sit on its one node)")
        if d.span != 1:
            raise CaseError(f"{d.key}.span", "does not apply to a rigid section (it has no "
                                             "spans)")
        if d.type == "torsional_damper":
            raise CaseError(f"{d.key}.type", "a torsional damper turns on a node of its own "
                                             "pinned to the bundle, which the rigid "
                                             "section's integrator does not take: model it on "
                                             "a span")
        if d.direction != 0.0:
            raise CaseError(f"{d.key}.direction", "a rigid section takes hanging pendulums "
                                                  "only (its springs' rest is the no-wind "
                                                  "equilibrium: a turned arm would move it)")
    return out
