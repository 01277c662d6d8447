"""The nodal matrix stored as the mesh's couplings only, and its row-block preconditioner.

The matrix ``M = A/h + K`` of a mesh couples a node to its two longitudinal neighbours (the
body elements of its row, ``nrow`` apart in the flat index) and, through desmin, to nodes of
other rows. Storage: ``ab[i, 0] = M[i, i]``, ``ab[i, 1] = M[i, i + nrow]`` and
``lk[l] = M[a_l, b_l]`` for link ``l``, so memory is ``O(n)`` whatever the cross-section.

Series elements are orders of magnitude stiffer than a desmin link, so the rows are nearly
independent chains: conjugate gradients preconditioned by the exact solve of every row's
tridiagonal part (block Jacobi with one block per row, exact without desmin) converges in a
few iterations (N-7). The CG loop is :func:`fiber.numerics.linalg.cg.cg`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

_JIT = dict(cache=True, nogil=True)


class RowBlocks(NamedTuple):
    """The row-block preconditioner: the LDL^T factor of every row's tridiagonal part
    (:func:`factor_rows`), recomputed for each matrix."""

    d: np.ndarray    # float (n,) pivots
    sub: np.ndarray  # float (n,) subdiagonal of the unit lower factor


def row_blocks(n: int) -> RowBlocks:
    """Storage of the row blocks for ``n`` unknowns."""
    return RowBlocks(d=np.zeros(n), sub=np.zeros(n))


@njit(**_JIT)
def add_longitudinal(ab, a, nrow, k):
    """Spring of stiffness k between node a and its longitudinal neighbour a + nrow."""
    ab[a, 0] += k
    ab[a + nrow, 0] += k
    ab[a, 1] -= k


@njit(**_JIT)
def add_link(ab, lk, i, a, b, k):
    """Spring of stiffness k of link i between nodes a and b (the link's entry is set)."""
    ab[a, 0] += k
    ab[b, 0] += k
    lk[i] = -k


@njit(**_JIT)
def matvec(ab, lk, la, lb, nrow, x, y):
    """y = M x."""
    n = x.shape[0]
    for i in range(n):
        y[i] = ab[i, 0] * x[i]
    for i in range(n - nrow):
        e = ab[i, 1]
        y[i] += e * x[i + nrow]
        y[i + nrow] += e * x[i]
    for k in range(la.shape[0]):
        a, b = la[k], lb[k]
        y[a] += lk[k] * x[b]
        y[b] += lk[k] * x[a]


@njit(**_JIT)
def factor_rows(ab, nrow, d, sub):
    """LDL^T of every row's tridiagonal part: pivots into ``d``, the unit lower factor's
    subdiagonal into ``sub``. Returns -1, or the failing node."""
    n = ab.shape[0]
    for i in range(n):
        if i < nrow:
            di = ab[i, 0]
        else:
            e = ab[i - nrow, 1]
            sub[i] = e / d[i - nrow]
            di = ab[i, 0] - sub[i] * e
        if not di > 0.0:
            return i
        d[i] = di
    return -1


@njit(**_JIT)
def solve_rows(d, sub, nrow, z):
    """z <- (L D L^T)^-1 z with the factor of :func:`factor_rows` (all rows at once)."""
    n = z.shape[0]
    for i in range(nrow, n):
        z[i] -= sub[i] * z[i - nrow]
    for i in range(n):
        z[i] /= d[i]
    for i in range(n - nrow - 1, -1, -1):
        z[i] -= sub[i + nrow] * z[i + nrow]
