"""A circuit as a model: several phases on the same supports, with interphase spacers.

Each phase (:class:`~icegallop.model.line.Phase`) is built as the line it would be alone
(:meth:`Line.phase_line <icegallop.model.line.Line.phase_line>`: a span or a line section,
with its spacers, ice and devices) and moved to its attachment ``(y, z)``; the circuit's
mesh is the union of theirs, so that a phase alone and the same phase in a circuit without
interphase spacers are the same equations. An interphase spacer
(:class:`~icegallop.model.devices.Device` of type ``interphase``) is a string between
material points at the two phases' bundle centres, unstressed at their no-wind
positions; its weight, half at either end, settles the circuit (the new no-wind
equilibrium is the reference).

The wind loads every phase with its own ice's tables, angle and conductor diameter. The
force-law kernel takes an ice angle per loaded point but one diameter: a phase whose
diameter ``D`` differs from the first phase's ``D₁`` gets its tables re-expressed in it —
``C_D, C_L`` times ``D/D₁``, ``C_M`` times ``(D/D₁)²`` — which gives its forces exactly.
There is no aerodynamic interference (wake) between phases.

Nodes are numbered phase after phase (a block-tridiagonal or banded tangent as each
phase's); with interphase spacers they are interleaved along the line (nodes at the same
distance from the first support side by side) so that the rods stay within a narrow band.
Stations are the phases' own, prefixed with the phase (``A.mid``, ``B.span2.quarter``); the
first phase's also keep their own names (``mid``, ``quarter``). Modes are labelled by the
phases that move in them (their share of the mode's kinetic energy) and, for the phase
that moves most, its own label; two phases moving alike are ``in phase`` or ``out of
phase`` by the sign of their vertical motion.
"""

from __future__ import annotations

import dataclasses
from functools import cached_property

import numpy as np

from icegallop.aero.qst import Aerodynamics
from icegallop.aero.table import CoefficientTable, TableSet
from icegallop.errors import CaseError
from icegallop.fem import mesh as fe
from icegallop.fem.equilibrium import rebased, settle
from icegallop.models.base import GAMMA_GRID, Model, Station
from icegallop.models.supports import Support, TensionSite

#: share of a mode's kinetic energy that makes a phase "move" in it
MOVES = 0.1


def _rescaled(table: CoefficientTable, ratio: float, shift_deg: float = 0.0
              ) -> CoefficientTable:
    """``table`` for a conductor ``ratio`` times the reference diameter (forces and moment
    exact with the reference diameter)."""
    if ratio == 1.0 and shift_deg == 0.0:
        return table
    a = (table.angle_deg - shift_deg + 180.0) % 360.0 - 180.0
    order = np.argsort(a)
    return CoefficientTable.from_arrays(a[order], table.cd[order] * ratio,
                                        table.cl[order] * ratio,
                                        table.cm[order] * ratio ** 2,
                                        name=f"{table.name} (x{ratio:g})")


class CircuitModel(Model):
    """A circuit from a :class:`~icegallop.model.line.Line` with ``phases``.

    Parameters
    ----------
    line : Line

    Attributes
    ----------
    phase_names : tuple of str
    phase_models : tuple of Model
        Every phase alone (at its own origin).
    phase_nodes : tuple of ndarray of int64
        The circuit's nodes of every phase, in the phase's own order.
    phase_points, phase_strings : tuple of ndarray of int64
        The same for the mesh points and strings.
    """

    integrator = "newmark"
    energy_modes = "unstable"

    def __init__(self, line) -> None:
        from icegallop.models import as_model

        self.line = line
        self.phase_names = tuple(p.name for p in line.phases)
        self.phase_models = tuple(as_model(line.phase_line(i)) for i in range(len(line.phases)))
        first = self.phase_models[0]
        for name, m in zip(self.phase_names[1:], self.phase_models[1:], strict=True):
            if m.aero.rho != first.aero.rho:
                raise CaseError(f"phase.{name}", "every phase takes the line's [air]")
        spacers = [d for d in line.devices if d.type == "interphase"]
        mesh, inv = self._merge(bool(spacers))
        self._inv = inv
        self.mesh = self._rods(mesh, inv, spacers)
        self.aero = self._aero()
        self.rayleigh = first.rayleigh
        self.damping_axial = first.damping_axial
        self.stations = self._stations()
        self.force_scale = float(sum(m.force_scale for m in self.phase_models))
        self.length_scale = float(max(m.length_scale for m in self.phase_models))
        self.modal_cutoff_hz = float(min(m.modal_cutoff_hz for m in self.phase_models))

    # ------------------------------------------------------------------ building
    def _merge(self, interleave: bool) -> tuple[fe.Mesh, list[np.ndarray]]:
        """The phases' meshes as one, each moved to its place; ``inv[p][j]`` is the
        circuit's node of node ``j`` of phase ``p``."""
        meshes = [m.mesh for m in self.phase_models]
        shift = [np.array([0.0, p.y, p.z]) for p in self.line.phases]
        n = [m.X.shape[0] for m in meshes]
        start = np.r_[0, np.cumsum(n)].astype(np.int64)
        X = np.concatenate([m.X + s for m, s in zip(meshes, shift, strict=True)])
        theta0 = np.concatenate([m.theta0 for m in meshes])
        free = np.concatenate([m.free for m in meshes])
        if interleave:
            fixed = ~free.any(axis=1)
            phase = np.repeat(np.arange(len(n)), n)
            order = np.lexsort((np.arange(X.shape[0]), phase, np.round(X[:, 0], 6), fixed))
        else:
            order = np.arange(X.shape[0])
        new = np.empty_like(order)
        new[order] = np.arange(order.size)
        inv = [new[start[p]:start[p + 1]] for p in range(len(n))]
        pstart = np.r_[0, np.cumsum([m.points.node.size for m in meshes])].astype(np.int64)
        sstart = np.r_[0, np.cumsum([m.strings.a.size for m in meshes])].astype(np.int64)
        self.phase_nodes = tuple(inv)
        self.phase_points = tuple(np.arange(pstart[p], pstart[p + 1]) for p in range(len(n)))
        self.phase_strings = tuple(np.arange(sstart[p], sstart[p + 1]) for p in range(len(n)))
        cat = np.concatenate
        pts = fe.points(cat([inv[p][m.points.node] for p, m in enumerate(meshes)]),
                        cat([m.points.offset for m in meshes]),
                        cat([m.points.weight for m in meshes]),
                        cat([m.points.mass for m in meshes]))
        strs = fe.strings(cat([m.strings.a + pstart[p] for p, m in enumerate(meshes)]),
                          cat([m.strings.b + pstart[p] for p, m in enumerate(meshes)]),
                          cat([m.strings.l0 for m in meshes]), cat([m.strings.ea for m in meshes]),
                          cat([m.strings.mu for m in meshes]))
        tors = fe.torsions(cat([inv[p][m.torsions.a] for p, m in enumerate(meshes)]),
                           cat([inv[p][m.torsions.b] for p, m in enumerate(meshes)]),
                           cat([m.torsions.l0 for m in meshes]),
                           cat([m.torsions.gj for m in meshes]),
                           cat([m.torsions.rj for m in meshes]))
        bods = fe.bodies(cat([inv[p][m.bodies.node] for p, m in enumerate(meshes)]),
                         cat([m.bodies.M.reshape(-1, 6, 6) for m in meshes]))
        grnd = fe.grounds(cat([inv[p][m.grounds.node] for p, m in enumerate(meshes)]),
                          cat([m.grounds.K.reshape(-1, 6, 6) for m in meshes]),
                          cat([m.grounds.C.reshape(-1, 6, 6) for m in meshes]))
        hg = [m.hinges for m in meshes]
        hngs = fe.hinges(cat([h.a + pstart[p] for p, h in enumerate(hg)]),
                         cat([h.b + pstart[p] for p, h in enumerate(hg)]),
                         cat([h.kt for h in hg]), cat([h.kr.reshape(-1, 3) for h in hg]),
                         cat([h.cr.reshape(-1, 3) for h in hg]),
                         cat([h.dX.reshape(-1, 3) for h in hg]))
        mesh = fe.make_mesh(X[order], theta0[order], free[order], pts, strs, tors, bods, grnd,
                            hngs, consistent=meshes[0].consistent)
        return mesh, inv

    def _bundle_node(self, p: int, device) -> int:
        """The circuit node of phase ``p``'s bundle at a device's span and position."""
        m = self.phase_models[p]
        # where the stations were strung, not where they are at the reference: devices of
        # the phase settle it and move its nodes along the line by millimetres
        sx = np.asarray(m.structure.station_x)
        secs = sx - sx[0]
        spans = self.line.all_spans
        start = sum(sp.length for sp in spans[:device.span - 1])
        want = start + device.position
        k = int(np.argmin(np.abs(secs - want)))
        S = m.section_matrix
        nodes = np.flatnonzero(np.abs(S[k]) > 0.0)
        el = spans[device.span - 1].element_length
        if abs(secs[k] - want) > 1e-6 * el or nodes.size != 1:
            raise CaseError(f"{device.key}.position",
                            f"{device.position:g} m of span {device.span} is not at a node "
                            f"(or a spacer) of phase {self.phase_names[p]!r}")
        return int(self._inv[p][nodes[0]])

    def _rods(self, mesh: fe.Mesh, inv, spacers) -> fe.Mesh:
        """``mesh`` with the interphase spacers as strings between the bundle centres."""
        if not spacers:
            return mesh
        g = self.line.fem.gravity
        pts, strs = mesh.points, mesh.strings
        node, weight, pa, pb, l0, ea, mu = [], [], [], [], [], [], []
        base = pts.node.size
        for d in spacers:
            a, b = (self._bundle_node(self.phase_names.index(p), d) for p in d.phases)
            length = float(np.linalg.norm(mesh.X[b] - mesh.X[a]))
            node += [a, b]
            weight += [0.5 * d.mass * g] * 2
            pa.append(base + len(node) - 2)
            pb.append(base + len(node) - 1)
            l0.append(length)
            ea.append(d.axial_stiffness)
            mu.append(d.mass / length)
        pts = fe.points(np.r_[pts.node, node], np.r_[pts.offset, np.zeros((len(node), 3))],
                        np.r_[pts.weight, weight], np.r_[pts.mass, np.zeros(len(node))])
        strs = fe.strings(np.r_[strs.a, pa], np.r_[strs.b, pb], np.r_[strs.l0, l0],
                          np.r_[strs.ea, ea], np.r_[strs.mu, mu])
        mesh = fe.make_mesh(mesh.X, mesh.theta0, mesh.free, pts, strs, mesh.torsions,
                            mesh.bodies, mesh.grounds, mesh.hinges, consistent=mesh.consistent)
        if not any(d.mass > 0.0 for d in spacers):
            return mesh
        u, _, _ = settle(mesh, sum(m.force_scale for m in self.phase_models),
                         max(m.length_scale for m in self.phase_models), key="device",
                         what="the circuit under its interphase spacers' weight")
        return rebased(mesh, u)

    def _aero(self) -> Aerodynamics:
        """Every phase's loaded points with their own ice angles, tables re-expressed in
        the first phase's diameter."""
        first = self.phase_models[0].aero
        tables, node, offset, trib, table, point, radius, angle = [], [], [], [], [], [], [], []
        for p, m in enumerate(self.phase_models):
            a = m.aero
            ratio = a.diameter / first.diameter
            mine = [_rescaled(t, ratio, 0.0) for t in a.tables.tables]
            index = len(tables) + np.asarray(a.table, dtype=np.int64)
            tables += mine
            node.append(self._inv[p][a.node])
            offset.append(a.offset)
            trib.append(a.trib)
            table.append(index)
            point.append(self.phase_points[p][a.point])
            radius.append(a.radius)
            angle.append(np.broadcast_to(np.asarray(a.ice_angle, dtype=float), a.node.shape))
        ts = TableSet.pack(tables)
        idx = np.concatenate(table)
        phi = np.concatenate(angle)
        same = bool(np.all(phi == phi[0])) if phi.size else True
        return Aerodynamics(rho=first.rho, diameter=first.diameter,
                            ice_angle=float(phi[0]) if same and phi.size else
                            np.ascontiguousarray(phi),
                            tables=ts, node=np.concatenate(node),
                            offset=np.ascontiguousarray(np.concatenate(offset)),
                            trib=np.concatenate(trib),
                            table=np.ascontiguousarray(ts.index[idx], dtype=np.int64),
                            point=np.concatenate(point), theta0=self.mesh.theta0,
                            wind=first.wind, positions=self.mesh.X,
                            radius=np.concatenate(radius))

    def _stations(self) -> tuple[Station, ...]:
        out, own = [], []
        for p, (name, m) in enumerate(zip(self.phase_names, self.phase_models, strict=True)):
            for s in m.stations:
                nodes = self._inv[p][s.nodes]
                out.append(Station(f"{name}.{s.name}", s.position, nodes, s.weights))
                if p == 0:
                    own.append(Station(s.name, s.position, nodes, s.weights))
        return tuple(own + out)

    # ------------------------------------------------------------------ identity
    @property
    def kind(self) -> str:
        """``"circuit"``."""
        return "circuit"

    # ------------------------------------------------------------------ geometry
    @property
    def bundles(self) -> tuple[tuple[str, tuple[float, float], Model, str], ...]:
        """Every phase: its name, its place, its own model and its stations' prefix."""
        return tuple((p.name, (float(p.y), float(p.z)), m, f"{p.name}.")
                     for p, m in zip(self.line.phases, self.phase_models, strict=True))

    @property
    def offsets(self) -> np.ndarray:
        """The first phase's sub-conductor offsets [m], shape (Nc, 3)."""
        return self.phase_models[0].offsets

    @cached_property
    def section_X(self) -> np.ndarray:
        """Every phase's sections, phase after phase, at their places [m], shape (s, 3)."""
        return np.concatenate([m.section_X + np.array([0.0, p.y, p.z])
                               for m, p in zip(self.phase_models, self.line.phases,
                                               strict=True)])

    def sections(self, values: np.ndarray) -> np.ndarray:
        """Every phase's sections of nodal values ``(..., n, k)``, phase after phase."""
        v = np.asarray(values)
        return np.concatenate([m.sections(v[..., nodes, :]) for m, nodes
                               in zip(self.phase_models, self.phase_nodes, strict=True)],
                              axis=-2)

    @property
    def x(self) -> np.ndarray:
        """Positions of the sections along the line [m] (phase after phase)."""
        return self.section_X[:, 0]

    @property
    def length(self) -> float:
        """Length of the line [m]."""
        return float(self.phase_models[0].length)

    def phase_states(self, states: np.ndarray, p: int) -> np.ndarray:
        """Phase ``p``'s part of nodal arrays ``(..., n, k)``, in its own node order."""
        return np.asarray(states)[..., self.phase_nodes[p], :]

    # ------------------------------------------------------------------ supports, tensions
    @cached_property
    def supports(self) -> tuple[Support, ...]:
        """Every phase's supports, named after the phase (``A.support1``)."""
        out = []
        for p, (name, m) in enumerate(zip(self.phase_names, self.phase_models, strict=True)):
            for s in m.supports:
                out.append(Support(f"{name}.{s.name}", s.position, int(self._inv[p][s.node]),
                                   s.kind))
        return tuple(out)

    @cached_property
    def tension_sites(self) -> tuple[TensionSite, ...]:
        """Every phase's tension sites, named after the phase."""
        out = []
        for p, (name, m) in enumerate(zip(self.phase_names, self.phase_models, strict=True)):
            for t in m.tension_sites:
                out.append(TensionSite(f"{name}.{t.name}", t.position,
                                       self.phase_strings[p][t.strings], t.weights,
                                       t.subconductors))
        return tuple(out)

    def tensions(self, u: np.ndarray) -> np.ndarray:
        """Axial force of every conductor element of the first phase [N] (each phase's:
        :meth:`phase_states` and its own model)."""
        return self.phase_models[0].tensions(self.phase_states(u, 0))

    # ------------------------------------------------------------------ reports
    def phase_shares(self, M, shapes: np.ndarray) -> np.ndarray:
        """Every phase's share of the kinetic energy of real shapes ``(m, n, 6)``, shape
        (m, phases)."""
        out = np.zeros((shapes.shape[0], len(self.phase_names)))
        for i, phi in enumerate(shapes):
            Mphi = M.matvec(phi)
            for p, nodes in enumerate(self.phase_nodes):
                out[i, p] = float(np.sum(phi[nodes] * Mphi[nodes]))
        tot = out.sum(axis=1, keepdims=True)
        return out / np.where(tot > 0.0, tot, 1.0)

    def _own_modes(self, p: int, count: int) -> tuple[np.ndarray, list]:
        """The lowest ``count`` no-wind modes of phase ``p`` alone and their labels."""
        import scipy.linalg as sl

        key = (p, count)
        cache = self.__dict__.setdefault("_own", {})
        if key not in cache:
            m = self.phase_models[p]
            free = m.free
            K = m.tangent(m.zeros())[1].to_dense(free)
            M = m.mass()
            k = min(count, int(free.sum()))
            _, vec = sl.eigh(K, M.to_dense(free), subset_by_index=[0, k - 1])
            shapes = np.zeros((k, m.n_nodes, 6))
            shapes[:, free] = vec.T
            cache[key] = (shapes, m.label_modes(M, shapes))
        return cache[key]

    def label_modes(self, M, shapes: np.ndarray) -> list:
        """``"A 1-loop vertical"``, ``"A+B 1-loop vertical, out of phase"``, ...: the
        phases that move, and the label of the mode of the phase that moves most, alone,
        that its part of the shape is closest to (the largest modal assurance criterion)."""
        shapes = np.asarray(shapes)
        share = self.phase_shares(M, shapes)
        out = []
        for i, phi in enumerate(shapes):
            moving = [p for p in range(len(self.phase_names)) if share[i, p] >= MOVES]
            top = int(np.argmax(share[i]))
            pm = self.phase_models[top]
            own, labels = self._own_modes(top, shapes.shape[0] + 8)
            part = phi[self.phase_nodes[top]]
            Mp = pm.mass()
            Mpart = Mp.matvec(part)
            mac = [float(np.sum(Mpart * psi)) ** 2
                   / (float(np.sum(part * Mpart)) * float(np.sum(psi * Mp.matvec(psi))))
                   for psi in own]
            lab = labels[int(np.argmax(mac))]
            text = f"{'+'.join(self.phase_names[p] for p in moving)} {lab.text}"
            if len(moving) == 2:
                a, b = (self.phase_models[p].sections(phi[self.phase_nodes[p]])
                        for p in moving)
                k = min(a.shape[0], b.shape[0])
                text += (", in phase" if float(np.sum(a[:k, :3] * b[:k, :3])) > 0.0
                         else ", out of phase")
            out.append(dataclasses.replace(lab, name=text))
        return out

    def equilibrium_report(self) -> dict:
        """Every phase's no-wind equilibrium (its own report), by phase."""
        return {"phases": {name: m.equilibrium_report()
                           for name, m in zip(self.phase_names, self.phase_models, strict=True)}}

    def gravity_summary(self) -> dict[str, float]:
        """The first phase's (every phase's: :meth:`equilibrium_report`)."""
        return self.phase_models[0].gravity_summary()

    def gravity_dataset(self):
        """The first phase's."""
        return self.phase_models[0].gravity_dataset()

    def dominant_component(self, ptp: dict[str, float]) -> str:
        """Galloping frequencies are read from the vertical motion."""
        return "vertical"

    def cycle_scale(self, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
        """The shape scaled to a largest translation of 1 m; γ from 1 mm to 40 m."""
        return shape / np.abs(shape[:, :3]).max(), GAMMA_GRID, "m"
