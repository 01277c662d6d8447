"""The nodal matrix stored as the mesh's couplings only, and its PCG solve (compiled).

The matrix ``M = A/h + K`` of a mesh couples a node to its two longitudinal neighbours (the
body elements of its row, ``nrow`` apart in the flat index) and, through desmin, to nodes of
other rows. Storage: ``ab[i, 0] = M[i, i]``, ``ab[i, 1] = M[i, i + nrow]`` and
``lk[l] = M[a_l, b_l]`` for link ``l``, so memory is ``O(n)`` whatever the cross-section.

Series elements are orders of magnitude stiffer than a desmin link, so the rows are nearly
independent chains: conjugate gradients preconditioned by the exact solve of every row's
tridiagonal part (block Jacobi with one block per row, exact without desmin) converges in a
few iterations (N-7).
"""

from __future__ import annotations

from numba import njit

from fiber.numerics.linalg.vectors import copy_into

_JIT = dict(cache=True, nogil=True)

# pcg's outcome besides an iteration count >= 0
NOT_SPD, NOT_CONVERGED = -1, -2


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


@njit(**_JIT)
def pcg(ab, lk, la, lb, nrow, b, work, rtol, max_iter):
    """Solve M x = b in place in ``b`` by preconditioned conjugate gradients.

    ``work`` is (6, n) scratch. Stops when ``||r||_2 <= rtol ||b||_2``. Returns the
    iterations used, ``NOT_SPD`` (a pivot or curvature <= 0: M is not positive definite,
    as the banded Cholesky would find) or ``NOT_CONVERGED``; ``work[5, 0]`` then holds the
    failing node, if any.
    """
    n = b.shape[0]
    d, sub, r, z, p, q = work[0], work[1], work[2], work[3], work[4], work[5]
    bad = factor_rows(ab, nrow, d, sub)
    if bad >= 0:
        q[0] = bad
        return NOT_SPD
    bnorm = 0.0
    for i in range(n):
        r[i] = b[i]
        bnorm += b[i] * b[i]
        b[i] = 0.0
    if bnorm == 0.0:
        return 0
    target = rtol * rtol * bnorm
    copy_into(r, z)
    solve_rows(d, sub, nrow, z)
    rz = 0.0
    for i in range(n):
        p[i] = z[i]
        rz += r[i] * z[i]
    for it in range(1, max_iter + 1):
        matvec(ab, lk, la, lb, nrow, p, q)
        pq = 0.0
        for i in range(n):
            pq += p[i] * q[i]
        if not pq > 0.0:
            q[0] = -1
            return NOT_SPD
        alpha = rz / pq
        rr = 0.0
        for i in range(n):
            b[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            rr += r[i] * r[i]
        if rr <= target:
            return it
        for i in range(n):
            z[i] = r[i]
        solve_rows(d, sub, nrow, z)
        rz_new = 0.0
        for i in range(n):
            rz_new += r[i] * z[i]
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
    q[0] = -1
    return NOT_CONVERGED
