"""A span of bundled conductors as a model: the equivalent single-conductor model (a rigid
bundle section at every node, the paper's), or sub-conductors moving between spacers.

The mesh is :attr:`Structure.mesh <icegallop.fem.structure.Structure.mesh>` of the
form-found span (:func:`~icegallop.fem.structure.build_structure`); the wind loads every
sub-conductor at every node that moves; Rayleigh damping fitted to the case's targets
(paper eq. 12). The motion is reported at a quarter and at half of the span (``quarter``,
``mid``) on the bundle sections — the nodes themselves, or with spacers the mean of the
sub-conductors of a station — and the modes are labelled by direction and loops
(:mod:`icegallop.models.labels`).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from icegallop.aero.qst import Aerodynamics
from icegallop.conventions import rotation_deg_from_theta_x
from icegallop.fem.structure import Structure, build_structure
from icegallop.model.line import Line
from icegallop.models.base import GAMMA_GRID, Model, Station
from icegallop.models.damping import fit_rayleigh
from icegallop.models.labels import label_modes
from icegallop.models.spoilers import with_spoilers

#: the stations of a span: name and fraction of the span from its left support
STATIONS = (("quarter", 0.25), ("mid", 0.5))


def span_stations(st: Structure, stations=STATIONS) -> tuple[Station, ...]:
    """Stations along a span: linear interpolation between the bundle sections left and
    right of each (with spacers, every node of those two sections, equally weighted).

    Parameters
    ----------
    st : Structure
    stations : sequence of (name, fraction of span)

    Returns
    -------
    tuple of Station
    """
    out = []
    own = st.own_nodes  # the stations' nodes (a torsional damper's left out)
    sx = st.section_X[:, 0] if st.spacers is None else st.station_x
    for name, frac in stations:
        xs = frac * st.length
        i = int(np.clip(np.searchsorted(sx, xs) - 1, 0, sx.size - 2))
        w = (xs - sx[i]) / (sx[i + 1] - sx[i])
        if st.spacers is None:
            nodes, weights = own[[i, i + 1]], np.array([1.0 - w, w])
        else:
            first = st.spacers.layout.first
            a = own[first[i]:first[i + 1]]
            b = own[first[i + 1]:first[i + 2]]
            nodes = np.r_[a, b]
            weights = np.r_[np.full(a.size, (1.0 - w) / a.size), np.full(b.size, w / b.size)]
        out.append(Station(name, float(xs), nodes.astype(np.int64), weights))
    return tuple(out)


class SpanModel(Model):
    """A span of bundled conductors (with or without spacers), from a
    :class:`~icegallop.model.line.Line`.

    Parameters
    ----------
    line : Line
    structure : Structure, optional
        The form-found span (built from ``line`` when not given).

    Attributes
    ----------
    structure : Structure
        The form-found span (catenary, unstressed lengths, mesh).
    """

    integrator = "newmark"
    energy_modes = "unstable"

    def __init__(self, line: Line, structure: Structure | None = None) -> None:
        st = structure or build_structure(line)
        self.line = line
        self.structure = st
        self.mesh = st.mesh
        aero = Aerodynamics.of(line, st)
        x = st.X[aero.node, 0] - st.X[0, 0]
        self.aero = with_spoilers(aero, line.devices, np.zeros(x.size, dtype=np.int64), x,
                                  [line.span.element_length])
        self.rayleigh = fit_rayleigh(line.damping)
        self.damping_axial = line.damping.axial
        self.stations = span_stations(st)
        self.force_scale = st.force_scale
        self.length_scale = max(st.length, 1.0)
        self.modal_cutoff_hz = 1.0

    @property
    def kind(self) -> str:
        """``"span"``."""
        return "span"

    @property
    def offsets(self) -> np.ndarray:
        """Sub-conductor offsets from the bundle centre ``(0, y, z)`` [m], shape (Nc, 3)."""
        return self.structure.offsets

    @property
    def section_X(self) -> np.ndarray:
        """Bundle-centre positions of the stations at the reference [m], shape (s, 3)."""
        return self.structure.section_X

    def sections(self, values: np.ndarray) -> np.ndarray:
        """Nodal values as the bundle sections' (:meth:`Structure.sections
        <icegallop.fem.structure.Structure.sections>`)."""
        return self.structure.sections(values)

    @property
    def length(self) -> float:
        """Span length [m]."""
        return self.structure.length

    def tensions(self, u: np.ndarray) -> np.ndarray:
        """Axial force of every element of every sub-conductor, shape (e, Nc) [N]."""
        return self.structure.tensions(u)

    def label_modes(self, M, shapes: np.ndarray) -> list:
        """Table-4 labels: direction and loops (:func:`~icegallop.models.labels.label_modes`)."""
        return label_modes(self.structure, M, shapes)

    @cached_property
    def settlement_stations(self) -> dict[str, dict[str, float]]:
        """The no-wind equilibrium at the stations, from the untwisted catenary with the ice
        weight on the conductor axes (zero unless eccentric ice twists the span):
        ``{station: {"vertical_m", "horizontal_m", "rotation_deg"}}``."""
        st = self.structure
        out = {}
        for s in self.stations:
            v = st.interpolate(st.settlement, s.position)
            out[s.name] = {"vertical_m": float(v[2]), "horizontal_m": float(v[1]),
                           "rotation_deg": float(rotation_deg_from_theta_x(v[3]))}
        return out

    def equilibrium_report(self) -> dict:
        """``{"stations": ...}`` of :attr:`settlement_stations`."""
        return {"stations": self.settlement_stations}

    def gravity_summary(self) -> dict[str, float]:
        """Sag [m], horizontal and largest tension of one sub-conductor [N] and its
        unstressed length [m] at the no-wind equilibrium (with eccentric ice the twisted
        one: the sub-conductors' tensions then differ and their mean is reported)."""
        st = self.structure
        t = st.tensions(st.zeros())
        X = st.section_X
        dx, dz = np.diff(X[:, 0]), np.diff(X[:, 2])
        horizontal = t * (dx / np.sqrt(dx**2 + dz**2))[:, None]
        horizontal = horizontal[:, 0] if st.ice is None else horizontal
        return {"sag_m": float(-X[:, 2].min()),
                "horizontal_tension_n": float(horizontal.mean()),
                "max_tension_n": float(t.max()), "conductor_length_m": float(st.l0.sum())}

    def gravity_dataset(self):
        """The hanging span: node heights, element tensions and unstressed lengths."""
        import xarray as xr

        st = self.structure
        X = st.section_X
        xe = 0.5 * (X[1:, 0] + X[:-1, 0])
        return xr.Dataset(
            {"z": ("x", X[:, 2], {"units": "m", "long_name": "height below the supports"}),
             "tension_n": ("x_element", st.chain.tension,
                           {"units": "N", "long_name": "axial force of one sub-conductor"}),
             "unstressed_length_m": ("x_element", st.l0, {"units": "m"})},
            coords={"x": ("x", X[:, 0], {"units": "m"}),
                    "x_element": ("x_element", xe, {"units": "m"})})

    def dominant_component(self, ptp: dict[str, float]) -> str:
        """A span's galloping frequency is read from its vertical motion, whose fundamental
        is the cycle's (the horizontal motion carries the tension's second harmonic)."""
        return "vertical"

    def cycle_scale(self, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
        """The shape scaled to a largest translation of 1 m; γ from 1 mm to 40 m."""
        return shape / np.abs(shape[:, :3]).max(), GAMMA_GRID, "m"
