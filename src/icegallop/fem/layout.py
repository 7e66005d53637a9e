"""Where the nodes of a line's mesh are: stations along the line, and what each node is.

A *station* is a place along the line where the conductors have nodes: the ends of every
element, supports and spacers included, numbered from the first support to the last. At
a station the bundle is

a *section node* (role :data:`SECTION`)
    one node with six DoF carrying the sub-conductor clamps at the bundle offsets: the
    rigid bundle of the equivalent single-conductor model at every node, a support's clamp
    (a dead-end, or the yoke of a suspension string), a rigid spacer, or the frame of a
    spacer-damper (whose arms, role :data:`ARM`, carry the clamps);
or *sub-conductor nodes* (role :data:`SUBCONDUCTOR`)
    one node per sub-conductor at its offset, with three translations and its own torsion,
    between spacers.

A torsional damper (role :data:`DEVICE`) is a node of its own numbered right after the
section node it is hinged to, at that station.

Nodes are numbered station by station (a station's nodes side by side), so that an element
couples nodes at most about ``Nc`` apart; nodes that belong to no station — the tower ends
of suspension strings (role :data:`ANCHOR`, fixed) — come last.

The *section* of a station — what stations, labels and figures report — is its section
node, or the mean of its sub-conductor nodes (the centroid's translations and the mean of
their torsions).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

#: node roles
SECTION, SUBCONDUCTOR, ARM, ANCHOR, DEVICE = 0, 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class Layout:
    """Stations and node roles of a line's mesh.

    Attributes
    ----------
    station : ndarray of int64, shape (n,)
        Station of every node (−1 for an anchor).
    subconductor : ndarray of int64, shape (n,)
        Sub-conductor of every sub-conductor or arm node; −1 otherwise.
    role : ndarray of int64, shape (n,)
        :data:`SECTION`, :data:`SUBCONDUCTOR`, :data:`ARM`, :data:`ANCHOR` or
        :data:`DEVICE` (a torsional damper's own node, beside its section node).
    first : ndarray of int64, shape (ns + 1,)
        The nodes of station ``i`` are ``first[i]:first[i + 1]``.
    station_span : ndarray of int64, shape (ns,)
        Span of every station (from 0; a support between two spans belongs to the right
        one, the last support to the last span).
    span_first : ndarray of int64, shape (nsp + 1,)
        The stations of span ``i`` are ``span_first[i]`` to ``span_first[i + 1]``, both
        supports included.
    spacer_stations : ndarray of int64, shape (nsc,)
        Stations of the spacers (rigid or spacer-dampers).
    support_stations : ndarray of int64, shape (nsp + 1,)
        Station of every support.
    """

    station: np.ndarray
    subconductor: np.ndarray
    role: np.ndarray
    first: np.ndarray
    station_span: np.ndarray
    span_first: np.ndarray
    spacer_stations: np.ndarray
    support_stations: np.ndarray

    @property
    def n_stations(self) -> int:
        """Number of stations ``ns``."""
        return self.first.size - 1

    @property
    def n_spans(self) -> int:
        """Number of spans."""
        return self.span_first.size - 1

    @cached_property
    def section_nodes(self) -> tuple[np.ndarray, ...]:
        """The nodes whose mean is each station's section: its section node, or its
        sub-conductor nodes."""
        out = []
        for i in range(self.n_stations):
            nodes = np.arange(self.first[i], self.first[i + 1])
            sec = nodes[self.role[nodes] == SECTION]
            out.append(sec if sec.size else nodes[self.role[nodes] == SUBCONDUCTOR])
        return tuple(out)

    @cached_property
    def simple(self) -> bool:
        """True when every station is one section node and no other node exists (the
        equivalent single-conductor model of a span: sections are the nodes themselves)."""
        return bool(np.all(self.role == SECTION)) and self.station.size == self.n_stations

    @cached_property
    def stations_only(self) -> bool:
        """True when every station is one section node (anchors may follow)."""
        return bool(np.all(np.diff(self.first) == 1)
                    and np.all(self.role[:self.n_stations] == SECTION))

    @cached_property
    def _section_operator(self) -> sp.csr_matrix:
        rows, cols, vals = [], [], []
        for i, nodes in enumerate(self.section_nodes):
            rows.append(np.full(nodes.size, i))
            cols.append(nodes)
            vals.append(np.full(nodes.size, 1.0 / nodes.size))
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                     np.concatenate(cols))),
                             shape=(self.n_stations, self.station.size))

    def section_matrix(self) -> np.ndarray:
        """Weights ``S (ns, n)``: a station's section value is ``S @ values``."""
        return self._section_operator.toarray()

    def sections(self, values: np.ndarray) -> np.ndarray:
        """Nodal values ``(..., n, k)`` as the stations' sections ``(..., ns, k)``."""
        values = np.asarray(values)
        if self.simple:
            return values
        if self.stations_only:
            return values[..., :self.n_stations, :]
        v = np.moveaxis(values, -2, 0)
        shape = v.shape
        out = self._section_operator @ v.reshape(shape[0], -1)
        return np.moveaxis(np.asarray(out).reshape(self.n_stations, *shape[1:]), 0, -2)

    def with_nodes(self, new: np.ndarray, node: np.ndarray, bundle: np.ndarray,
                   role: int = DEVICE) -> Layout:
        """The layout with nodes inserted (a torsional damper's beside its section node).

        Parameters
        ----------
        new : ndarray of int, shape (n,)
            The new index of every node.
        node, bundle : ndarray of int, shape (k,)
            Every inserted node (new numbering) and the node it belongs with (old
            numbering): its station.
        role : int

        Returns
        -------
        Layout
        """
        N = new.size + node.size
        station = np.full(N, -1, dtype=np.int64)
        sub = np.full(N, -1, dtype=np.int64)
        roles = np.full(N, role, dtype=np.int64)
        station[new], sub[new], roles[new] = self.station, self.subconductor, self.role
        station[node] = self.station[bundle]
        ns = self.n_stations
        first = np.r_[[int(np.flatnonzero(station == i)[0]) for i in range(ns)],
                      int(np.flatnonzero(station >= 0)[-1]) + 1].astype(np.int64)
        return Layout(station=station, subconductor=sub, role=roles, first=first,
                      station_span=self.station_span, span_first=self.span_first,
                      spacer_stations=self.spacer_stations,
                      support_stations=self.support_stations)

    def span_stations(self, i: int) -> np.ndarray:
        """The stations of span ``i`` (from 0), both supports included."""
        return np.arange(self.span_first[i], self.span_first[i + 1] + 1)
