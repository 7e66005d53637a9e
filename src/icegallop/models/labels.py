"""Labels of mode shapes: direction and number of loops (Table 4 of the benchmark paper).

Modes are labelled by their dominant direction (the largest share of kinetic energy
among horizontal ``uy``, vertical ``uz``, torsional ``θx``, longitudinal ``ux`` and the
section tilts ``θy, θz``) and by their number of loops. Antisymmetric modes (about
midspan) count their half-waves directly. Symmetric vertical and torsional modes are
distorted by the sag (the catenary / Irvine effect raises and reshapes them, adding small
end lobes), so every symmetric mode is numbered by its rank among the symmetric modes of
the same direction: the first is the 1-loop mode, the second the 3-loop mode, and so on
(for the undistorted horizontal modes this is the same as counting half-waves). This is
the labelling of Table 4 of the benchmark paper, where the 1-loop vertical mode at
0.399 Hz lies above the 2-loop ones. A tuned torsional damper splits the mode it is tuned
to into two of one shape on the bundle (the damper turning with or against it): on a model
with dampers, a symmetric mode whose shape along the line is that of an earlier one of the
same direction (MAC above :data:`SAME_SHAPE`) takes its loops instead of the next rank,
and the labels of such a model are numbered where they repeat (``"1-loop torsional
(2)"``).

With spacers the loops are counted on the bundle sections
(:meth:`~icegallop.fem.structure.Structure.sections`); a mode in which most of the
sub-conductors' kinetic energy is in their motion relative to their section's centroid —
the sub-conductors of a sub-span swinging against each other between the spacers — is a
*sub-span* mode (``"sub-span horizontal"``); one in which most of it is in the
sub-conductors' own twist about their axes between spacers is ``"sub-conductor twist"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from icegallop.conventions import RX, RY, RZ, UX, UY, UZ
from icegallop.fem.layout import DEVICE
from icegallop.fem.structure import Structure

_COMPONENTS = {"horizontal": (UY,), "vertical": (UZ,), "torsional": (RX,),
               "longitudinal": (UX,), "tilt": (RY, RZ)}
#: the modal assurance criterion above which two symmetric modes of one direction share a
#: shape along the line (a damper's split pair: ~1; two ranks apart: ~0)
SAME_SHAPE = 0.8


def _symmetric_loops(c: np.ndarray, seen: list, pairs: bool) -> int:
    """The loops of a symmetric mode whose dominant component along the line is ``c``:
    ``2 r − 1`` for the ``r``-th shape of its direction (``seen``: the earlier modes' ``(c,
    loops)``, appended to), or with ``pairs`` the loops of an earlier mode of the same
    shape (:data:`SAME_SHAPE`)."""
    if pairs:
        for prev, loops in seen:
            den = float(np.dot(prev, prev) * np.dot(c, c))
            if den > 0.0 and float(np.dot(prev, c)) ** 2 > SAME_SHAPE * den:
                seen.append((c, loops))
                return loops
    loops = 2 * len({lp for _, lp in seen}) + 1
    seen.append((c, loops))
    return loops


@dataclass(frozen=True)
class ModeLabel:
    """Description of a mode shape.

    Attributes
    ----------
    direction : str
        One of ``horizontal, vertical, torsional, longitudinal, tilt``.
    loops : int
        Number of loops (half-waves) along the span.
    symmetric : bool
        Symmetric about midspan.
    shares : dict
        Share of the kinetic energy in each direction [-] (sums to 1).
    subspan : bool
        A sub-span mode (sub-conductors moving against each other between spacers).
    name : str, optional
        A label that replaces the direction and loops (a sectional model names its modes
        after their dominant DoF).
    """

    direction: str
    loops: int
    symmetric: bool
    shares: dict[str, float] = field(compare=False)
    subspan: bool = False
    name: str | None = None

    @property
    def text(self) -> str:
        """E.g. ``"2-loop vertical"``, ``"sub-span horizontal"`` (or the ``name`` given,
        e.g. a sectional model's ``"heave"``)."""
        if self.name is not None:
            return self.name
        if self.subspan:
            return f"sub-span {self.direction}"
        return f"{self.loops}-loop {self.direction}"


def label_modes(structure: Structure, M, shapes: np.ndarray) -> list[ModeLabel]:
    """Label mode shapes by direction and loops (see the module docstring).

    Parameters
    ----------
    structure : Structure
    M : BlockTri
        Mass matrix used to weigh the directions.
    shapes : ndarray, shape (m, n, 6)
        Real mode shapes in increasing frequency.

    Returns
    -------
    list of ModeLabel
    """
    bundle = structure.own_nodes  # the bundle's nodes (a torsional damper's left out)
    mdiag = np.einsum("jii->ji", M.D)[bundle]  # (n, 6) mass of every DoF
    shapes = np.asarray(shapes)[:, bundle]
    interior = structure.free[bundle].any(axis=1)
    spacers = structure.spacers is not None
    if spacers:
        interior = np.ones(structure.n_stations, dtype=bool)
        interior[[0, -1]] = False
    labels = []
    seen: dict[str, list] = {}
    pairs = structure.dampers is not None
    for phi in shapes:
        own = 0.0
        if spacers:
            energy, relative, own = _section_energies(structure, mdiag, phi)
        else:
            energy = {d: float(sum((mdiag[:, c] * phi[:, c] ** 2).sum() for c in comps))
                      for d, comps in _COMPONENTS.items()}
        total = sum(energy.values()) or 1.0
        shares = {d: e / total for d, e in energy.items()}
        direction = max(shares, key=shares.__getitem__)
        comp = _COMPONENTS[direction][0]
        if direction == "tilt":
            comp = max(_COMPONENTS["tilt"], key=lambda c: (mdiag[:, c] * phi[:, c] ** 2).sum())
        subspan = False
        if spacers:
            subspan = relative > sum(energy.values())
            c = (structure.spacers.layout.section_matrix() @ phi)[interior, comp]
        else:
            c = phi[interior, comp]
        mirrored = c[::-1]
        symmetric = bool(np.linalg.norm(c - mirrored) < np.linalg.norm(c + mirrored))
        if symmetric and direction in ("vertical", "torsional", "longitudinal", "horizontal"):
            loops = _symmetric_loops(c, seen.setdefault(direction, []), pairs)
        else:
            loops = _half_waves(c)
        # the sub-conductors twisting about their own axes between spacers (not a sub-span
        # mode, in which they move round the bundle or against each other)
        twist = spacers and own > 0.5 * (total + relative)
        labels.append(ModeLabel(direction=direction, loops=loops, symmetric=symmetric,
                                shares=shares, subspan=subspan or twist,
                                name="sub-conductor twist" if twist else None))
    return _numbered(labels) if pairs else labels


def _numbered(labels: list[ModeLabel]) -> list[ModeLabel]:
    """Labels made unique: the second mode of one text (a damper's split pair, e.g.) is
    ``"1-loop torsional (2)"``, the third ``"(3)"``."""
    count: dict[str, int] = {}
    out = []
    for lab in labels:
        n = count[lab.text] = count.get(lab.text, 0) + 1
        out.append(lab if n == 1 else replace(lab, name=f"{lab.text} ({n})"))
    return out


def _section_energies(structure: Structure, mdiag: np.ndarray,
                      phi: np.ndarray) -> tuple[dict[str, float], float, float]:
    """A mode's kinetic energy (up to ``ω²/2``) by direction of the bundle sections, and
    the energy of the sub-conductors' motion relative to their sections (a structure with
    spacers).

    At a sub-conductor station the section moves rigidly with the sub-conductors' mean
    translation and the rotation ``θ = Σ m (r × d)ₓ / Σ m r²`` that fits their motion best;
    what is left of their motion is relative. A bundle node is a section itself. The third
    value is the energy of the sub-conductors' own twist about their axes (counted in the
    torsional energy too).
    """
    lay = structure.spacers.layout
    offsets = structure.offsets
    energy = {d: 0.0 for d in _COMPONENTS}
    relative = 0.0
    own = 0.0
    for i in range(lay.n_stations):
        nodes = np.arange(lay.first[i], lay.first[i + 1])
        m, p = mdiag[nodes], phi[nodes]
        if nodes.size == 1:  # a spacer or a support
            for d, comps in _COMPONENTS.items():
                energy[d] += float(sum(m[0, c] * p[0, c] ** 2 for c in comps))
            continue
        mt = m[:, UY]
        t = (mt[:, None] * p[:, :3]).sum(axis=0) / mt.sum()
        d = p[:, :3] - t
        r2 = (offsets[:, 1:] ** 2).sum(axis=1)
        j = float((mt * r2).sum()) or 1.0
        theta = float((mt * (offsets[:, 1] * d[:, 2] - offsets[:, 2] * d[:, 1])).sum()) / j
        rigid = np.column_stack([np.zeros(len(nodes)), -theta * offsets[:, 2],
                                 theta * offsets[:, 1]])
        msum = float(mt.sum())
        energy["longitudinal"] += msum * t[0] ** 2
        energy["horizontal"] += msum * t[1] ** 2
        energy["vertical"] += msum * t[2] ** 2
        twist = float((m[:, RX] * p[:, RX] ** 2).sum())
        own += twist
        energy["torsional"] += j * theta**2 + twist
        relative += float((mt[:, None] * (d - rigid) ** 2).sum())
    return energy, relative, own


def _half_waves(c: np.ndarray) -> int:
    """Half-waves of a sampled shape: sign changes of its significant values, plus one."""
    big = c[np.abs(c) > 1e-3 * np.abs(c).max()]
    return int(np.count_nonzero(np.diff(np.sign(big)) != 0)) + 1


def dof_labels(M, shapes: np.ndarray, free: np.ndarray, names: dict[int, str]) -> list[ModeLabel]:
    """Labels of the modes of a model of a few named DoF: the DoF of most kinetic energy
    (``"heave"``, ``"sway"``, ``"twist"``), numbered when several modes share it
    (``"heave 1"``, ``"heave 2"``).

    Parameters
    ----------
    M : BlockTri or BlockBand
        Mass matrix (its diagonal weighs the DoF).
    shapes : ndarray, shape (m, n, 6)
        Real mode shapes.
    free : ndarray of bool, shape (n, 6)
    names : dict
        Name of every labelled DoF by its index in a node's block of six.

    Returns
    -------
    list of ModeLabel
    """
    mdiag = np.einsum("jii->ji", M.D)
    shares = []
    for phi in shapes:
        energy = {names[d]: float((mdiag[:, d] * phi[:, d] ** 2 * free[:, d]).sum())
                  for d in sorted(names)}
        total = sum(energy.values()) or 1.0
        shares.append({k: v / total for k, v in energy.items()})
    dominant = [max(s, key=s.__getitem__) for s in shares]
    seen: dict[str, int] = {}
    out = []
    for lab, share in zip(dominant, shares, strict=True):
        seen[lab] = seen.get(lab, 0) + 1
        name = f"{lab} {seen[lab]}" if dominant.count(lab) > 1 else lab
        out.append(ModeLabel(direction=lab, loops=0, symmetric=True, shares=share, name=name))
    return out


def _station_energies(layout, offsets: np.ndarray, mdiag: np.ndarray,
                      phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A mode's kinetic energy (up to ``ω²/2``) by direction at every station of a line's
    layout (:class:`~icegallop.fem.layout.Layout`), shape (ns, 5) in the order of
    ``_COMPONENTS``, the energy of the sub-conductors' motion relative to their section,
    shape (ns,) (see :func:`_section_energies`), and that of the sub-conductors' own
    twist about their axes between spacers (in the torsional energy too), shape (ns,).
    Anchors carry none; a spacer-damper's arms count with its frame."""
    from icegallop.fem.layout import SUBCONDUCTOR

    names = list(_COMPONENTS)
    E = np.zeros((layout.n_stations, len(names)))
    rel = np.zeros(layout.n_stations)
    own = np.zeros(layout.n_stations)
    r2 = (offsets[:, 1:] ** 2).sum(axis=1)
    for i in range(layout.n_stations):
        nodes = np.arange(layout.first[i], layout.first[i + 1])
        m, p = mdiag[nodes], phi[nodes]
        if not np.all(layout.role[nodes] == SUBCONDUCTOR):
            for c, comps in enumerate(_COMPONENTS.values()):
                E[i, c] = float(sum((m[:, q] * p[:, q] ** 2).sum() for q in comps))
            continue
        mt = m[:, UY]
        t = (mt[:, None] * p[:, :3]).sum(axis=0) / mt.sum()
        d = p[:, :3] - t
        j = float((mt * r2).sum()) or 1.0
        theta = float((mt * (offsets[:, 1] * d[:, 2] - offsets[:, 2] * d[:, 1])).sum()) / j
        rigid = np.column_stack([np.zeros(len(nodes)), -theta * offsets[:, 2],
                                 theta * offsets[:, 1]])
        msum = float(mt.sum())
        own[i] = float((m[:, RX] * p[:, RX] ** 2).sum())
        E[i] = (msum * t[1] ** 2, msum * t[2] ** 2, j * theta**2 + own[i], msum * t[0] ** 2, 0.0)
        rel[i] = float((mt[:, None] * (d - rigid) ** 2).sum())
    return E, rel, own


def section_labels(layout, offsets: np.ndarray, M, shapes: np.ndarray) -> list[ModeLabel]:
    """Labels of the modes of a line section: the span with the largest share of a mode's
    kinetic energy, then its direction and loops in that span as on a single span
    (:func:`label_modes`: symmetric modes numbered by rank per span and direction, a
    damper's split pair sharing one), e.g.
    ``"span2 1-loop vertical"`` or ``"span1 sub-span horizontal"`` (sub-conductors moving
    against each other between spacers), or ``"span1 sub-conductor twist"`` when most of the
    energy is in the sub-conductors' own twist about their axes.

    Parameters
    ----------
    layout : Layout
        The line's stations (:mod:`icegallop.fem.layout`).
    offsets : ndarray, shape (Nc, 3)
    M : BlockTri or BlockBand
    shapes : ndarray, shape (m, n, 6)

    Returns
    -------
    list of ModeLabel
    """
    mdiag = np.einsum("jii->ji", M.D)
    names = list(_COMPONENTS)
    nsp = layout.n_spans
    seen: dict[tuple[int, str], list] = {}
    pairs = bool(np.any(layout.role == DEVICE))
    out = []
    for phi in shapes:
        E, rel, own = _station_energies(layout, offsets, mdiag, phi)
        per_span = np.array([E[layout.station_span == i].sum() + rel[layout.station_span == i]
                             .sum() for i in range(nsp)])
        k = int(np.argmax(per_span))
        Es = E[layout.station_span == k].sum(axis=0)
        total = float(E.sum()) or 1.0
        shares = {d: float(E[:, c].sum()) / total for c, d in enumerate(names)}
        direction = names[int(np.argmax(Es))]
        comp = _COMPONENTS[direction][0]
        if direction == "tilt":
            comp = RY if Es[names.index("tilt")] and \
                (mdiag[:, RY] * phi[:, RY] ** 2).sum() >= (mdiag[:, RZ] * phi[:, RZ] ** 2).sum() \
                else RZ
        subspan = bool(rel[layout.station_span == k].sum() > Es.sum())
        stations = layout.span_stations(k)[1:-1]
        c = layout.sections(phi)[stations, comp]
        mirrored = c[::-1]
        symmetric = bool(np.linalg.norm(c - mirrored) < np.linalg.norm(c + mirrored))
        if symmetric and direction in ("vertical", "torsional", "longitudinal", "horizontal"):
            loops = _symmetric_loops(c, seen.setdefault((k, direction), []), pairs)
        else:
            loops = _half_waves(c) if c.size else 0
        if own.sum() > 0.5 * (E.sum() + rel.sum()):
            # the sub-conductors twisting about their own axes between spacers, against the
            # string modes in which they move round the bundle ("sub-span")
            text, subspan = "sub-conductor twist", True
        else:
            text = f"sub-span {direction}" if subspan else f"{loops}-loop {direction}"
        out.append(ModeLabel(direction=direction, loops=loops, symmetric=symmetric,
                             shares=shares, subspan=subspan, name=f"span{k + 1} {text}"))
    return _numbered(out) if pairs else out
