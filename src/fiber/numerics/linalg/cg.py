"""The conjugate gradient solve of the nodal system in sparse storage, for every preconditioner.

One CG loop serves both preconditioners of :mod:`fiber.numerics.linalg`; which one it runs is
read from the type of the ``preconditioner`` bundle when numba compiles :func:`cg`, so each
specialization holds only its own preconditioner's code (as
:func:`fiber.numerics.solvers.implicit._newton` holds the banded or the sparse solve):

- :class:`~fiber.numerics.linalg.sparse.RowBlocks`: the exact tridiagonal solve of every row
  (block Jacobi, one block per row);
- :class:`~fiber.numerics.linalg.multigrid.Hierarchy`: the V-cycle across the rows.

Each preconditioner also brings the product ``M p`` of the CG loop: the row blocks take the
mesh's links in the order of ``lk``; the hierarchy its copy of them sorted by node, which its
two-sweep product reads in memory order (:func:`fiber.numerics.linalg.multigrid.matvec`).
"""

from __future__ import annotations

from numba import njit, types
from numba.extending import overload

from fiber.numerics.linalg import multigrid, sparse
from fiber.numerics.linalg.multigrid import Hierarchy
from fiber.numerics.linalg.sparse import RowBlocks
from fiber.numerics.linalg.vectors import copy_into

_JIT = dict(cache=True, nogil=True)

# cg's outcome besides an iteration count >= 0
NOT_SPD, NOT_CONVERGED = -1, -2


def _is(typ, cls) -> bool:
    """Whether the numba type ``typ`` is that of the NamedTuple class ``cls``."""
    return isinstance(typ, types.BaseNamedTuple) and typ.instance_class is cls


def prepare(preconditioner, ab, lk, nrow):
    """Set the preconditioner up for the matrix ``(ab, lk)`` of ``nrow`` rows; returns -1, or a
    node where a factor failed (the matrix is not positive definite). Compiled only."""
    raise NotImplementedError("compiled only: called from cg")


def precondition(preconditioner, nrow, r, z):
    """z = B r, B the preconditioner set up by :func:`prepare`. Compiled only."""
    raise NotImplementedError("compiled only: called from cg")


def product(preconditioner, ab, lk, la, lb, nrow, x, y):
    """y = M x, in the preconditioner's order of the links. Compiled only."""
    raise NotImplementedError("compiled only: called from cg")


@overload(prepare, jit_options=_JIT)
def _prepare(preconditioner, ab, lk, nrow):
    if _is(preconditioner, RowBlocks):
        def rows(preconditioner, ab, lk, nrow):
            return sparse.factor_rows(ab, nrow, preconditioner.d, preconditioner.sub)
        return rows
    if _is(preconditioner, Hierarchy):
        def levels(preconditioner, ab, lk, nrow):
            return multigrid.setup(ab, lk, preconditioner)
        return levels
    return None


@overload(precondition, jit_options=_JIT)
def _precondition(preconditioner, nrow, r, z):
    if _is(preconditioner, RowBlocks):
        def rows(preconditioner, nrow, r, z):
            copy_into(r, z)
            sparse.solve_rows(preconditioner.d, preconditioner.sub, nrow, z)
        return rows
    if _is(preconditioner, Hierarchy):
        def levels(preconditioner, nrow, r, z):
            multigrid.vcycle(preconditioner, r, z)
        return levels
    return None


@overload(product, jit_options=_JIT)
def _product(preconditioner, ab, lk, la, lb, nrow, x, y):
    if _is(preconditioner, RowBlocks):
        def rows(preconditioner, ab, lk, la, lb, nrow, x, y):
            sparse.matvec(ab, lk, la, lb, nrow, x, y)
        return rows
    if _is(preconditioner, Hierarchy):
        def levels(preconditioner, ab, lk, la, lb, nrow, x, y):
            m = lk.shape[0]
            multigrid.matvec(ab, preconditioner.lk[:m], preconditioner.la[:m],
                             preconditioner.lb[:m], nrow, x, y)
        return levels
    return None


@njit(**_JIT)
def cg(ab, lk, la, lb, nrow, b, work, rtol, max_iter, preconditioner):
    """Solve ``M x = b`` in place in ``b`` by preconditioned conjugate gradients.

    ``M`` is stored as in :mod:`fiber.numerics.linalg.sparse` (``ab``, and ``lk`` on the links
    ``la``, ``lb`` of the mesh) with ``nrow`` rows; ``work`` is (4, n) scratch. Stops when
    ``||r||_2 <= rtol ||b||_2``. Returns ``(outcome, node)``: the iterations used, ``NOT_SPD``
    (a pivot or curvature <= 0: M is not positive definite, as the banded Cholesky would find)
    or ``NOT_CONVERGED``; ``node`` is the node where a factor failed, else -1.
    """
    n = b.shape[0]
    r, z, p, q = work[0], work[1], work[2], work[3]
    bad = prepare(preconditioner, ab, lk, nrow)
    if bad >= 0:
        return NOT_SPD, bad
    bnorm = 0.0
    for i in range(n):
        r[i] = b[i]
        bnorm += b[i] * b[i]
        b[i] = 0.0
    if bnorm == 0.0:
        return 0, -1
    target = rtol * rtol * bnorm
    precondition(preconditioner, nrow, r, z)
    rz = 0.0
    for i in range(n):
        p[i] = z[i]
        rz += r[i] * z[i]
    for it in range(1, max_iter + 1):
        product(preconditioner, ab, lk, la, lb, nrow, p, q)
        pq = 0.0
        for i in range(n):
            pq += p[i] * q[i]
        if not pq > 0.0:
            return NOT_SPD, -1
        alpha = rz / pq
        rr = 0.0
        for i in range(n):
            b[i] += alpha * p[i]
            r[i] -= alpha * q[i]
            rr += r[i] * r[i]
        if rr <= target:
            return it, -1
        precondition(preconditioner, nrow, r, z)
        rz_new = 0.0
        for i in range(n):
            rz_new += r[i] * z[i]
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
    return NOT_CONVERGED, -1
