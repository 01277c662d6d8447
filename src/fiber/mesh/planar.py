"""The paper's planar sheet (Methods, Fig 1): R myofibril rows between two ECM rows.

Rows ``0`` and ``R+1`` are ECM, rows ``1..R`` myofibrils; each interface ``i`` (between rows
``i`` and ``i+1``, ``i = 0..R``) is one candidate desmin pair, so the pairs are the paper's
R+1 interfaces in their natural order (M-11).
"""

from __future__ import annotations

import numpy as np

from fiber.mesh.lattice import Lattice, row_distances


def planar_lattice(n_myofibrils: int, pitch_um: float, ecm_area_um2: float) -> Lattice:
    """The planar lattice of ``n_myofibrils`` rows ``pitch_um`` apart; each ECM row has the area
    endomysium thickness x mesh depth (M-8)."""
    R = n_myofibrils
    nrow = R + 2
    rows = np.arange(nrow)
    pairs = np.stack([rows[:-1], rows[1:]], axis=1)
    ecm_rows = np.array([0, R + 1])
    dist = row_distances(nrow, pairs, ecm_rows)
    return Lattice(
        kind="planar", nrow=nrow, myofibril_rows=rows[1:-1], ecm_rows=ecm_rows, pairs=pairs,
        pair_distance=dist[pairs].mean(axis=1), neighbours=pairs[1:-1],
        ecm_area_um2=np.full(2, ecm_area_um2), y_um=rows * pitch_um, z_um=np.zeros(nrow),
        row_distance=dist)
