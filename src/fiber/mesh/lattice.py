"""The cross-section of a fiber: which rows exist, where they sit, and which pairs desmin may join.

A row is one myofibril or one ECM strip running from grip to grip; its nodes are the Z-disks.
The lattice says nothing about lengths along the fiber: :mod:`fiber.mesh.build` turns it
into a mesh. Each geometry (:mod:`.planar`, :mod:`.hexagonal`) is one builder of a
:class:`Lattice`.

Candidate desmin pairs are kept in the order of the paper's placement vector
(:func:`v_order`): distance from the ECM rising from both ends towards the middle, so the
``central`` draw (centred on the vector's middle) prefers the links farthest from the ECM
and the ``ecm`` draw (the vector rotated by half) the links at the ECM (M-11,
M-19). For the planar sheet this is exactly the interfaces in their natural order.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Lattice(NamedTuple):
    kind: str                  # "planar" | "hexagonal"
    nrow: int
    myofibril_rows: np.ndarray  # (R,) row of myofibril 1..R (in myofibril order)
    ecm_rows: np.ndarray        # (E,) rows of the ECM strips
    pairs: np.ndarray           # (P, 2) rows of each candidate desmin pair, first < second
    pair_distance: np.ndarray   # (P,) distance of the pair from the ECM [rows]; 0.5 = at the ECM
    neighbours: np.ndarray      # (Q, 2) rows of laterally adjacent myofibril pairs (for stagger)
    ecm_area_um2: np.ndarray    # (E,) cross-sectional area of each ECM strip [um^2]
    y_um: np.ndarray            # (nrow,) cross-section position of each row [um]
    z_um: np.ndarray            # (nrow,)
    row_distance: np.ndarray    # (nrow,) lattice steps to the ECM: 0 for ECM, 1 next to it, ...

    @property
    def n_myofibrils(self) -> int:
        return int(self.myofibril_rows.size)

    @property
    def n_pairs(self) -> int:
        return int(self.pairs.shape[0])

    @property
    def central_myofibril(self) -> int:
        """1-based index of the myofibril farthest from the ECM (the first, if several)."""
        d = self.row_distance[self.myofibril_rows]
        return int(np.argmax(d)) + 1

    @property
    def ecm_pair_fraction(self) -> float:
        """Fraction of the candidate pairs that join a myofibril to the ECM."""
        return float(np.mean(self.pair_distance == self.pair_distance.min()))


def row_distances(nrow: int, edges: np.ndarray, ecm_rows: np.ndarray) -> np.ndarray:
    """Breadth-first lattice distance of every row from the nearest ECM row (ECM = 0)."""
    adjacency: list[list[int]] = [[] for _ in range(nrow)]
    for a, b in edges:
        adjacency[int(a)].append(int(b))
        adjacency[int(b)].append(int(a))
    dist = np.full(nrow, -1, np.int64)
    dist[ecm_rows] = 0
    frontier = list(map(int, ecm_rows))
    while frontier:
        nxt = []
        for r in frontier:
            for s in adjacency[r]:
                if dist[s] < 0:
                    dist[s] = dist[r] + 1
                    nxt.append(s)
        frontier = nxt
    if (dist < 0).any():
        raise ValueError(f"rows {np.flatnonzero(dist < 0).tolist()} are not connected to the ECM")
    return dist


def v_order(distance: np.ndarray) -> np.ndarray:
    """Permutation putting items in a 'V' of distance: the nearest at both ends, the farthest in
    the middle. Ties keep their given order; ranks alternate between the left half (ascending)
    and the right half (descending), which leaves a list that is already a V unchanged."""
    ranked = np.argsort(distance, kind="stable")
    left, right = ranked[0::2], ranked[1::2]
    return np.concatenate([left, right[::-1]])
