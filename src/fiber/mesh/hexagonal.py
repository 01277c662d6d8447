"""A 3D bundle: myofibrils on a hexagonal lattice in the cross-section, ringed by the ECM.

Myofibril centres sit on a triangular lattice of pitch ``diameter + spacing`` (each has up to 6
neighbours at the desmin rest length of Eq 1), filled outward from the fiber axis: lattice
points sorted by distance from the axis, ties by angle, so 7, 19, 37, 61, 91 and 127
myofibrils are full hexagons. Every lattice site next to a myofibril that holds none is
sarcolemma: each perimeter myofibril has one ECM row of its own, joined to it by one
candidate desmin link per such site (2 on an edge of the hexagon, 3 at a corner), as the
planar sheet joins each outer myofibril to its ECM row by one link per missing neighbour.
The ECM rows are not coupled to each other, and each meets the grips through its own tendon,
as in the planar sheet (M-19).
"""

from __future__ import annotations

import math

import numpy as np

from fiber.mesh.lattice import Lattice, row_distances, v_order

# Axial directions of the 6 neighbours of a triangular-lattice point.
_DIRECTIONS = ((1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1))


def lattice_points(n: int) -> np.ndarray:
    """Axial coordinates (q, r) of the ``n`` lattice points nearest the axis, nearest first."""
    rings = 1
    while 1 + 3 * rings * (rings + 1) < n:
        rings += 1
    rings += 2  # the Euclidean fill reaches a little past the last full hexagonal ring
    q, r = np.meshgrid(np.arange(-rings, rings + 1), np.arange(-rings, rings + 1), indexing="ij")
    q, r = q.ravel(), r.ravel()
    y, z = q + 0.5 * r, r * math.sqrt(3) / 2
    dist = np.round(np.hypot(y, z), 9)
    angle = np.round(np.mod(np.arctan2(z, y), 2 * np.pi), 9)
    order = np.lexsort((angle, dist))[:n]
    return np.stack([q[order], r[order]], axis=1)


def hexagonal_lattice(n_myofibrils: int, pitch_um: float, endomysium_thickness_um: float) -> Lattice:
    """The hexagonal bundle of ``n_myofibrils``, centres ``pitch_um`` apart.

    The ECM ring's area is the perimeter of a circle of the bundle's area (hexagonal cells of
    sqrt(3)/2 pitch^2 each) times the endomysium thickness, shared among the ECM rows in
    proportion to the sarcolemma sites each faces (M-19).
    """
    R = n_myofibrils
    pts = lattice_points(R)
    index = {(int(q), int(r)): i for i, (q, r) in enumerate(pts)}
    myo_pairs, missing = [], np.zeros(R, np.int64)
    for i, (q, r) in enumerate(pts):
        for dq, dr in _DIRECTIONS:
            j = index.get((int(q + dq), int(r + dr)))
            if j is None:
                missing[i] += 1
            elif i < j:
                myo_pairs.append((i, j))
    perimeter = np.flatnonzero(missing)
    nrow = R + perimeter.size
    ecm_rows = np.arange(R, nrow)
    ecm_pairs = [(int(m), int(e)) for m, e in zip(perimeter, ecm_rows) for _ in range(missing[m])]
    neighbours = np.array(myo_pairs, np.int64).reshape(-1, 2)
    pairs = np.array(myo_pairs + ecm_pairs, np.int64).reshape(-1, 2)
    dist = row_distances(nrow, pairs, ecm_rows)
    pair_distance = dist[pairs].mean(axis=1)
    order = v_order(pair_distance)

    cell_area = math.sqrt(3) / 2 * pitch_um ** 2
    ring_perimeter = 2 * math.sqrt(math.pi * R * cell_area)
    share = missing[perimeter] / missing.sum()
    y = pitch_um * (pts[:, 0] + 0.5 * pts[:, 1])
    z = pitch_um * pts[:, 1] * math.sqrt(3) / 2
    radius = np.hypot(y[perimeter], z[perimeter])
    safe = np.where(radius > 0, radius, 1.0)
    ey = np.where(radius > 0, y[perimeter] * (1 + pitch_um / safe), pitch_um)
    ez = np.where(radius > 0, z[perimeter] * (1 + pitch_um / safe), 0.0)
    return Lattice(
        kind="hexagonal", nrow=nrow, myofibril_rows=np.arange(R), ecm_rows=ecm_rows,
        pairs=pairs[order], pair_distance=pair_distance[order], neighbours=neighbours,
        ecm_area_um2=ring_perimeter * endomysium_thickness_um * share,
        y_um=np.concatenate([y, ey]), z_um=np.concatenate([z, ez]), row_distance=dist)
