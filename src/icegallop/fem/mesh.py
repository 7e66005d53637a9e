"""The finite-element mesh of a line: nodes, material points, element kernels (compiled).

A mesh is a set of nodes with six DoF each, ``q = (ux, uy, uz, θx, θy, θz)`` (unused ones
fixed in ``free``), and *material points* ``(node, r)`` rigidly attached to them
(:mod:`icegallop.fem.kinematics`). Every element acts on points or on nodes:

strings (:class:`Strings`)
    Two-node cable elements between two material points: ``N = EA (l − l0)/l0`` with the
    exact current length, the tension as geometric stiffness, a mass per unstressed length
    (lumped half at each end, or consistent). A string of zero ``EA`` carries mass only
    (the ice whose centre of mass is off a sub-conductor's axis rides on such a string).
torsions (:class:`Torsions`)
    The torsional stiffness ``GJ`` and rotary inertia ``ρJ`` of a conductor between two
    nodes, on their ``θx``.
point weights and masses (:class:`Points`)
    A weight [N] and an extra mass [kg] at every material point.
bodies (:class:`Bodies`)
    A constant 6×6 inertia on a node (a spacer frame, a sectional model, a pendulum bob).
grounds (:class:`Grounds`)
    A linear spring and dashpot (6×6 each) from a node to the ground.
hinges (:class:`Hinges`)
    Two material points pinned together (a stiff translational spring) and the two nodes'
    rotations tied, with a rotational spring and dashpot about ``θx`` (the arm of a
    spacer-damper on its frame) and stiff springs on the tilts.

The equivalent single-conductor model is one mesh of this kind: every bundle node carries
one material point per sub-conductor, strings join the points of consecutive nodes, one
torsion element per element carries ``Nc GJ``. Sub-conductors that move between spacers
are chains of nodes with a single point at ``r = 0``; a rigid spacer is a node whose points
are the clamps.

Matrices are assembled into 6×6 node blocks: the diagonal ``D (n, 6, 6)`` and the upper
bands ``U (w, n, 6, 6)``, ``U[d-1, j]`` coupling node ``j`` to node ``j + d``
(:mod:`icegallop.fem.banded`); ``w`` is :attr:`Mesh.bandwidth`.

All kernel data are named tuples of arrays (numba reads them as records).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from icegallop.fem.kinematics import frame_into, point_hessian_into, point_into


class Points(NamedTuple):
    """Material points.

    Attributes
    ----------
    node : ndarray of int64, shape (np,)
    offset : ndarray, shape (np, 3)
        Offset from the node in its reference (unrotated) frame [m].
    weight : ndarray, shape (np,)
        Weight at the point, downwards [N] (the strings' weight lumped at their ends
        included).
    mass : ndarray, shape (np,)
        Mass at the point besides the strings' own [kg].
    """

    node: np.ndarray
    offset: np.ndarray
    weight: np.ndarray
    mass: np.ndarray


class Strings(NamedTuple):
    """Cable (string) elements between material points ``a`` and ``b``.

    Attributes
    ----------
    a, b : ndarray of int64, shape (ns,)
        Point indices.
    l0 : ndarray, shape (ns,)
        Unstressed length [m].
    ea : ndarray, shape (ns,)
        Axial stiffness ``EA`` [N].
    mu : ndarray, shape (ns,)
        Mass per unstressed length [kg/m].
    """

    a: np.ndarray
    b: np.ndarray
    l0: np.ndarray
    ea: np.ndarray
    mu: np.ndarray


class Torsions(NamedTuple):
    """Torsion of conductors between nodes ``a`` and ``b`` (on ``θx``).

    Attributes
    ----------
    a, b : ndarray of int64, shape (nt,)
    l0 : ndarray, shape (nt,)
        Length [m].
    gj : ndarray, shape (nt,)
        Torsional stiffness ``GJ`` [N·m²] (of all the conductors the element stands for).
    rj : ndarray, shape (nt,)
        Rotary inertia per length [kg·m], lumped (half at each node) or consistent.
    """

    a: np.ndarray
    b: np.ndarray
    l0: np.ndarray
    gj: np.ndarray
    rj: np.ndarray


class Bodies(NamedTuple):
    """Constant 6×6 inertias on nodes.

    Attributes
    ----------
    node : ndarray of int64, shape (nb,)
    M : ndarray, shape (nb, 6, 6)
        [kg, kg·m, kg·m²].
    """

    node: np.ndarray
    M: np.ndarray


class Grounds(NamedTuple):
    """Linear springs and dashpots from nodes to the ground.

    Attributes
    ----------
    node : ndarray of int64, shape (ng,)
    K, C : ndarray, shape (ng, 6, 6)
        Stiffness [N/m, N·m/rad] and damping [N·s/m, N·m·s/rad] on the node's DoF.
    """

    node: np.ndarray
    K: np.ndarray
    C: np.ndarray


class Hinges(NamedTuple):
    """Pins between material points ``a`` (on a frame) and ``b`` (on an arm).

    The pin is a translational spring ``kt`` on ``p_b − p_a`` (a stiff bushing); the
    rotations of the two nodes are tied by springs ``kr (3,)`` on ``θ_b − θ_a`` (``kr[0]``
    the hinge's own rotational stiffness about ``x``, ``kr[1:]`` stiff) with dashpots
    ``cr (3,)`` likewise.

    Attributes
    ----------
    a, b : ndarray of int64, shape (nh,)
        Point indices.
    kt : ndarray, shape (nh,)
        [N/m].
    kr, cr : ndarray, shape (nh, 3)
        [N·m/rad], [N·m·s/rad].
    dX : ndarray, shape (nh, 3)
        Reference position of the node of ``b`` less that of the node of ``a`` [m], kept
        apart from :attr:`Mesh.X`: the pin is stiff, and the difference of two absolute
        positions hundreds of metres along the line is rounded to ~1e-13 m, which the pin
        would turn into a force of its stiffness times that.
    """

    a: np.ndarray
    b: np.ndarray
    kt: np.ndarray
    kr: np.ndarray
    cr: np.ndarray
    dX: np.ndarray


class Mesh(NamedTuple):
    """Nodes, points and elements.

    Attributes
    ----------
    X : ndarray, shape (n, 3)
        Reference node positions [m].
    theta0 : ndarray, shape (n, 3)
        Reference rotations of the nodes [rad].
    free : ndarray of bool, shape (n, 6)
        Unknown DoFs.
    points, strings, torsions, bodies, grounds, hinges
        See their classes.
    consistent : bool
        Consistent (True) or lumped string and torsion inertia.
    bandwidth : int
        Largest node-index distance an element couples (at least 1), couplings to anchors
        (nodes without a free DoF, e.g. the tower ends of suspension strings) aside.
    """

    X: np.ndarray
    theta0: np.ndarray
    free: np.ndarray
    points: Points
    strings: Strings
    torsions: Torsions
    bodies: Bodies
    grounds: Grounds
    hinges: Hinges
    consistent: bool
    bandwidth: int


class Work(NamedTuple):
    """Work buffers of the force kernels (:func:`make_work`).

    Attributes
    ----------
    F : ndarray, shape (n, 4, 3)
        Node frames (:func:`~icegallop.fem.kinematics.frame_into`).
    P : ndarray, shape (np, 3)
        Point positions [m].
    G : ndarray, shape (np, 3, 3)
        Point lever arms ``∂p/∂θ`` [m/rad].
    fp : ndarray, shape (np, 3)
        Forces on the points [N].
    tension : ndarray, shape (ns,)
        Axial force of every string [N].
    """

    F: np.ndarray
    P: np.ndarray
    G: np.ndarray
    fp: np.ndarray
    tension: np.ndarray


def _i(x) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(x, dtype=np.int64).reshape(-1))


def _f(x, *shape) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, *shape))


def points(node, offset, weight=None, mass=None) -> Points:
    """:class:`Points` from array-likes (weight and mass default to zero)."""
    node = _i(node)
    z = np.zeros(node.size)
    return Points(node, _f(offset, 3), z.copy() if weight is None else _f(weight),
                  z.copy() if mass is None else _f(mass))


def strings(a=(), b=(), l0=(), ea=(), mu=()) -> Strings:
    """:class:`Strings` from array-likes."""
    return Strings(_i(a), _i(b), _f(l0), _f(ea), _f(mu))


def torsions(a=(), b=(), l0=(), gj=(), rj=()) -> Torsions:
    """:class:`Torsions` from array-likes."""
    return Torsions(_i(a), _i(b), _f(l0), _f(gj), _f(rj))


def bodies(node=(), M=None) -> Bodies:
    """:class:`Bodies` from array-likes."""
    node = _i(node)
    return Bodies(node, np.zeros((0, 6, 6)) if M is None else _f(M, 6, 6))


def grounds(node=(), K=None, C=None) -> Grounds:
    """:class:`Grounds` from array-likes (a missing ``K`` or ``C`` is zero)."""
    node = _i(node)
    z = np.zeros((node.size, 6, 6))
    return Grounds(node, z.copy() if K is None else _f(K, 6, 6),
                   z.copy() if C is None else _f(C, 6, 6))


def hinges(a=(), b=(), kt=(), kr=None, cr=None, dX=None) -> Hinges:
    """:class:`Hinges` from array-likes (``dX`` defaults to zero: the nodes of both points
    at one place)."""
    a = _i(a)
    z = np.zeros((a.size, 3))
    return Hinges(a, _i(b), _f(kt), z.copy() if kr is None else _f(kr, 3),
                  z.copy() if cr is None else _f(cr, 3), z.copy() if dX is None else _f(dX, 3))


def make_mesh(X, theta0, free, pts: Points, strs: Strings | None = None,
              tors: Torsions | None = None, bods: Bodies | None = None,
              grnd: Grounds | None = None, hngs: Hinges | None = None,
              consistent: bool = False) -> Mesh:
    """A :class:`Mesh` with its bandwidth (missing element sets are empty)."""
    strs = strs if strs is not None else strings()
    tors = tors if tors is not None else torsions()
    bods = bods if bods is not None else bodies()
    grnd = grnd if grnd is not None else grounds()
    hngs = hngs if hngs is not None else hinges()
    node = pts.node
    fixed = ~np.asarray(free, dtype=bool).any(axis=1)  # anchors: nodes that never move
    w = 1
    for a, b in ((node[strs.a], node[strs.b]), (tors.a, tors.b),
                 (node[hngs.a], node[hngs.b])):
        if a.size:
            # a coupling to an anchor is never solved for: it stays out of the band (the
            # kernels drop its off-diagonal blocks)
            moving = ~(fixed[a] | fixed[b])
            if moving.any():
                w = max(w, int(np.abs(a - b)[moving].max()))
    return Mesh(_f(X, 3), _f(theta0, 3), np.ascontiguousarray(np.asarray(free, dtype=bool)),
                pts, strs, tors, bods, grnd, hngs, bool(consistent), w)


def renumbered(mesh: Mesh, new: np.ndarray, X: np.ndarray, theta0: np.ndarray,
               free: np.ndarray) -> Mesh:
    """``mesh`` with its node ``j`` renumbered ``new[j]`` among more nodes (nodes inserted
    between them: the devices' own nodes beside their bundle nodes, so that the band stays
    narrow), its points, elements and bandwidth following.

    Parameters
    ----------
    mesh : Mesh
    new : ndarray of int, shape (n,)
        The new index of every node (increasing).
    X, theta0 : ndarray, shape (N, 3)
        Reference positions and rotations of all ``N ≥ n`` nodes (``X[new]`` is
        ``mesh.X``).
    free : ndarray of bool, shape (N, 6)

    Returns
    -------
    Mesh
        Every point and element as before (the same indices), on the renumbered nodes.
    """
    new = _i(new)
    pts, tor, bod, grd = mesh.points, mesh.torsions, mesh.bodies, mesh.grounds
    return make_mesh(X, theta0, free, pts._replace(node=_i(new[pts.node])), mesh.strings,
                     tor._replace(a=_i(new[tor.a]), b=_i(new[tor.b])),
                     bod._replace(node=_i(new[bod.node])),
                     grd._replace(node=_i(new[grd.node])), mesh.hinges,
                     consistent=mesh.consistent)


def make_work(mesh: Mesh) -> Work:
    """Work buffers of the force kernels for ``mesh``."""
    n = mesh.X.shape[0]
    npt = mesh.points.node.shape[0]
    return Work(np.empty((n, 4, 3)), np.empty((npt, 3)), np.empty((npt, 3, 3)),
                np.empty((npt, 3)), np.empty(mesh.strings.l0.shape[0]))


# ---------------------------------------------------------------------------------------
# forces (the hot path of the time stepper)


@njit(cache=True, fastmath=True, error_model="numpy")
def positions_into(mesh, u, work):
    """Node frames, point positions and lever arms at the state ``u (n, 6)``."""
    F = work.F
    X = mesh.X
    th0 = mesh.theta0
    for j in range(X.shape[0]):
        frame_into(u[j, 3] + th0[j, 0], u[j, 4] + th0[j, 1], u[j, 5] + th0[j, 2], F[j])
    pts = mesh.points
    s = np.empty(3)
    for i in range(pts.node.shape[0]):
        j = pts.node[i]
        r = pts.offset[i]
        point_into(F[j], r[0], r[1], r[2], s, work.G[i])
        for c in range(3):
            work.P[i, c] = X[j, c] + u[j, c] + s[c]


@njit(cache=True, fastmath=True, error_model="numpy")
def point_forces_into(mesh, work):
    """Forces of the strings and the weights on the points, ``work.fp`` (overwritten),
    and the strings' tensions ``work.tension``; needs :func:`positions_into` first."""
    fp = work.fp
    P = work.P
    w = mesh.points.weight
    for i in range(fp.shape[0]):
        fp[i, 0] = 0.0
        fp[i, 1] = 0.0
        fp[i, 2] = w[i]
    st = mesh.strings
    for e in range(st.a.shape[0]):
        ea = st.ea[e]
        if ea == 0.0:
            work.tension[e] = 0.0
            continue
        a = st.a[e]
        b = st.b[e]
        d0 = P[b, 0] - P[a, 0]
        d1 = P[b, 1] - P[a, 1]
        d2 = P[b, 2] - P[a, 2]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        N = ea * (length - st.l0[e]) / st.l0[e]
        work.tension[e] = N
        c = N / length
        fp[b, 0] += c * d0
        fp[b, 1] += c * d1
        fp[b, 2] += c * d2
        fp[a, 0] -= c * d0
        fp[a, 1] -= c * d1
        fp[a, 2] -= c * d2


@njit(cache=True, fastmath=True, error_model="numpy")
def node_forces_into(mesh, u, work, out):
    """``out (n, 6)`` = the point forces mapped onto the nodes (``Σ Tᵀ fp``) plus the
    node elements (torsion, grounds, hinges) at ``u`` (overwrites ``out``)."""
    n = out.shape[0]
    for j in range(n):
        for i in range(6):
            out[j, i] = 0.0
    fp = work.fp
    G = work.G
    node = mesh.points.node
    for i in range(node.shape[0]):
        j = node[i]
        f0 = fp[i, 0]
        f1 = fp[i, 1]
        f2 = fp[i, 2]
        out[j, 0] += f0
        out[j, 1] += f1
        out[j, 2] += f2
        for m in range(3):
            out[j, 3 + m] += G[i, 0, m] * f0 + G[i, 1, m] * f1 + G[i, 2, m] * f2
    tor = mesh.torsions
    th0 = mesh.theta0
    for e in range(tor.a.shape[0]):
        a = tor.a[e]
        b = tor.b[e]
        m = tor.gj[e] * (u[b, 3] + th0[b, 0] - u[a, 3] - th0[a, 0]) / tor.l0[e]
        out[b, 3] += m
        out[a, 3] -= m
    gr = mesh.grounds
    for g in range(gr.node.shape[0]):
        j = gr.node[g]
        for r in range(6):
            acc = 0.0
            for c in range(6):
                acc += gr.K[g, r, c] * u[j, c]
            out[j, r] += acc
    _hinge_forces(mesh, u, work, out)


@njit(cache=True, inline="always")
def _pin_gap(mesh, h, u, F, pa, pb, gap):
    """``gap = p_b − p_a`` of hinge ``h``'s two points, summed from the differences of
    their nodes' reference positions (:attr:`Hinges.dX`), displacements and rotated
    offsets: the pin is stiff, and the difference of the points' absolute positions
    (hundreds of metres) would give it a round-off force of its stiffness times 1e-13 m."""
    node = mesh.points.node
    na = node[pa]
    nb = node[pb]
    ra = mesh.points.offset[pa]
    rb = mesh.points.offset[pb]
    dX = mesh.hinges.dX
    for c in range(3):
        sa = ra[0] * F[na, 0, c] + ra[1] * F[na, 1, c] + ra[2] * F[na, 2, c]
        sb = rb[0] * F[nb, 0, c] + rb[1] * F[nb, 1, c] + rb[2] * F[nb, 2, c]
        gap[c] = dX[h, c] + (u[nb, c] - u[na, c]) + (sb - sa)


@njit(cache=True, fastmath=True, error_model="numpy")
def _hinge_forces(mesh, u, work, out):
    hg = mesh.hinges
    node = mesh.points.node
    th0 = mesh.theta0
    G = work.G
    gap = np.empty(3)
    for h in range(hg.a.shape[0]):
        pa = hg.a[h]
        pb = hg.b[h]
        na = node[pa]
        nb = node[pb]
        k = hg.kt[h]
        _pin_gap(mesh, h, u, work.F, pa, pb, gap)
        for c in range(3):
            t = k * gap[c]
            out[nb, c] += t
            out[na, c] -= t
            for m in range(3):
                out[nb, 3 + m] += G[pb, c, m] * t
                out[na, 3 + m] -= G[pa, c, m] * t
        for m in range(3):
            t = hg.kr[h, m] * (u[nb, 3 + m] + th0[nb, m] - u[na, 3 + m] - th0[na, m])
            out[nb, 3 + m] += t
            out[na, 3 + m] -= t


@njit(cache=True)
def hinge_update(mesh, u, du):
    """The state ``u + du`` of a Newton step with the pins' second order removed.

    A pin's gap ``g = p_b − p_a`` is nonlinear in the two nodes' rotations: a step that
    turns an arm about its hinge by ``δφ`` opens the linearised pin by ``|h| δφ²/2``, and
    the stiff pin turns that into a force of its stiffness times it, which cuts Newton's
    steps (and its quadratic convergence) down to rotations of ~1e-4 rad. The update here
    moves every arm node (the node of ``b``; one pin per arm) so that its gap is the
    linear prediction ``g(u) + (∂g/∂q) du`` exactly: the step keeps its first order, the
    gap is consistent to every order, and at a converged state (``du → 0``) nothing
    changes, so the solution is the penalty model's own.

    Parameters
    ----------
    u, du : ndarray, shape (n, 6)
        The state and the Newton step [m, rad].

    Returns
    -------
    ndarray, shape (n, 6)
        The new state (a new array; ``u + du`` when the mesh has no hinges).
    """
    out = u + du
    hg = mesh.hinges
    if hg.a.shape[0] == 0:
        return out
    node = mesh.points.node
    work = make_work_jit(mesh)
    positions_into(mesh, u, work)
    G = work.G
    gap = np.empty(3)
    pred = np.empty((hg.a.shape[0], 3))
    for h in range(hg.a.shape[0]):
        pa = hg.a[h]
        pb = hg.b[h]
        na = node[pa]
        nb = node[pb]
        _pin_gap(mesh, h, u, work.F, pa, pb, gap)
        for c in range(3):
            acc = gap[c] + du[nb, c] - du[na, c]
            for m in range(3):
                acc += G[pb, c, m] * du[nb, 3 + m] - G[pa, c, m] * du[na, 3 + m]
            pred[h, c] = acc
    positions_into(mesh, out, work)
    for h in range(hg.a.shape[0]):
        nb = node[hg.b[h]]
        _pin_gap(mesh, h, out, work.F, hg.a[h], hg.b[h], gap)
        for c in range(3):
            if mesh.free[nb, c]:
                out[nb, c] += pred[h, c] - gap[c]
    return out


@njit(cache=True)
def internal_force(mesh, u):
    """Internal force plus weight on the node DoF, and the strings' tensions.

    Returns
    -------
    f : ndarray, shape (n, 6)
        ``∂(U + V)/∂q`` [N, N·m]: zero at a static no-wind equilibrium.
    tension : ndarray, shape (ns,)
        [N].
    """
    work = make_work_jit(mesh)
    positions_into(mesh, u, work)
    point_forces_into(mesh, work)
    f = np.empty((u.shape[0], 6))
    node_forces_into(mesh, u, work, f)
    return f, work.tension.copy()


@njit(cache=True)
def make_work_jit(mesh):
    """:func:`make_work` inside compiled code."""
    n = mesh.X.shape[0]
    npt = mesh.points.node.shape[0]
    return Work(np.empty((n, 4, 3)), np.empty((npt, 3)), np.empty((npt, 3, 3)),
                np.empty((npt, 3)), np.empty(mesh.strings.l0.shape[0]))


@njit(cache=True)
def energy(mesh, u):
    """Strain energy plus the potential of the weights (up to a constant) [J]; the
    internal force is its gradient."""
    work = make_work_jit(mesh)
    positions_into(mesh, u, work)
    P = work.P
    pts = mesh.points
    e = 0.0
    for i in range(pts.node.shape[0]):
        e += pts.weight[i] * (P[i, 2] - mesh.X[pts.node[i], 2])
    st = mesh.strings
    for s in range(st.a.shape[0]):
        if st.ea[s] == 0.0:
            continue
        d0 = P[st.b[s], 0] - P[st.a[s], 0]
        d1 = P[st.b[s], 1] - P[st.a[s], 1]
        d2 = P[st.b[s], 2] - P[st.a[s], 2]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        e += 0.5 * st.ea[s] * (length - st.l0[s]) ** 2 / st.l0[s]
    tor = mesh.torsions
    th0 = mesh.theta0
    for t in range(tor.a.shape[0]):
        a = tor.a[t]
        b = tor.b[t]
        e += 0.5 * tor.gj[t] * (u[b, 3] + th0[b, 0] - u[a, 3] - th0[a, 0]) ** 2 / tor.l0[t]
    gr = mesh.grounds
    for g in range(gr.node.shape[0]):
        j = gr.node[g]
        for r in range(6):
            for c in range(6):
                e += 0.5 * u[j, r] * gr.K[g, r, c] * u[j, c]
    hg = mesh.hinges
    gap = np.empty(3)
    for h in range(hg.a.shape[0]):
        na = pts.node[hg.a[h]]
        nb = pts.node[hg.b[h]]
        _pin_gap(mesh, h, u, work.F, hg.a[h], hg.b[h], gap)
        for c in range(3):
            e += 0.5 * hg.kt[h] * gap[c] ** 2
            e += 0.5 * hg.kr[h, c] * (u[nb, 3 + c] + th0[nb, c] - u[na, 3 + c]
                                      - th0[na, c]) ** 2
    return e


# ---------------------------------------------------------------------------------------
# matrices


@njit(cache=True, inline="always")
def _add_block(D, U, na, nb, B, scale):
    """Add ``scale · B`` to the block (na, nb) of a symmetric matrix kept as its diagonal
    ``D`` and upper bands ``U`` (a block below the diagonal goes in transposed). A block
    beyond the band couples a node to an anchor (a node without free DoF, see
    :func:`make_mesh`) and is dropped: no solve ever reads it."""
    if na == nb:
        for r in range(6):
            for c in range(6):
                D[na, r, c] += scale * B[r, c]
    elif na < nb:
        d = nb - na - 1
        if d >= U.shape[0]:
            return
        for r in range(6):
            for c in range(6):
                U[d, na, r, c] += scale * B[r, c]
    else:
        d = na - nb - 1
        if d >= U.shape[0]:
            return
        for r in range(6):
            for c in range(6):
                U[d, nb, c, r] += scale * B[r, c]


@njit(cache=True, inline="always")
def _tkt(A, Ga, Gb, out):
    """``out = [I | Ga]ᵀ A [I | Gb]`` for a 3×3 ``A`` (a 6×6 block)."""
    for r in range(3):
        for c in range(3):
            out[r, c] = A[r, c]
    for r in range(3):
        for m in range(3):
            acc = 0.0
            for q in range(3):
                acc += A[r, q] * Gb[q, m]
            out[r, 3 + m] = acc  # A Gb
    for m in range(3):
        for c in range(3):
            acc = 0.0
            for q in range(3):
                acc += Ga[q, m] * A[q, c]
            out[3 + m, c] = acc  # Gaᵀ A
    for m in range(3):
        for p in range(3):
            acc = 0.0
            for q in range(3):
                acc += out[3 + m, q] * Gb[q, p]
            out[3 + m, 3 + p] = acc  # Gaᵀ A Gb


@njit(cache=True)
def tangent(mesh, u, material=1.0):
    """Internal force and its exact tangent stiffness.

    ``material`` scales the strings' material axial stiffness ``EA/l0`` in the tangent (1:
    the exact tangent; 0: the geometric stiffness of the tensions alone, ``N/l (I − ddᵀ)``,
    with the same tensions — for a Rayleigh damping that leaves the strings' stretching
    undamped).

    Returns
    -------
    f : ndarray, shape (n, 6)
        As :func:`internal_force`.
    D : ndarray, shape (n, 6, 6)
        Diagonal blocks of ``∂f/∂q``.
    U : ndarray, shape (w, n, 6, 6)
        Upper bands (the lower ones are their transposes).
    """
    n = u.shape[0]
    w = mesh.bandwidth
    work = make_work_jit(mesh)
    positions_into(mesh, u, work)
    point_forces_into(mesh, work)
    f = np.empty((n, 6))
    node_forces_into(mesh, u, work, f)
    D = np.zeros((n, 6, 6))
    U = np.zeros((w, n, 6, 6))
    pts = mesh.points
    # second derivatives of the kinematics against the total force on every point
    s = np.empty(3)
    Gt = np.empty((3, 3))
    H = np.empty((3, 3, 3))
    for i in range(pts.node.shape[0]):
        j = pts.node[i]
        r = pts.offset[i]
        if r[0] == 0.0 and r[1] == 0.0 and r[2] == 0.0:
            continue
        point_hessian_into(work.F[j], r[0], r[1], r[2], s, Gt, H)
        fp = work.fp[i]
        for m in range(3):
            for q in range(3):
                D[j, 3 + m, 3 + q] += fp[0] * H[0, m, q] + fp[1] * H[1, m, q] \
                    + fp[2] * H[2, m, q]
    st = mesh.strings
    kk = np.empty((3, 3))
    B = np.empty((6, 6))
    d = np.empty(3)
    for e in range(st.a.shape[0]):
        if st.ea[e] == 0.0:
            continue
        a = st.a[e]
        b = st.b[e]
        for c in range(3):
            d[c] = work.P[b, c] - work.P[a, c]
        length = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        for c in range(3):
            d[c] /= length
        N = work.tension[e]
        ka = material * st.ea[e] / st.l0[e]
        kb = N / length
        for r in range(3):
            for c in range(3):
                kk[r, c] = (ka - kb) * d[r] * d[c]
            kk[r, r] += kb
        na = pts.node[a]
        nb = pts.node[b]
        Ga = work.G[a]
        Gb = work.G[b]
        _tkt(kk, Ga, Ga, B)
        _add_block(D, U, na, na, B, 1.0)
        _tkt(kk, Gb, Gb, B)
        _add_block(D, U, nb, nb, B, 1.0)
        _tkt(kk, Ga, Gb, B)
        if na == nb:  # both ends on one node: the coupling and its transpose
            for r in range(6):
                for c in range(6):
                    D[na, r, c] -= B[r, c] + B[c, r]
        else:
            _add_block(D, U, na, nb, B, -1.0)
    tor = mesh.torsions
    for t in range(tor.a.shape[0]):
        kt = tor.gj[t] / tor.l0[t]
        a = tor.a[t]
        b = tor.b[t]
        D[a, 3, 3] += kt
        D[b, 3, 3] += kt
        B[:, :] = 0.0
        B[3, 3] = 1.0
        _add_block(D, U, a, b, B, -kt)
    gr = mesh.grounds
    for g in range(gr.node.shape[0]):
        D[gr.node[g]] += gr.K[g]
    _hinge_tangent(mesh, u, work, D, U)
    return f, D, U


@njit(cache=True)
def _hinge_tangent(mesh, u, work, D, U):
    hg = mesh.hinges
    node = mesh.points.node
    kk = np.zeros((3, 3))
    B = np.empty((6, 6))
    s = np.empty(3)
    Gt = np.empty((3, 3))
    H = np.empty((3, 3, 3))
    gap = np.empty(3)
    for h in range(hg.a.shape[0]):
        pa = hg.a[h]
        pb = hg.b[h]
        na = node[pa]
        nb = node[pb]
        k = hg.kt[h]
        for c in range(3):
            kk[c, c] = k
        Ga = work.G[pa]
        Gb = work.G[pb]
        _tkt(kk, Ga, Ga, B)
        _add_block(D, U, na, na, B, 1.0)
        _tkt(kk, Gb, Gb, B)
        _add_block(D, U, nb, nb, B, 1.0)
        _tkt(kk, Ga, Gb, B)
        _add_block(D, U, na, nb, B, -1.0)
        # the pin force on the lever arms: t · H at both points
        _pin_gap(mesh, h, u, work.F, pa, pb, gap)
        for side in range(2):
            p = pb if side == 0 else pa
            j = nb if side == 0 else na
            sign = 1.0 if side == 0 else -1.0
            r = mesh.points.offset[p]
            point_hessian_into(work.F[j], r[0], r[1], r[2], s, Gt, H)
            for m in range(3):
                for q in range(3):
                    acc = 0.0
                    for c in range(3):
                        acc += k * gap[c] * H[c, m, q]
                    D[j, 3 + m, 3 + q] += sign * acc
        B[:, :] = 0.0
        for m in range(3):
            D[na, 3 + m, 3 + m] += hg.kr[h, m]
            D[nb, 3 + m, 3 + m] += hg.kr[h, m]
            B[3 + m, 3 + m] = hg.kr[h, m]
        _add_block(D, U, na, nb, B, -1.0)


@njit(cache=True)
def mass(mesh, u):
    """Mass matrix mapped through the kinematics at ``u``.

    Returns
    -------
    D : ndarray, shape (n, 6, 6)
    U : ndarray, shape (w, n, 6, 6)
    """
    n = u.shape[0]
    work = make_work_jit(mesh)
    positions_into(mesh, u, work)
    D = np.zeros((n, 6, 6))
    U = np.zeros((mesh.bandwidth, n, 6, 6))
    eye = np.eye(3)
    B = np.empty((6, 6))
    pts = mesh.points
    G = work.G
    st = mesh.strings
    for e in range(st.a.shape[0]):
        me = st.mu[e] * st.l0[e]
        if me == 0.0:
            continue
        a = st.a[e]
        b = st.b[e]
        na = pts.node[a]
        nb = pts.node[b]
        end = 0.5 * me if not mesh.consistent else me / 3.0
        _tkt(eye, G[a], G[a], B)
        _add_block(D, U, na, na, B, end)
        _tkt(eye, G[b], G[b], B)
        _add_block(D, U, nb, nb, B, end)
        if mesh.consistent:
            _tkt(eye, G[a], G[b], B)
            if na == nb:
                for r in range(6):
                    for c in range(6):
                        D[na, r, c] += me / 6.0 * (B[r, c] + B[c, r])
            else:
                _add_block(D, U, na, nb, B, me / 6.0)
    for i in range(pts.node.shape[0]):
        if pts.mass[i] != 0.0:
            _tkt(eye, G[i], G[i], B)
            _add_block(D, U, pts.node[i], pts.node[i], B, pts.mass[i])
    tor = mesh.torsions
    for t in range(tor.a.shape[0]):
        je = tor.rj[t] * tor.l0[t]
        a = tor.a[t]
        b = tor.b[t]
        if not mesh.consistent:
            D[a, 3, 3] += 0.5 * je
            D[b, 3, 3] += 0.5 * je
        else:
            D[a, 3, 3] += je / 3.0
            D[b, 3, 3] += je / 3.0
            B[:, :] = 0.0
            B[3, 3] = 1.0
            _add_block(D, U, a, b, B, je / 6.0)
    bd = mesh.bodies
    for k in range(bd.node.shape[0]):
        D[bd.node[k]] += bd.M[k]
    return D, U


@njit(cache=True)
def element_damping(mesh):
    """The dashpots of the mesh (grounds, hinges) as a matrix: ``D (n, 6, 6)``,
    ``U (w, n, 6, 6)`` (linear, constant)."""
    n = mesh.X.shape[0]
    D = np.zeros((n, 6, 6))
    U = np.zeros((mesh.bandwidth, n, 6, 6))
    gr = mesh.grounds
    for g in range(gr.node.shape[0]):
        D[gr.node[g]] += gr.C[g]
    hg = mesh.hinges
    B = np.zeros((6, 6))
    node = mesh.points.node
    for h in range(hg.a.shape[0]):
        na = node[hg.a[h]]
        nb = node[hg.b[h]]
        for m in range(3):
            D[na, 3 + m, 3 + m] += hg.cr[h, m]
            D[nb, 3 + m, 3 + m] += hg.cr[h, m]
            B[3 + m, 3 + m] = hg.cr[h, m]
        _add_block(D, U, na, nb, B, -1.0)
    return D, U
