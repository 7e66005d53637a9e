"""Devices clamped to the bundle as material points and bodies of the mesh.

A device (:class:`~icegallop.model.devices.Device`) rigidly clamped to a bundle node is
a material point of that node at the device's centre of mass, carrying its mass and its
weight, and a body holding its own rotary inertia about the line. The exact kinematics
of the points (:mod:`icegallop.fem.kinematics`) then give everything else: a pendulum's
rotary inertia ``m r²`` about the bundle axis and the inertial coupling of its offset
mass, the gravity stiffness ``m g r cos φ`` of its weight on the lever arm, the moment
``m g r sin φ`` of an arm turned by ``φ`` off the vertical, at any rotation.

A torsional damper (:func:`~icegallop.model.devices.hinged`) turns on a joint of its own:
it is a node of the mesh beside its bundle node (:func:`damper_numbering`: numbered right
after it, so that the band stays narrow — an element across it couples nodes one farther
apart), pinned to the bundle node's centre (:class:`~icegallop.fem.mesh.Hinges`: a stiff
pin on the translations, the joint's spring and dashpot on the rotation about the line).
Its mass is a material point of that node at the damper's centre of mass (its weight, its
inertia ``m r²`` about the hinge and its inertial coupling with the bundle's translations
through the pin) and its own rotary inertia a body. The node's tilts are fixed: the damper
turns about the line only, and its tilt inertia (a few ``m r²``, against a bundle's tilt
stiffness of its sub-conductors' ``EA``) is left out.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from icegallop.conventions import RX
from icegallop.errors import CaseError
from icegallop.fem import mesh as fe

#: stiffness of a torsional damper's pin (and of a rigid joint, per m²) relative to the
#: sub-conductor's ``EA/ℓ`` of its shortest element [N/m, N·m/rad]: the pin's compliance
#: lowers a mode by about ``(ω/ω_pin)²`` of the damper's share of it, ``ω_pin = √(k/m)``
#: (a rigid joint is the clamped device to ~1e-6 at 6 Hz); a spacer-damper's pin, ten
#: times stiffer (:data:`~icegallop.fem.line_mesh.PIN_STIFFNESS`), would double the
#: time domain's Newton iterations on the benchmark (52 000 against 29 000 in 200 s at
#: 20 m/s, with 105 refactorisations against none)
DAMPER_PIN_STIFFNESS = 100.0


@dataclass(frozen=True, eq=False)
class Attachments:
    """Devices at mesh nodes.

    Attributes
    ----------
    node : ndarray of int64, shape (k,)
        The bundle node of every device.
    offset : ndarray, shape (k, 3)
        Its centre of mass from the node, in the untwisted section [m].
    mass : ndarray, shape (k,)
        [kg].
    inertia : ndarray, shape (k,)
        Its own rotary inertia about the line through its centre of mass [kg·m²].
    """

    node: np.ndarray
    offset: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray

    def __len__(self) -> int:
        return int(self.node.size)


def place_devices(devices, span_x: list[np.ndarray], span_nodes: list[np.ndarray],
                  element: list[float], what: list[str]) -> Attachments:
    """Where every device sits: the bundle node at its position.

    Parameters
    ----------
    devices : sequence of Device
    span_x : list of ndarray
        Per span, the stations' distances from its left support [m].
    span_nodes : list of ndarray of int
        Per span, every station's bundle node (−1: no bundle node there, sub-conductors
        only).
    element : list of float
        Per span, its element length [m] (the tolerance of a position: 1e-6 of it).
    what : list of str
        Per span, where a device may sit, for messages (``"a spacer"``, ``"a node"``).

    Returns
    -------
    Attachments

    Raises
    ------
    CaseError
        ``deviceN.position`` not at a bundle node, naming the nearest ones.
    """
    node, offset, mass, inertia = [], [], [], []
    for d in devices:
        i = d.span - 1
        x, nodes = span_x[i], span_nodes[i]
        ok = np.flatnonzero(nodes >= 0)
        j = ok[int(np.argmin(np.abs(x[ok] - d.position)))] if ok.size else -1
        if j < 0 or abs(x[j] - d.position) > 1e-6 * element[i]:
            near = ok[np.argsort(np.abs(x[ok] - d.position))[:2]]
            raise CaseError(f"{d.key}.position",
                            f"{d.position:g} m is not at {what[i]} of span {d.span} (nearest: "
                            f"{' and '.join(f'{x[k]:g} m' for k in sorted(near))})")
        node.append(int(nodes[j]))
        offset.append(d.offset)
        mass.append(d.mass)
        inertia.append(d.rotary_inertia)
    return Attachments(node=np.array(node, dtype=np.int64),
                       offset=np.array(offset, dtype=float).reshape(-1, 3),
                       mass=np.array(mass, dtype=float), inertia=np.array(inertia, dtype=float))


def attach(mesh: fe.Mesh, att: Attachments | None, gravity: float,
           carry_weight: bool = False) -> fe.Mesh:
    """The mesh with the devices' points and bodies appended.

    Parameters
    ----------
    mesh : Mesh
    att : Attachments or None
        None or empty: the mesh itself.
    gravity : float
        [m/s²].
    carry_weight : bool
        Hold the devices' weight at the node's centre (an upward point force as large):
        for a model whose springs carry its weight, so that only the lever arm of the
        weight acts (a rigid section on springs).

    Returns
    -------
    Mesh
        Points and bodies appended after the mesh's own (every other index unchanged).
    """
    if att is None or not len(att):
        return mesh
    pts = mesh.points
    w = att.mass * gravity
    node, offset, weight, mass = [att.node], [att.offset], [w], [att.mass]
    if carry_weight:
        node.append(att.node)
        offset.append(np.zeros_like(att.offset))
        weight.append(-w)
        mass.append(np.zeros_like(w))
    new = fe.points(np.r_[pts.node, *node], np.r_[pts.offset, *offset],
                    np.r_[pts.weight, *weight], np.r_[pts.mass, *mass])
    bods = mesh.bodies
    M = np.zeros((len(att), 6, 6))
    M[:, RX, RX] = att.inertia
    keep = att.inertia > 0.0
    bodies = fe.bodies(np.r_[bods.node, att.node[keep]],
                       np.concatenate([bods.M.reshape(-1, 6, 6), M[keep]]))
    return mesh._replace(points=new, bodies=bodies)


@dataclass(frozen=True, eq=False)
class Dampers:
    """Torsional dampers at bundle nodes, each to have a node of its own.

    Attributes
    ----------
    bundle : ndarray of int64, shape (k,)
        The bundle node of every damper, in the numbering without the dampers' nodes.
    offset : ndarray, shape (k, 3)
        Its centre of mass from the hinge (the bundle centre), untwisted [m].
    mass : ndarray, shape (k,)
        [kg].
    inertia : ndarray, shape (k,)
        Its own rotary inertia about the line through its centre of mass [kg·m²].
    stiffness, damping : ndarray, shape (k,)
        Its joint's about the line [N·m/rad] (``inf``: rigid) and [N·m·s/rad].
    gap : ndarray, shape (k, 3)
        Its pin's gap at the reference (its node's displacement less the bundle node's
        in the settling, kept apart from the nodes' positions as
        :attr:`Hinges.dX <icegallop.fem.mesh.Hinges>`): the pin's stretch under the
        damper's weight, so that the reference is an equilibrium [m].
    """

    bundle: np.ndarray
    offset: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gap: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.gap is None:
            object.__setattr__(self, "gap", np.zeros((len(self), 3)))

    def settled(self, u: np.ndarray, n: int) -> Dampers:
        """The dampers after a settling ``u (n + k, 6)`` of a mesh of ``n`` nodes besides
        theirs has been made its reference: the pins' gaps moved with their nodes."""
        new, node = damper_numbering(n, self.bundle)
        return replace(self, gap=self.gap + u[node, :3] - u[new[self.bundle], :3])

    def __len__(self) -> int:
        return int(self.bundle.size)


def place_dampers(devices, span_x: list[np.ndarray], span_nodes: list[np.ndarray],
                  element: list[float], what: list[str], gravity: float) -> Dampers:
    """Where every torsional damper sits (the bundle node at its position, as
    :func:`place_devices`) and its joint (:meth:`Device.joint
    <icegallop.model.devices.Device.joint>` at ``gravity`` [m/s²]).

    Raises
    ------
    CaseError
        ``deviceN.position`` not at a bundle node; ``deviceN.frequency`` too low.
    """
    at = place_devices(devices, span_x, span_nodes, element, what)
    joints = np.array([d.joint(gravity) for d in devices], dtype=float).reshape(-1, 2)
    r2 = np.sum(at.offset ** 2, axis=1)
    return Dampers(bundle=at.node, offset=at.offset, mass=at.mass,
                   inertia=np.array([d.rotary_inertia for d in devices], dtype=float)
                   - at.mass * r2,
                   stiffness=joints[:, 0], damping=joints[:, 1])


def damper_numbering(n: int, bundle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The numbering of ``n`` nodes with a damper's node right after its bundle node (a
    node's dampers in the order given).

    Parameters
    ----------
    n : int
        Nodes without the dampers'.
    bundle : ndarray of int, shape (k,)

    Returns
    -------
    new : ndarray of int64, shape (n,)
        The new index of every node.
    node : ndarray of int64, shape (k,)
        Every damper's node.
    """
    bundle = np.asarray(bundle, dtype=np.int64)
    before = np.searchsorted(np.sort(bundle), np.arange(n), side="left")
    new = np.arange(n, dtype=np.int64) + before
    order = np.argsort(bundle, kind="stable")
    rank = np.empty(bundle.size, dtype=np.int64)
    for i, d in enumerate(order):
        rank[d] = int(np.sum(bundle[order[:i]] == bundle[d]))
    return new, (new[bundle] + 1 + rank).astype(np.int64)


def damper_nodes(X: np.ndarray, theta0: np.ndarray, free: np.ndarray, dampers: Dampers
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Nodal arrays with the dampers' nodes inserted (:func:`damper_numbering`): each at
    its bundle node's place and rotation, free in the translations and the rotation
    about the line the bundle node has free.

    Parameters
    ----------
    X, theta0 : ndarray, shape (n, 3)
    free : ndarray of bool, shape (n, 6)
    dampers : Dampers

    Returns
    -------
    X, theta0 : ndarray, shape (n + k, 3)
    free : ndarray of bool, shape (n + k, 6)
    new : ndarray of int64, shape (n,)
        The new index of every node.
    """
    n = X.shape[0]
    new, node = damper_numbering(n, dampers.bundle)
    N = n + len(dampers)
    out = []
    for a in (X, theta0, free):
        b = np.zeros((N, a.shape[1]), dtype=a.dtype)
        b[new] = a
        b[node] = a[dampers.bundle]
        out.append(b)
    out[2][node, RX + 1:] = False  # the damper turns about the line only
    return out[0], out[1], out[2], new


def hinge_dampers(mesh: fe.Mesh, dampers: Dampers | None, X: np.ndarray, theta0: np.ndarray,
                  free: np.ndarray, pin: float, gravity: float) -> fe.Mesh:
    """The mesh with the dampers' nodes inserted and their points, bodies and joints.

    Parameters
    ----------
    mesh : Mesh
        Without the dampers' nodes.
    dampers : Dampers or None
        None or empty: the mesh itself.
    X, theta0 : ndarray, shape (n + k, 3)
        Every node's reference, the dampers' included (:func:`damper_nodes`).
    free : ndarray of bool, shape (n + k, 6)
    pin : float
        Stiffness of the pins [N/m]; a rigid joint (``inf``) turns on a spring of ``pin``
        times 1 m² [N·m/rad].
    gravity : float
        [m/s²].

    Returns
    -------
    Mesh
        The nodes renumbered (:func:`damper_numbering`); points, bodies and hinges
        appended after the mesh's own.
    """
    if dampers is None or not len(dampers):
        return mesh
    new, node = damper_numbering(mesh.X.shape[0], dampers.bundle)
    m = fe.renumbered(mesh, new, X, theta0, free)
    k = len(dampers)
    pts = m.points
    base = pts.node.size
    hub = new[dampers.bundle]
    zero = np.zeros((k, 3))
    # per damper: the pin's point on the bundle node, its point on the damper's node (both
    # at the hinge: the gap is linear in the translations) and the damper's centre of mass
    pnode = np.column_stack([hub, node, node]).ravel()
    poff = np.stack([zero, zero, dampers.offset], axis=1).reshape(-1, 3)
    pw = np.column_stack([np.zeros(k), np.zeros(k), dampers.mass * gravity]).ravel()
    pm = np.column_stack([np.zeros(k), np.zeros(k), dampers.mass]).ravel()
    new_pts = fe.points(np.r_[pts.node, pnode], np.r_[pts.offset, poff],
                        np.r_[pts.weight, pw], np.r_[pts.mass, pm])
    M = np.zeros((k, 6, 6))
    M[:, RX, RX] = dampers.inertia
    bods = fe.bodies(np.r_[m.bodies.node, node],
                     np.concatenate([m.bodies.M.reshape(-1, 6, 6), M]))
    kr = np.zeros((k, 3))
    kr[:, 0] = np.where(np.isinf(dampers.stiffness), pin, dampers.stiffness)
    cr = np.zeros((k, 3))
    cr[:, 0] = dampers.damping
    h = m.hinges
    a = base + 3 * np.arange(k)
    hngs = fe.hinges(np.r_[h.a, a], np.r_[h.b, a + 1], np.r_[h.kt, np.full(k, pin)],
                     np.r_[h.kr.reshape(-1, 3), kr], np.r_[h.cr.reshape(-1, 3), cr],
                     np.r_[h.dX.reshape(-1, 3), dampers.gap])
    return fe.make_mesh(m.X, m.theta0, m.free, new_pts, m.strings, m.torsions, bods, m.grounds,
                        hngs, consistent=m.consistent)


def pin_stiffness(axial_stiffness: float, l0: np.ndarray) -> float:
    """The stiffness of a damper's pin [N/m]: :data:`DAMPER_PIN_STIFFNESS` times the
    sub-conductor's ``EA/ℓ`` of its shortest element."""
    return DAMPER_PIN_STIFFNESS * axial_stiffness / float(np.min(l0))


__all__ = ["Attachments", "Dampers", "attach", "damper_nodes", "damper_numbering",
           "hinge_dampers", "pin_stiffness", "place_dampers", "place_devices"]
