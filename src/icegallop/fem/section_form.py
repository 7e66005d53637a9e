"""Form finding of a line section: the stringing condition, then the section under its loads.

A line section (``[[span]]`` and ``[[support]]`` entries, :class:`~icegallop.model.line.Line`)
is strung before it is loaded. :func:`build_section` follows the line engineer's order:

1. **Stringing.** Every span hangs bare — the conductor alone, no wind, no ice, no spacers —
   between attachment points at the supports' heights (level unless ``height_difference``)
   with its given horizontal tension (or the tension that gives its sag, from the chord at
   the span's horizontal midpoint). The suspension strings hang plumb below their arms,
   ``length`` long under the load they carry there. The unstressed lengths of every
   conductor element and of every string are those of this state, and are kept.
2. **Loading.** The spacers, the strings' hardware and the case's ice (each span's own,
   ``[span.ice]``) are hung on the section built from those lengths
   (:func:`~icegallop.fem.line_mesh.line_mesh`), and its equilibrium is found by Newton's
   method with a line search on the potential energy, from the stringing geometry. Unequal
   loads on the spans beside a suspension string swing it, moving conductor from the
   lighter span into the heavier one until the horizontal tensions nearly balance.

The loaded equilibrium is the reference of every analysis (its translations in the mesh's
``X``, its rotations in ``theta0``), so ``u = 0`` is an exact equilibrium without wind, as
for a single span (:mod:`icegallop.fem.structure`).

The chains of step 1 are exact equilibria of the finite-element model: the weight of every
element (mass per unstressed length) is lumped half at each of its nodes, and the node
positions along the line are those of the grid (spacers on their own nodes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from icegallop import bounds
from icegallop.conventions import NODE_DOFS, RY, RZ
from icegallop.errors import CaseError
from icegallop.fem import mesh as fe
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
from icegallop.fem.equilibrium import rebased, settle
from icegallop.fem.layout import SECTION
from icegallop.fem.line_mesh import (
    KIND_DAMPER,
    KIND_SECTION,
    KIND_SUBCONDUCTOR,
    IcePoints,
    LineMesh,
    Plan,
    SpacerPlan,
    SupportPlan,
    line_mesh,
)
from icegallop.model.devices import clamped, hinged
from icegallop.model.line import Line, Span

#: tolerance of the stringing chains' fixed point on the unstressed lengths, relative to
#: the element length (round-off: the chain is then an equilibrium to ~1e-12 N)
CHAIN_TOL = 1e-13


@dataclass(frozen=True)
class StringingChain:
    """One span's sub-conductor at the stringing condition.

    Attributes
    ----------
    x, z : ndarray, shape (N + 1,)
        Node coordinates from the span's left attachment point [m] (``z`` up).
    l0 : ndarray, shape (N,)
        Unstressed element lengths [m].
    tension : ndarray, shape (N,)
        Axial force of every element [N].
    horizontal_tension : float
        [N].
    slope : ndarray, shape (N,)
        ``dz/dx`` of every element.
    """

    x: np.ndarray
    z: np.ndarray
    l0: np.ndarray
    tension: np.ndarray
    horizontal_tension: float
    slope: np.ndarray


def hang_between(x: np.ndarray, height: float, horizontal_tension: float,
                 axial_stiffness: float, mass_per_length: float, gravity: float) -> StringingChain:
    """Exact equilibrium of an elastic chain through nodes at ``x`` (any spacing) whose right
    end is ``height`` above its left one, with every element's weight lumped half at each of
    its nodes.

    Node ``j`` balances its weight ``w_j``: ``H (t_j − t_{j−1}) = w_j`` with ``t_e`` the slope
    of element ``e``; the slopes' first value puts the right end at ``height``
    (``Σ t_e Δx_e = h``). The unstressed lengths follow from the tensions; the weights from
    the unstressed lengths, to a fixed point.
    """
    H = float(horizontal_tension)
    dx = np.diff(x)
    L = float(x[-1] - x[0])
    l0 = dx.copy()
    for _ in range(200):
        w = 0.5 * mass_per_length * gravity * (np.r_[0.0, l0] + np.r_[l0, 0.0])
        c = np.cumsum(np.r_[0.0, w[1:-1]]) / H
        slope = c + (height - float(np.dot(c, dx))) / L
        stretch = np.sqrt(1.0 + slope**2)
        tension = H * stretch
        new = dx * stretch / (1.0 + tension / axial_stiffness)
        done = float(np.max(np.abs(new - l0))) < CHAIN_TOL * float(dx.max())
        l0 = new
        if done:
            break
    z = np.r_[0.0, np.cumsum(slope * dx)]
    return StringingChain(x=x - x[0], z=z, l0=l0, tension=tension, horizontal_tension=H,
                          slope=slope)


def chord_sag(x: np.ndarray, z: np.ndarray) -> float:
    """Depth of a chain below its chord at the span's horizontal midpoint [m] (linear
    between the nodes either side of it)."""
    L = float(x[-1] - x[0])
    xm = x[0] + 0.5 * L
    chord = z[0] + 0.5 * (z[-1] - z[0])
    return float(chord - np.interp(xm, x, z))


def _grid(span: Span, positions: tuple[float, ...], key: str) -> tuple[np.ndarray, np.ndarray]:
    """Node positions along a span (its element grid with a node at every spacer) and the
    index of each spacer's node.

    A spacer within :data:`~icegallop.bounds.SPACER_SNAP` of an element of a grid node moves
    that node onto itself; farther, it splits its element in two.
    """
    n = span.n_elements
    el = span.length / n
    x = list(np.linspace(0.0, span.length, n + 1))
    moved = np.zeros(n + 1, dtype=bool)
    extra = []
    for i, p in enumerate(positions):
        j = round(p / el)
        if abs(x[j] - p) <= bounds.SPACER_SNAP * el and 0 < j < n:
            if moved[j]:
                raise CaseError(f"{key}.positions[{i}]", f"{p:g} m shares a node with another "
                                                         "spacer: spread them farther than "
                                                         f"{bounds.SPACER_SNAP:g} element")
            x[j] = p
            moved[j] = True
        else:
            extra.append(p)
    xs = np.array(sorted(x + extra))
    if np.any(np.diff(xs) < bounds.SPACER_SNAP * el * 0.999):
        raise CaseError(f"{key}.positions", "two spacers, or a spacer and a support, share a "
                                            "node: spread them farther apart")
    idx = np.array([int(np.argmin(np.abs(xs - p))) for p in positions], dtype=np.int64)
    return xs, idx


@dataclass(frozen=True, eq=False)
class SectionStructure:
    """A form-found line section.

    Attributes
    ----------
    line_mesh : LineMesh
        The mesh at the loaded no-wind equilibrium (the reference: ``u = 0``).
    plan : Plan
        What the mesh was built from (stations at the stringing condition).
    chains : tuple of StringingChain
        Every span's sub-conductor at the stringing condition.
    station_x : ndarray, shape (ns,)
        Position of every station along the line at the stringing condition [m].
    settlement : ndarray, shape (n, 6)
        The loaded equilibrium measured from the stringing geometry [m, rad].
    element_mass : ndarray, shape (ns - 1,)
        Mass per unstressed length of one sub-conductor with its ice [kg/m].
    newton_iterations : int
    """

    line_mesh: LineMesh
    plan: Plan
    chains: tuple[StringingChain, ...]
    station_x: np.ndarray
    settlement: np.ndarray
    element_mass: np.ndarray
    newton_iterations: int

    @property
    def mesh(self) -> fe.Mesh:
        """The mesh (reference: the loaded equilibrium)."""
        return self.line_mesh.mesh

    @property
    def layout(self):
        """Stations and node roles (:class:`~icegallop.fem.layout.Layout`)."""
        return self.line_mesh.layout


def _spacer_plan(spacers, nc: int, radius: float) -> SpacerPlan:
    inertia = spacers.rotary_inertia
    if inertia is None:
        inertia = spacers.mass * radius**2  # its mass at the clamps
    if spacers.type != "damper" or all(math.isinf(k) for k in
                                       spacers.arm_values("arm_stiffness", nc)):
        return SpacerPlan(mass=spacers.mass, inertia=inertia)  # rigid arms: a rigid spacer
    return SpacerPlan(mass=spacers.mass, inertia=inertia, damper=True,
                      arm_stiffness=np.array(spacers.arm_values("arm_stiffness", nc), float),
                      arm_damping=np.array(spacers.arm_values("arm_damping", nc), float),
                      arm_length=spacers.arm_length,
                      arm_angle=math.radians(spacers.arm_angle))


def _stringing_tension(span: Span, key: str, x: np.ndarray, ea: float, m: float,
                       g: float) -> float:
    if span.tension is not None:
        if span.sag is not None:
            ch = hang_between(x, span.height_difference, span.tension, ea, m, g)
            s = chord_sag(ch.x, ch.z)
            if abs(s - span.sag) > 0.01 * span.sag:
                raise CaseError(f"{key}.sag", f"{span.sag:g} m disagrees with {key}.tension "
                                              f"{span.tension:g} N, which gives a sag of "
                                              f"{s:.4g} m (more than 1 %)")
        return float(span.tension)
    if g == 0.0:
        raise CaseError(f"{key}.sag", "a weightless line (fem.gravity = 0) has no sag: give "
                                      "the tension")
    sag = float(span.sag)
    h0 = m * g * span.length**2 / (8.0 * sag)  # parabola

    def miss(h: float) -> float:
        ch = hang_between(x, span.height_difference, h, ea, m, g)
        return chord_sag(ch.x, ch.z) - sag

    lo, hi = 0.2 * h0, 5.0 * h0
    if miss(lo) * miss(hi) > 0.0:
        raise CaseError(f"{key}.sag", f"no tension gives a sag of {sag:g} m for this conductor")
    from scipy.optimize import brentq  # here: a 0.2 s import

    return float(brentq(miss, lo, hi, xtol=1e-10 * h0, rtol=1e-14))


def _plan(line: Line) -> tuple[Plan, tuple[StringingChain, ...], np.ndarray]:
    cond, fem = line.conductor, line.fem
    g = fem.gravity
    nc = line.bundle.subconductors
    ea = cond.axial_stiffness
    m_bare = cond.mass_per_length
    yz = line.bundle.offsets()
    yz = yz - yz.mean(axis=0)  # the bundle centre is the centroid of the sub-conductors
    offsets = np.column_stack([np.zeros(len(yz)), yz])
    radius = float(np.sqrt((yz ** 2).sum(axis=1)).mean()) if nc > 1 else 0.0
    spans = line.all_spans
    supports = line.all_supports
    xs_all, kind_all, spacer_all, span_of, chains, mu_all = [], [], [], [], [], []
    accretions = []
    spacer_plans: list[SpacerPlan] = []
    x0, z0 = 0.0, 0.0
    support_station = []
    Xst = []
    for i, sp in enumerate(spans):
        key = f"span{i + 1}"
        acc = line.span_accretion(i)
        accretions.append(acc)
        spc = line.span_spacers(i)
        positions = spc.check_inside(sp) if spc is not None else ()
        x, idx = _grid(sp, positions, f"{key}.spacers" if sp.spacers is not None
                       else "spacers")
        H = _stringing_tension(sp, key, x, ea, m_bare, g)
        _check_stringing(line, i, H, m_bare)
        ch = hang_between(x, sp.height_difference, H, ea, m_bare, g)
        chains.append(ch)
        n = x.size - 1
        kind = np.full(n + 1, KIND_SECTION if spc is None else KIND_SUBCONDUCTOR)
        spacer = np.full(n + 1, -1, dtype=np.int64)
        if spc is not None:
            spacer_plans.append(_spacer_plan(spc, nc, radius))
            kind[idx] = KIND_DAMPER if spacer_plans[-1].damper else KIND_SECTION
            spacer[idx] = len(spacer_plans) - 1
        kind[0] = kind[-1] = KIND_SECTION
        start = 0 if i == 0 else 1  # a support between spans is the left span's last node
        if i == 0:
            support_station.append(0)
        else:
            # the support's station: a bundle section whichever the spans' spacers
            kind_all[-1] = KIND_SECTION
        xs_all.append(x0 + x[start:])
        Xst.append(np.column_stack([x0 + x[start:], np.zeros(n + 1 - start),
                                    z0 + ch.z[start:]]))
        kind_all.extend(kind[start:].tolist())
        spacer_all.extend(spacer[start:].tolist())
        span_of.extend([i] * (n + 1 - start))
        # centred ice is mass on the conductor's axis; ice off it rides on the ice points
        mu_all.append(np.full(n, m_bare + (acc.mean_mass if acc.centred else 0.0)))
        support_station.append(sum(len(a) for a in xs_all) - 1)
        x0 += sp.length
        z0 += sp.height_difference
    X = np.concatenate(Xst)
    span_of_station = np.array(span_of, dtype=np.int64)
    # a support between spans belongs to the right span (layout's convention)
    span_of_station[np.array(support_station[1:-1], dtype=np.int64)] += 1
    l0 = np.concatenate([c.l0 for c in chains])
    mu = np.concatenate(mu_all)
    weight = 0.5 * g * (np.r_[0.0, mu * l0] + np.r_[mu * l0, 0.0])
    spacer_arr = np.array(spacer_all, dtype=np.int64)
    kind_arr = np.array(kind_all, dtype=np.int64)
    for s in np.flatnonzero(spacer_arr >= 0):
        spc = spacer_plans[spacer_arr[s]]
        if not spc.damper:
            weight[s] += spc.mass * g / nc
    # supports: the strings' unstressed lengths from the stringing load
    sup_plans = []
    for j, s in enumerate(supports):
        st = support_station[j]
        if not s.suspension:
            sup_plans.append(SupportPlan(station=st))
            continue
        left, right = chains[j - 1], chains[j]
        w_bare = 0.5 * g * m_bare * (left.l0[-1] + right.l0[0])
        # vertical load of the conductors at the clamp, per sub-conductor (stringing)
        v_cond = w_bare + left.horizontal_tension * left.slope[-1] \
            - right.horizontal_tension * right.slope[0]
        w_hw = g * (s.clamp_mass + 0.5 * s.mass)
        vertical = nc * v_cond + w_hw
        if s.string == "V":
            a = math.radians(s.angle)
            legs = np.array([[0.0, s.length * math.sin(a), s.length * math.cos(a)],
                             [0.0, -s.length * math.sin(a), s.length * math.cos(a)]])
            t = np.full(2, vertical / (2.0 * math.cos(a)))
        else:
            legs = np.array([[0.0, 0.0, s.length]])
            t = np.array([vertical])
        sup_plans.append(SupportPlan(station=st, suspension=True, anchors=legs,
                                     l0=s.length / (1.0 + t / s.axial_stiffness),
                                     axial_stiffness=s.axial_stiffness,
                                     moving_mass=s.clamp_mass + s.mass / 3.0,
                                     weight=w_hw, rotation=s.rotation))
    ice = _ice_points(accretions, span_first=np.array(support_station, dtype=np.int64),
                      l0=l0, g=g)
    free6 = np.ones(NODE_DOFS, dtype=bool)
    scale = max(line.bundle.separation, float(np.abs(yz).max(initial=0.0)), 1e-3)
    if np.all(np.abs(yz[:, 1]) < 1e-9 * scale):
        free6[RY] = False  # no sub-conductor off the y axis: θy moves nothing
    if np.all(np.abs(yz[:, 0]) < 1e-9 * scale):
        free6[RZ] = False  # no sub-conductor off the z axis: θz moves nothing
    span_first = np.array(support_station, dtype=np.int64)
    plan = Plan(X=X, kind=kind_arr, spacer=spacer_arr, station_span=span_of_station,
                span_first=span_first, l0=l0, mu=mu, weight=weight, offsets=offsets,
                axial_stiffness=ea, torsional_stiffness=cond.torsional_stiffness,
                rotary_inertia=cond.density * cond.polar_moment, section_free=free6,
                supports=tuple(sup_plans), spacers=tuple(spacer_plans), ice=ice, gravity=g,
                lumped=fem.mass == "lumped", aero_group=_aero_groups(line))
    return plan, tuple(chains), X[:, 0].copy()


def _ice_points(accretions, span_first: np.ndarray, l0: np.ndarray,
                g: float) -> IcePoints | None:
    """The ice off the sub-conductor axes of every span (an eccentricity, different ice per
    sub-conductor, or its own rotary inertia) as the mesh's ice points; None when every
    span's ice is centred (then it is mass on the conductors' axes alone).

    A span with centred ice puts none on the ice points. At a station between two spans
    the ice of the half-elements on either side sits at their common centre of mass (the
    weight's moment is exact; the rotary inertia misses the parallel-axis term of the two
    half-elements about it, ``m |e₁ − e₂|²/4``, a few grams times square millimetres)."""
    if all(acc.centred for acc in accretions):
        return None
    nc = len(accretions[0].mass_per_length)
    ne = l0.size
    mu = np.zeros((ne, nc))
    rj = np.zeros((ne, nc))
    off = np.zeros((ne, nc, 3))
    for i, acc in enumerate(accretions):
        if acc.centred:
            continue
        e = slice(int(span_first[i]), int(span_first[i + 1]))
        mu[e] = acc.mass_per_length
        rj[e] = acc.rotary_inertia
        off[e, :, 1:] = np.array(acc.offsets, dtype=float)
    half = 0.5 * mu * l0[:, None]  # ice mass of every element lumped at either end [kg]
    weight = g * (np.r_[np.zeros((1, nc)), half] + np.r_[half, np.zeros((1, nc))])
    moment = (np.r_[np.zeros((1, nc, 3)), half[..., None] * off]
              + np.r_[half[..., None] * off, np.zeros((1, nc, 3))])
    mass = np.r_[np.zeros((1, nc)), half] + np.r_[half, np.zeros((1, nc))]
    offsets = moment / np.where(mass > 0.0, mass, 1.0)[..., None]
    return IcePoints(offsets=offsets, weight=weight, mu=mu, rotary_inertia=rj)


def _aero_groups(line: Line) -> np.ndarray:
    """The aerodynamic group of every span: spans of one ice angle, tables and twist-rate
    radii share one (a station between spans of two groups is loaded on either side by
    its own span's force law)."""
    keys: list = []
    out = []
    for i in range(len(line.all_spans)):
        ice = line.span_ice(i)
        key = (ice.angle, ice.coefficients, ice.twist_rate_radius)
        if key not in keys:
            keys.append(key)
        out.append(keys.index(key))
    return np.array(out, dtype=np.int64)


def _check_stringing(line: Line, i: int, H: float, m: float) -> None:
    """The plausibility bounds of a single span's tension on a section's span."""
    from icegallop.fem.structure import _check_plausible_tension

    sp = line.all_spans[i]
    key = f"span{i + 1}"
    level = replace(sp, tension=H, sag=None, height_difference=0.0, ice=None, spacers=None)
    try:
        _check_plausible_tension(line.conductor, level, line.fem, m)
    except CaseError as exc:
        raise CaseError(key + exc.key[len("span"):], exc.problem) from None


def _sites(line: Line, lm: LineMesh, sx: np.ndarray) -> tuple[list, list, list, list]:
    """Where the line's devices may sit: a span's section nodes between its supports (the
    arguments of :func:`~icegallop.fem.devices.place_devices` after the devices)."""
    lay = lm.layout
    xs, nodes, el, what = [], [], [], []
    for i, sp in enumerate(line.all_spans):
        st = lay.span_stations(i)
        sec = np.full(st.size, -1, dtype=np.int64)
        for k, s in enumerate(st[1:-1], start=1):
            own = np.arange(lay.first[s], lay.first[s + 1])
            own = own[lay.role[own] == SECTION]
            if own.size:
                sec[k] = own[0]
        xs.append(sx[st] - sx[st[0]])
        nodes.append(sec)
        el.append(sp.element_length)
        has_spacers = line.span_spacers(i) is not None
        what.append("a spacer" if has_spacers else "a node")
    return xs, nodes, el, what


def _place(line: Line, lm: LineMesh, sx: np.ndarray) -> Attachments:
    """The line's clamped devices at their section nodes."""
    return place_devices(clamped(line.devices), *_sites(line, lm, sx))


def _hinge(line: Line, lm: LineMesh, sx: np.ndarray, plan: Plan) -> LineMesh:
    """The line mesh with its torsional dampers, each on a node of its own right after its
    section node (:func:`~icegallop.fem.devices.hinge_dampers`): the layout, the supports'
    nodes and the mesh renumbered."""
    dam: Dampers = place_dampers(hinged(line.devices), *_sites(line, lm, sx),
                                 gravity=plan.gravity)
    m = lm.mesh
    X, theta0, free, new = damper_nodes(m.X, m.theta0, m.free, dam)
    node = damper_numbering(new.size, dam.bundle)[1]
    mesh = hinge_dampers(m, dam, X, theta0, free, pin_stiffness(plan.axial_stiffness, plan.l0),
                         plan.gravity)
    sups = tuple(replace(s, node=int(new[s.node]),
                         anchor=int(new[s.anchor]) if s.anchor >= 0 else -1)
                 for s in lm.supports)
    return replace(lm, mesh=mesh, layout=lm.layout.with_nodes(new, node, dam.bundle),
                   supports=sups)


def build_section(line: Line) -> SectionStructure:
    """Form-find a line section (see the module) and make its loaded no-wind equilibrium
    the reference of its mesh.

    Parameters
    ----------
    line : Line
        With ``spans`` (a line section).

    Returns
    -------
    SectionStructure
    """
    plan, chains, sx = _plan(line)
    lm = line_mesh(plan)
    if clamped(line.devices):
        lm = replace(lm, mesh=attach(lm.mesh, _place(line, lm, sx), plan.gravity))
    if hinged(line.devices):
        lm = _hinge(line, lm, sx, plan)
    nc = plan.offsets.shape[0]
    force_scale = nc * (float(plan.weight.max())
                        + 1e-4 * max(float(c.tension.max()) for c in chains))
    u, it, _ = settle(lm.mesh, force_scale, max(line.total_length, 1.0))
    lm = replace(lm, mesh=rebased(lm.mesh, u))
    return SectionStructure(line_mesh=lm, plan=plan, chains=chains, station_x=sx,
                            settlement=u, element_mass=plan.mu.copy(), newton_iterations=it)


__all__ = ["SectionStructure", "StringingChain", "build_section", "chord_sag", "hang_between"]
