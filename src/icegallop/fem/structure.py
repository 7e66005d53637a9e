"""The finite-element structure of a span: geometry, unstressed lengths, operators.

:func:`build_structure` turns a :class:`~icegallop.model.Line` into a :class:`Structure`
by *form finding*: it finds the unstressed element lengths for which the span hangs in
equilibrium under its own weight with the requested horizontal tension (or sag), and
takes that no-wind equilibrium as the reference configuration. Displacements ``u`` of
every analysis are therefore measured from the no-wind static state, and ``u = 0`` is an
exact equilibrium under gravity.

Ice whose mass is not on the sub-conductor axes (an eccentric accretion, or different ice
on different sub-conductors) twists the span: the catenary is then form-found with the mean
ice weight on the axes, and the equilibrium of the full model with the true ice is found
from it by Newton's method. That twisted equilibrium becomes the reference — its
translations go into :attr:`Structure.X`, its rotations into :attr:`Structure.theta0` —
so ``u = 0`` is still an exact equilibrium.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np

from icegallop.conventions import NODE_DOFS, RY, RZ, STANDARD_GRAVITY
from icegallop.errors import CaseError, PlausibilityWarning
from icegallop.fem import mesh as fe
from icegallop.fem.banded import band_matrix
from icegallop.fem.blocktri import BlockTri
from icegallop.fem.devices import (
    Attachments,
    Dampers,
    attach,
    damper_nodes,
    damper_numbering,
    hinge_dampers,
    pin_stiffness,
    place_dampers,
    place_devices,
)
from icegallop.fem.equilibrium import settle
from icegallop.fem.spacers import SpacerMesh, spacer_mesh
from icegallop.model.devices import clamped, hinged
from icegallop.model.line import Accretion, Bundle, Conductor, Fem, Line, Spacers, Span


def _tributary(l0: np.ndarray) -> np.ndarray:
    """Half of each adjacent element at every node [m]."""
    return 0.5 * (np.r_[0.0, l0] + np.r_[l0, 0.0])


@dataclass(frozen=True)
class Chain:
    """A discrete catenary: one sub-conductor hanging in equilibrium.

    Attributes
    ----------
    x, z : ndarray, shape (N+1,)
        Node coordinates [m] (``z ≤ 0``, supports at ``z = 0``).
    l0 : ndarray, shape (N,)
        Unstressed element lengths [m].
    tension : ndarray, shape (N,)
        Axial force in every element [N].
    horizontal_tension : float
        Horizontal component of the tension [N] (the same in every element).
    """

    x: np.ndarray
    z: np.ndarray
    l0: np.ndarray
    tension: np.ndarray
    horizontal_tension: float

    @property
    def sag(self) -> float:
        """Largest depth below the chord [m]."""
        return float(-self.z.min())


def hang_chain(length: float, n_elements: int, horizontal_tension: float, axial_stiffness: float,
               mass_per_length: float, gravity: float,
               node_weights: np.ndarray | None = None) -> Chain:
    """Exact equilibrium of an elastic chain with weights lumped at its nodes.

    The nodes are equally spaced along the span; the weight of each element (mass per
    *unstressed* length) is lumped half at each of its nodes, exactly as in the finite
    element model, so the chain is an equilibrium of that model to round-off.

    Parameters
    ----------
    length : float
        Span [m].
    n_elements : int
        Number of elements ``N``.
    horizontal_tension : float
        Horizontal tension ``H`` [N].
    axial_stiffness : float
        ``EA`` [N].
    mass_per_length : float
        Mass per unit unstressed length [kg/m].
    gravity : float
        [m/s²].
    node_weights : ndarray, shape (N+1,), optional
        Weights hung at the nodes besides the conductor's own [N] (a share of the spacers').

    Returns
    -------
    Chain
    """
    H = horizontal_tension
    dx = length / n_elements
    x = np.linspace(0.0, length, n_elements + 1)
    l0 = np.full(n_elements, dx)
    for _ in range(100):
        w = mass_per_length * gravity * _tributary(l0)  # node weights
        if node_weights is not None:
            w = w + node_weights
        # node j balances its weight: H (t_j - t_{j-1}) = w_j, with t_e the slope of
        # element e; centring the slopes puts both supports at z = 0
        slope = np.cumsum(np.r_[0.0, w[1:-1]]) / H
        slope -= slope.mean()
        stretch = np.sqrt(1.0 + slope**2)
        tension = H * stretch
        new_l0 = dx * stretch / (1.0 + tension / axial_stiffness)
        done = np.max(np.abs(new_l0 - l0)) < 1e-13 * dx
        l0 = new_l0
        if done:
            break
    z = np.r_[0.0, np.cumsum(slope * dx)]
    z[-1] = 0.0
    return Chain(x=x, z=z, l0=l0, tension=tension, horizontal_tension=H)


@dataclass(frozen=True, eq=False)
class EccentricIce:
    """Ice whose mass is off the sub-conductor axes (see :mod:`icegallop.fem.cable`).

    Attributes
    ----------
    points : ndarray, shape (Nc, 3)
        Centre of mass of every sub-conductor's ice in the untwisted section,
        ``(0, y, z)`` from the bundle centre [m].
    mass_per_length : ndarray, shape (Nc,)
        Ice mass of every sub-conductor [kg/m].
    mean_mass : float
        The ice mass already on every sub-conductor's axis in the structure's
        ``mass_per_length`` and ``wnode`` [kg/m].
    rotary_inertia : ndarray, shape (Nc,)
        Rotary inertia of every accretion about its centre of mass [kg·m²/m].
    weight_moment : ndarray, shape (n, 3)
        Moment of the weight of the ice off the axes at every node about the bundle centre,
        in the untwisted section: ``g ℓ_j Σ_k (μ_k q_k − μ̄ r_k)`` [N·m].
    """

    points: np.ndarray
    mass_per_length: np.ndarray
    mean_mass: float
    rotary_inertia: np.ndarray
    weight_moment: np.ndarray


@dataclass(frozen=True, eq=False)
class Structure:
    """A span of bundled conductors discretised into string elements.

    Attributes
    ----------
    X : ndarray, shape (n, 3)
        Bundle-centre positions at the no-wind equilibrium (the reference) [m].
    offsets : ndarray, shape (Nc, 3)
        Sub-conductor offsets from the bundle centre, ``(0, y, z)`` [m].
    l0 : ndarray, shape (n-1,)
        Unstressed element lengths of every sub-conductor [m].
    axial_stiffness, torsional_stiffness : float
        ``EA`` [N] and ``GJ`` [N·m²] of one sub-conductor.
    mass_per_length : float
        Mass of one sub-conductor per unit unstressed length [kg/m].
    rotary_inertia : float
        ``ρJ`` of one sub-conductor [kg·m].
    wnode : ndarray, shape (n,)
        Weight of one sub-conductor lumped at each node [N].
    free : ndarray of bool, shape (n, 6)
        Unknown DoFs (ends clamped; section tilts that no sub-conductor feels fixed).
    lumped : bool
        Lumped (True) or consistent mass.
    chain : Chain
        The form-found no-wind equilibrium of one sub-conductor.
    theta0 : ndarray, shape (n, 3)
        Rotations of the sections at the no-wind equilibrium [rad]: the reference the
        rotation DoFs are measured from (zero: an untwisted span).
    ice : EccentricIce or None
        Ice mass off the sub-conductor axes; None when the ice (if any) is centred and
        counted in ``mass_per_length`` alone.
    gravity : float
        Acceleration of gravity [m/s²] (``fem.gravity``).
    spacers : SpacerMesh or None
        With spacers, the mesh of the sub-conductors moving between them
        (:mod:`icegallop.fem.spacers`): ``X``, ``free``, ``theta0`` and every nodal array are
        then over its nodes, while ``l0``, ``wnode`` and ``chain`` stay per station (the
        same for every sub-conductor). None: the equivalent single-conductor model, a rigid
        section at every node.
    devices : Attachments or None
        Devices clamped to bundle nodes (:mod:`icegallop.fem.devices`), their points and
        bodies appended to the mesh.
    dampers : Dampers or None
        Torsional dampers, each on a node of its own numbered right after its bundle node
        (:func:`~icegallop.fem.devices.damper_numbering`): ``X``, ``free``, ``theta0``
        and every nodal array are then over all the nodes, the dampers' included, and
        :attr:`own_nodes` are the others (the stations', or the spacer mesh's).
    settlement : ndarray, shape (n, 6)
        The no-wind equilibrium (the reference) measured from the untwisted catenary of
        the form finding, with the ice weight on the axes [m, rad]; zero unless ``ice``
        twists the span.
    """

    X: np.ndarray
    offsets: np.ndarray
    l0: np.ndarray
    axial_stiffness: float
    torsional_stiffness: float
    mass_per_length: float
    rotary_inertia: float
    wnode: np.ndarray
    free: np.ndarray
    lumped: bool
    chain: Chain
    theta0: np.ndarray = None
    ice: EccentricIce | None = None
    settlement: np.ndarray = None
    gravity: float = STANDARD_GRAVITY
    spacers: SpacerMesh | None = None
    devices: Attachments | None = None
    dampers: Dampers | None = None

    def __post_init__(self) -> None:
        if self.theta0 is None:
            object.__setattr__(self, "theta0", np.zeros((self.X.shape[0], 3)))
        if self.settlement is None:
            object.__setattr__(self, "settlement", np.zeros((self.X.shape[0], NODE_DOFS)))

    @cached_property
    def own_nodes(self) -> np.ndarray:
        """The nodes that are not a torsional damper's, in order, shape (n - k,): the
        stations (without spacers) or the spacer mesh's nodes."""
        if self.dampers is None:
            return np.arange(self.n_nodes)
        return damper_numbering(self.n_nodes - len(self.dampers), self.dampers.bundle)[0]

    @property
    def weight_moment(self) -> np.ndarray:
        """Moment of the eccentric ice's weight at every station, shape (ns, 3) [N·m] (zero
        without eccentric ice); see :class:`EccentricIce`."""
        if self.ice is None:
            return np.zeros((self.n_stations, 3))
        return self.ice.weight_moment

    @property
    def n_nodes(self) -> int:
        """Number of nodes ``n`` (supports included): bundle nodes, and with spacers the
        sub-conductor nodes between them."""
        return self.X.shape[0]

    @property
    def n_stations(self) -> int:
        """Number of stations along the span (element ends, supports included)."""
        return self.l0.size + 1

    @property
    def station_x(self) -> np.ndarray:
        """Position of every station along the span [m], shape (ns,)."""
        return self.chain.x

    @property
    def section_X(self) -> np.ndarray:
        """Bundle-centre positions of the stations at the reference [m], shape (ns, 3)
        (``X`` without spacers)."""
        if self.spacers is None:
            return self.X[self.own_nodes]
        return np.column_stack([self.chain.x, np.zeros(self.n_stations), self.chain.z])

    def sections(self, values: np.ndarray) -> np.ndarray:
        """Nodal values (nodes on the second-last axis, ``(..., n, k)``) as the values of
        the bundle sections at the stations, ``(..., ns, k)``: the nodes themselves
        without spacers; with them, at a sub-conductor station the mean of its
        sub-conductors (the centroid's translations, the mean torsion). A torsional damper's
        node is none of a section's."""
        values = np.asarray(values)
        if self.dampers is not None:
            values = values[..., self.own_nodes, :]
        if self.spacers is None:
            return values
        return np.einsum("sn,...nk->...sk", self.spacers.layout.section_matrix(), values)

    @property
    def n_subconductors(self) -> int:
        """Number of sub-conductors ``Nc``."""
        return self.offsets.shape[0]

    @property
    def n_free(self) -> int:
        """Number of unknown DoFs."""
        return int(self.free.sum())

    @property
    def x(self) -> np.ndarray:
        """Position of every node along the span [m], shape (n,)."""
        return self.X[:, 0]

    @property
    def length(self) -> float:
        """Span length [m]."""
        return float(self.X[-1, 0] - self.X[0, 0])

    @property
    def force_scale(self) -> float:
        """A nodal force scale for convergence tests [N]: the bundle's weight at a node,
        plus 1e-4 of the largest tension (so that weightless spans have a scale too)."""
        return self.n_subconductors * (float(self.wnode.max())
                                       + 1e-4 * float(self.chain.tension.max()))

    @property
    def tributary_length(self) -> np.ndarray:
        """Unstressed conductor length attached to each node [m], shape (n,)."""
        return _tributary(self.l0)

    def zeros(self) -> np.ndarray:
        """A nodal array of zeros, shape (n, 6)."""
        return np.zeros((self.n_nodes, NODE_DOFS))

    @cached_property
    def mesh(self) -> fe.Mesh:
        """The structure as a finite-element mesh (:mod:`icegallop.fem.mesh`).

        Node ``j`` is the bundle node; its material points ``j·Nc + k`` are the
        sub-conductors at their offsets. The strings of sub-conductor ``k`` join the points
        ``e·Nc + k`` and ``(e+1)·Nc + k``; one torsion element per element carries
        ``Nc GJ`` and ``Nc ρJ``. Ice off the axes rides on mass-only strings between its
        centres of mass (its points follow the sub-conductors'), with its weight at those
        points and its own rotary inertia in the torsion elements.

        With spacers it is :attr:`SpacerMesh.mesh`. Devices add their points and bodies
        (:func:`~icegallop.fem.devices.attach`); torsional dampers their nodes, points,
        bodies and joints (:func:`~icegallop.fem.devices.hinge_dampers`).
        """
        mesh = attach(self._own_mesh(), self.devices, self.gravity)
        return hinge_dampers(mesh, self.dampers, self.X, self.theta0, self.free,
                             pin_stiffness(self.axial_stiffness, self.l0), self.gravity)

    def _own_mesh(self) -> fe.Mesh:
        """The mesh of the conductors, spacers and ice (without the devices)."""
        own = self.own_nodes
        X, theta0 = np.ascontiguousarray(self.X[own]), np.ascontiguousarray(self.theta0[own])
        if self.spacers is not None:
            return self.spacers.mesh._replace(X=X, theta0=theta0)
        n, nc = own.size, self.n_subconductors
        node = np.repeat(np.arange(n), nc)
        offset = np.tile(self.offsets, (n, 1))
        weight = np.repeat(self.wnode, nc)
        e = np.repeat(np.arange(n - 1), nc)
        k = np.tile(np.arange(nc), n - 1)
        a, b = e * nc + k, (e + 1) * nc + k
        l0 = self.l0[e]
        mu = np.full(a.size, self.mass_per_length)
        ea = np.full(a.size, self.axial_stiffness)
        rj = nc * self.rotary_inertia
        if self.ice is not None:
            ice = self.ice
            trib = self.tributary_length
            bare = self.mass_per_length - ice.mean_mass
            weight = np.repeat(bare * self.gravity * trib, nc)
            mu[:] = bare
            base = n * nc
            node = np.r_[node, np.repeat(np.arange(n), nc)]
            offset = np.r_[offset, np.tile(ice.points, (n, 1))]
            weight = np.r_[weight, self.gravity * np.outer(trib, ice.mass_per_length).ravel()]
            a, b = np.r_[a, base + a], np.r_[b, base + b]
            l0 = np.r_[l0, l0]
            ea = np.r_[ea, np.zeros(e.size)]
            mu = np.r_[mu, np.tile(ice.mass_per_length, n - 1)]
            rj = rj + float(np.sum(ice.rotary_inertia))
        pts = fe.points(node, offset, weight)
        strs = fe.strings(a, b, l0, ea, mu)
        tors = fe.torsions(np.arange(n - 1), np.arange(1, n), self.l0,
                           np.full(n - 1, nc * self.torsional_stiffness), np.full(n - 1, rj))
        return fe.make_mesh(X, theta0, self.free[own], pts, strs, tors,
                            consistent=not self.lumped)

    def wind_points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The mesh points the wind loads: every sub-conductor at every node that moves
        (the clamped supports' loads go straight into the reactions).

        Returns
        -------
        point : ndarray of int64, shape (na,)
            Mesh point indices.
        trib : ndarray, shape (na,)
            Conductor length lumped at each [m].
        subconductor : ndarray of int64, shape (na,)
            Sub-conductor of each (its coefficient table).
        """
        if self.spacers is not None:
            sm = self.spacers
            return sm.wind_point, sm.wind_trib, sm.wind_subconductor
        nc = self.n_subconductors
        nodes = np.flatnonzero(self.free[self.own_nodes].any(axis=1))  # the stations
        point = (nodes[:, None] * nc + np.arange(nc)[None, :]).ravel()
        trib = np.repeat(self.tributary_length[nodes], nc)
        sub = np.tile(np.arange(nc), nodes.size)
        return point.astype(np.int64), trib, sub.astype(np.int64)

    def force(self, u: np.ndarray) -> np.ndarray:
        """Internal force plus weight on the bundle DoF, shape (n, 6) [N, N·m]."""
        return fe.internal_force(self.mesh, np.ascontiguousarray(u, dtype=float))[0]

    def tensions(self, u: np.ndarray) -> np.ndarray:
        """Axial force of every element of every sub-conductor, shape (n-1, Nc) [N]."""
        t = fe.internal_force(self.mesh, np.ascontiguousarray(u, dtype=float))[1]
        return t[:(self.n_nodes - 1) * self.n_subconductors].reshape(-1, self.n_subconductors)

    def tangent(self, u: np.ndarray, material: float = 1.0) -> tuple[np.ndarray, BlockTri]:
        """Internal force and tangent stiffness at ``u``.

        ``material = 0`` leaves the strings' material axial stiffness ``EA`` out of the
        tangent (their geometric stiffness stays; see :func:`icegallop.fem.mesh.tangent`).

        Returns
        -------
        f : ndarray, shape (n, 6)
        K : BlockTri
            Symmetric tangent stiffness [N/m, N/rad, N·m/rad].
        """
        f, D, U = fe.tangent(self.mesh, np.ascontiguousarray(u, dtype=float), material)
        return f, band_matrix(D, U)

    def mass(self, u: np.ndarray | None = None) -> BlockTri:
        """Mass matrix mapped through the section kinematics at ``u`` (default: reference)."""
        if u is None:
            u = self.zeros()
        D, U = fe.mass(self.mesh, np.ascontiguousarray(u, dtype=float))
        return band_matrix(D, U)

    def energy(self, u: np.ndarray) -> float:
        """Strain energy plus potential of the weight (up to a constant) [J]."""
        return float(fe.energy(self.mesh, np.ascontiguousarray(u, dtype=float)))

    def interpolate(self, values: np.ndarray, x: float) -> np.ndarray:
        """Linear interpolation of a nodal array (first axis = nodes) at span position x
        (with spacers, between the sections of :meth:`sections`)."""
        xs = self.section_X[:, 0] if self.spacers is None else self.station_x
        if self.spacers is not None or self.dampers is not None:
            v = np.asarray(values)
            values = self.sections(v.reshape(v.shape[0], -1)).reshape(-1, *v.shape[1:])
        i = int(np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2))
        t = (x - xs[i]) / (xs[i + 1] - xs[i])
        return (1.0 - t) * values[i] + t * values[i + 1]


def _chain_for(conductor, span, fem, mass_per_length: float, horizontal_tension: float,
               node_weights: np.ndarray | None = None) -> Chain:
    return hang_chain(span.length, span.n_elements, horizontal_tension,
                      conductor.axial_stiffness, mass_per_length, fem.gravity, node_weights)


def _tension_for_sag(conductor, span, fem, mass_per_length: float, sag: float,
                     node_weights: np.ndarray | None = None) -> float:
    if fem.gravity == 0.0:
        raise CaseError("span.sag", "a weightless span (fem.gravity = 0) has no sag: give "
                                    "span.tension")
    h0 = mass_per_length * fem.gravity * span.length**2 / (8.0 * sag)  # parabola
    lo, hi = 0.2 * h0, 5.0 * h0

    def miss(h: float) -> float:
        return _chain_for(conductor, span, fem, mass_per_length, h, node_weights).sag - sag

    if miss(lo) * miss(hi) > 0.0:
        raise CaseError("span.sag", f"no tension gives a sag of {sag:g} m for this conductor")
    from scipy.optimize import brentq  # here: scipy.optimize takes 0.2 s to import

    return float(brentq(miss, lo, hi, xtol=1e-10 * h0, rtol=1e-14))


def _check_plausible_tension(conductor: Conductor, span: Span, fem: Fem, m: float) -> None:
    """Refuse a tension (or a sag implying one) that no conductor can carry, or a span
    slacker than any line (the bounds of :mod:`icegallop.bounds`); warn of an
    unusually slack span and of a tension above half the rated strength."""
    from icegallop import bounds

    g, L = fem.gravity, span.length
    if span.tension is not None:
        key, tension = "span.tension", span.tension
        sag = m * g * L**2 / (8.0 * tension) if g > 0.0 else 0.0  # parabola
    elif g > 0.0 and span.sag is not None:
        key, sag = "span.sag", span.sag
        tension = m * g * L**2 / (8.0 * sag)  # parabola
    else:
        return
    strain = tension / conductor.axial_stiffness
    if strain > bounds.MAX_STRAIN:
        stress = tension / conductor.area
        raise CaseError(key, f"means a tension of {tension:.3g} N per sub-conductor, a stress "
                             f"of {stress / 1e6:.3g} MPa and a strain of {100 * strain:.3g} %: "
                             f"beyond any conductor (elastic strain stays below "
                             f"{100 * bounds.MAX_STRAIN:g} %)")
    ratio = sag / L
    if key == "span.tension" and ratio > bounds.MAX_SAG_RATIO:
        kn = 1e3 * tension
        hint = (f"; was it meant in kN ({tension:g} kN = {kn:g} N)?"
                if m * g * L**2 / (8.0 * kn) / L <= bounds.MAX_SAG_RATIO else
                " (the tension is the horizontal one of one sub-conductor, in N)")
        raise CaseError(key, f"{tension:g} N per sub-conductor gives a sag of about "
                             f"{sag:.3g} m on the {L:g} m span ({100 * ratio:.3g} % of it, from "
                             f"the parabola m g L²/8H with m = {m:.4g} kg/m): lines sag 2 to 6 "
                             f"% of their span, icegallop takes up to "
                             f"{100 * bounds.MAX_SAG_RATIO:g} %{hint}")
    if key == "span.sag" and ratio > bounds.MAX_SAG_RATIO:
        raise CaseError(key, f"{sag:g} m is {100 * ratio:.3g} % of the {L:g} m span: lines "
                             f"sag 2 to 6 % of their span, icegallop takes up to "
                             f"{100 * bounds.MAX_SAG_RATIO:g} % (the sag is the midspan depth "
                             "below the chord, in m)")
    if ratio > bounds.UNUSUAL_SAG_RATIO:
        warnings.warn(f"{key}: the span sags about {sag:.3g} m, {100 * ratio:.3g} % of its "
                      f"{L:g} m (lines sag 2 to 6 %): an unusually slack span",
                      PlausibilityWarning, stacklevel=2)
    rts = conductor.rated_strength
    if rts is not None:
        top = tension + m * g * sag  # the tension at the supports
        if top > rts:
            raise CaseError(key, f"means a tension of {top:.4g} N at the supports, above "
                                 f"the rated strength of the conductor ({rts:.4g} N)")
        if top > 0.5 * rts:
            warnings.warn(f"{key}: the tension at the supports, {top:.4g} N, is "
                          f"{100 * top / rts:.0f} % of the conductor's rated strength "
                          f"({rts:.4g} N); lines are strung at 15 to 25 %",
                          PlausibilityWarning, stacklevel=2)


def _spacer_weights(bundle: Bundle, span: Span, fem: Fem,
                    spacers: Spacers | None) -> np.ndarray | None:
    """The share of the spacers' weight every sub-conductor carries at each node [N]."""
    if spacers is None or spacers.mass == 0.0:
        return None
    w = np.zeros(span.n_elements + 1)
    w[list(spacers.stations(span))] = spacers.mass * fem.gravity / bundle.subconductors
    return w


@lru_cache(maxsize=64)
def _build(conductor: Conductor, bundle: Bundle, span: Span, fem: Fem,
           mass_per_length: float, accretion: Accretion | None = None,
           spacers: Spacers | None = None, devices: tuple = ()) -> Structure:
    m = mass_per_length
    _check_plausible_tension(conductor, span, fem, m)
    extra = _spacer_weights(bundle, span, fem, spacers)
    if span.tension is not None:
        chain = _chain_for(conductor, span, fem, m, span.tension, extra)
        if span.sag is not None and abs(chain.sag - span.sag) > 0.01 * span.sag:
            raise CaseError("span.sag",
                            f"{span.sag:g} m disagrees with span.tension {span.tension:g} N, "
                            f"which gives a sag of {chain.sag:.4g} m (more than 1 %)")
    else:
        assert span.sag is not None
        chain = _chain_for(conductor, span, fem, m,
                           _tension_for_sag(conductor, span, fem, m, span.sag, extra), extra)
    yz = bundle.offsets()
    yz = yz - yz.mean(axis=0)  # the bundle centre is the centroid of the sub-conductors
    offsets = np.column_stack([np.zeros(len(yz)), yz])
    n = span.n_elements + 1
    X = np.column_stack([chain.x, np.zeros(n), chain.z])
    trib = _tributary(chain.l0)
    free = np.ones((n, NODE_DOFS), dtype=bool)
    free[0] = free[-1] = False
    scale = max(bundle.separation, float(np.abs(yz).max(initial=0.0)), 1e-3)
    if np.all(np.abs(yz[:, 1]) < 1e-9 * scale):
        free[:, RY] = False  # no sub-conductor off the y axis: θy moves nothing
    if np.all(np.abs(yz[:, 0]) < 1e-9 * scale):
        free[:, RZ] = False  # no sub-conductor off the z axis: θz moves nothing
    st = Structure(
        X=X, offsets=offsets, l0=chain.l0.copy(),
        axial_stiffness=conductor.axial_stiffness,
        torsional_stiffness=conductor.torsional_stiffness,
        mass_per_length=m,
        rotary_inertia=conductor.density * conductor.polar_moment,
        wnode=m * fem.gravity * trib, free=free,
        lumped=fem.mass == "lumped", chain=chain, gravity=fem.gravity,
    )
    if spacers is not None:
        if accretion is not None and not accretion.centred:
            raise CaseError("spacers", "ice off the sub-conductor axes (ice.eccentricity, or "
                                       "different ice per sub-conductor) is not modelled with "
                                       "spacers yet")
        return _with_devices(_with_spacers(st, spacers, span, fem), devices, span)
    if accretion is None or accretion.centred:
        return _with_devices(st, devices, span)
    mu = np.array(accretion.mass_per_length)
    points = offsets + np.column_stack([np.zeros(len(yz)), np.array(accretion.offsets)])
    mean = accretion.mean_mass
    first = mu @ points - mean * offsets.sum(axis=0)
    first[0] = 0.0
    ice = EccentricIce(points=points, mass_per_length=mu, mean_mass=mean,
                       rotary_inertia=np.array(accretion.rotary_inertia),
                       weight_moment=fem.gravity * trib[:, None] * first[None, :])
    return _with_devices(_settle(replace(st, ice=ice)), devices, span)


def _with_devices(st: Structure, devices: tuple, span: Span) -> Structure:
    """``st`` with ``devices`` clamped to its bundle nodes or hinged to them (torsional
    dampers, on nodes of their own) and their weight hung on it: the unstressed lengths
    kept, the new no-wind equilibrium the reference (:func:`_settle`)."""
    rigid, turning = clamped(devices), hinged(devices)
    if not rigid and not turning:
        return st
    if st.spacers is not None:
        lay = st.spacers.layout
        nodes = np.where(lay.subconductor[lay.first[:-1]] < 0, lay.first[:-1], -1)
        x, what = st.station_x, "a spacer"
    else:
        nodes = np.arange(st.n_nodes)
        x, what = st.station_x, "a node"
    nodes = nodes.copy()
    nodes[[0, -1]] = -1  # not on a dead-end clamp
    where = ([x - x[0]], [nodes], [span.element_length], [what])
    att = place_devices(rigid, *where) if rigid else None
    if turning:
        dam = place_dampers(turning, *where, gravity=st.gravity)
        X, theta0, free, new = damper_nodes(st.X, st.theta0, st.free, dam)
        settled = np.zeros((X.shape[0], NODE_DOFS))
        settled[new] = st.settlement
        settled[damper_numbering(new.size, dam.bundle)[1]] = st.settlement[dam.bundle]
        st = replace(st, X=X, theta0=theta0, free=free, settlement=settled, dampers=dam)
    return _settle(replace(st, devices=att), key="device")


def _with_spacers(st: Structure, spacers: Spacers, span: Span, fem: Fem) -> Structure:
    """``st`` with its sub-conductors moving between ``spacers``: the same catenary, the
    mesh of :func:`~icegallop.fem.spacers.spacer_mesh`."""
    radius = float(np.sqrt((st.offsets[:, 1:] ** 2).sum(axis=1)).mean())
    inertia = spacers.rotary_inertia
    if inertia is None:
        inertia = spacers.mass * radius**2  # its mass at the clamps
    sm = spacer_mesh(st.X, st.offsets, st.l0, st.free[1], np.array(spacers.stations(span)),
                     axial_stiffness=st.axial_stiffness,
                     torsional_stiffness=st.torsional_stiffness,
                     mass_per_length=st.mass_per_length, rotary_inertia=st.rotary_inertia,
                     weight=st.wnode, spacer_mass=spacers.mass, spacer_inertia=inertia,
                     gravity=fem.gravity, lumped=st.lumped)
    return replace(st, X=sm.X, free=sm.free, theta0=None, settlement=None, spacers=sm)


def _settle(st: Structure, max_iter: int = 60, key: str = "ice.eccentricity") -> Structure:
    """The no-wind equilibrium of a span with eccentric ice, made the reference.

    Newton's method on the full model from the untwisted catenary of the form finding,
    with a backtracking line search on the potential energy (a descent method: it finds
    a minimum, not an unstable equilibrium). The translations of the equilibrium are moved
    into ``X`` and its rotations into ``theta0``, so that ``u = 0`` is the equilibrium.

    Raises
    ------
    CaseError
        If no equilibrium is found, or the one found is unstable (the ice's weight
        overturns the torsional stiffness).
    """
    free = st.free
    u, _, K = settle(st.mesh, st.force_scale, max(st.length, 1.0), max_iter=max_iter,
                     key=key, what="the span under the weight of its ice or devices")
    if not _positive_definite(K, free):
        raise CaseError(key, "the weight of the ice or the devices makes the no-wind "
                             "equilibrium unstable (its centre of mass overturns the span's "
                             "torsional stiffness)")
    X = st.X + u[:, :3]
    theta0 = st.theta0 + u[:, 3:]
    dampers = st.dampers
    if dampers is not None:  # the pins stay closed (their stretch under the weight kept)
        dampers = dampers.settled(u, st.n_nodes - len(dampers))
    return replace(st, X=X, theta0=theta0, settlement=st.settlement + u, dampers=dampers)


def _positive_definite(K: BlockTri, free: np.ndarray) -> bool:
    """Whether ``K`` restricted to ``free`` is positive definite: by Sylvester's law of
    inertia, whether every pivot block of its block factorisation is."""
    piv = K.pivots(free)
    piv = 0.5 * (piv + np.swapaxes(piv, 1, 2))
    return bool(np.all(np.linalg.eigvalsh(piv) > 0.0))


def build_structure(line: Line) -> Structure:
    """Form-find the span of ``line`` and discretise it (cached per structural input).

    Parameters
    ----------
    line : Line

    Returns
    -------
    Structure

    Raises
    ------
    CaseError
        If ``span.sag`` and ``span.tension`` disagree by more than 1 %.
    """
    acc = line.accretion
    return _build(line.conductor, line.bundle, line.span, line.fem, line.mass_per_length,
                  None if acc.centred else acc, line.spacers, tuple(line.devices))
