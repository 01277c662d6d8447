"""A multigrid V-cycle across the rows (compiled): the CG preconditioner for large cross-sections.

Why: the row-block preconditioner of :mod:`.sparse` solves every row exactly but moves
information between rows only one desmin link per CG iteration. Once the passive stiffness
along the rows is comparable to the lateral desmin stiffness (end of a passive stretch) the
system is a nearly isotropic Laplacian over the cross-section times the length, and CG needs
about as many iterations as the cross-section has rows across (167 per Newton iteration on
the 100-row planar sheet, 79 on a 61-myofibril bundle).

How: line relaxation along the rows (the exact tridiagonal row solve, damped block Jacobi)
is a robust smoother for any ratio of longitudinal to lateral stiffness provided the grid is
coarsened *across* the lines (semi-coarsening in the lateral direction). So every coarse level
aggregates neighbouring rows of the level below (a root row and its not yet aggregated
neighbours: 3 rows on a chain, about 7 in a hexagonal lattice) while keeping all Z-disk
columns; its operator is the Galerkin product ``P^T M P`` with piecewise-constant ``P``,
which has the same storage as the fine matrix (per coarse row a diagonal and a longitudinal
coupling, plus coarse links between coarse rows of the same column; links inside an
aggregate fold into the diagonal). Coarsening stops at a few rows, solved by the banded
Cholesky of :mod:`.banded`. The V-cycle (one damped-Jacobi sweep before and after) is
symmetric positive definite, so it preconditions CG (:func:`fiber.numerics.linalg.cg.cg`
with a :class:`Hierarchy` as its preconditioner).

Cost: the hierarchy's structure (aggregates, coarse link lists and the map of every link to
its coarse link) is built once per mesh in numpy (:func:`build`); per Newton iteration the
Galerkin products and the row factors of all levels are recomputed in ``O(n)``
(:func:`setup`, about two matrix-vector products); a V-cycle costs about
``(1 + 1/c + ...) x`` (c the coarsening ratio) two matrix-vector products and two row solves,
i.e. two to three CG iterations with the row blocks of :mod:`.sparse`. Memory is ``O(n)``: about
``12 n (1 + 1/c + ...)`` floats plus the coarse link lists.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from fiber.numerics.linalg.banded import cholesky, solve
from fiber.numerics.linalg.vectors import copy_into

_JIT = dict(cache=True, nogil=True)

# Rows at which coarsening stops: the coarsest level is factored as a band of this width.
COARSEST_ROWS = 12
# A coarsest level wider than this (links too few to coarsen by) is solved by rows only.
BANDED_COARSEST_MAX = 48


class Hierarchy(NamedTuple):
    """Structure and storage of the levels, concatenated (level ``lev``: nodes
    ``noff[lev]:noff[lev+1]``, links ``loff[lev]:loff[lev+1]``, rows ``roff[lev]:roff[lev+1]``).

    Level 0 is the fine matrix (copied in by :func:`setup`, its links sorted by node so that
    a product sweeps memory in order). Link node indices are local to their level. ``rmap`` gives each row of level ``lev < L-1`` its row of level ``lev+1``;
    ``lmap`` each link of level ``lev < L-1`` its link of level ``lev+1``, or -1 if both ends
    fall in one aggregate. ``par`` = (omega, sweeps)."""

    nrows: np.ndarray   # int64 (L,)
    noff: np.ndarray    # int64 (L+1,)
    loff: np.ndarray    # int64 (L+1,)
    roff: np.ndarray    # int64 (L+1,)
    la: np.ndarray      # int64 (links of all levels,)
    lb: np.ndarray
    rmap: np.ndarray    # int64 (rows of levels 0..L-2,)
    lmap: np.ndarray    # int64 (links of levels 0..L-2,)
    perm: np.ndarray    # int64: level 0's links in node order (mesh link perm[k] is link k)
    ab: np.ndarray      # float (nodes, 2)
    lk: np.ndarray      # float (links,)
    d: np.ndarray       # float (nodes,) omega / row pivot
    sub: np.ndarray     # float (nodes,) row factor subdiagonal
    cb: np.ndarray      # float (coarsest nodes, coarsest rows + 1) banded factor
    x: np.ndarray       # float (nodes,) cycle vectors
    rhs: np.ndarray
    tmp: np.ndarray
    par: np.ndarray     # float (2,)


def _aggregate(nrow: int, ra: np.ndarray, rb: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Coarse row of every row: roots with all neighbours free take them, the rest join the
    neighbouring aggregate they are most strongly linked to (isolated rows stay alone)."""
    # symmetric row graph with summed weights
    key = np.concatenate([ra * nrow + rb, rb * nrow + ra])
    u, inv = np.unique(key, return_inverse=True)
    wt = np.bincount(inv, weights=np.concatenate([w, w]))
    src, dst = u // nrow, u % nrow
    start = np.searchsorted(src, np.arange(nrow + 1))
    agg = np.full(nrow, -1, np.int64)
    n_agg = 0
    for r in range(nrow):
        nb = dst[start[r]:start[r + 1]]
        if agg[r] < 0 and np.all(agg[nb] < 0):
            agg[r] = n_agg
            agg[nb] = n_agg
            n_agg += 1
    for r in range(nrow):
        if agg[r] >= 0:
            continue
        nb = dst[start[r]:start[r + 1]]
        ws = wt[start[r]:start[r + 1]]
        ok = agg[nb] >= 0
        if ok.any():
            agg[r] = agg[nb[ok][np.argmax(ws[ok])]]
        else:
            agg[r] = n_agg
            n_agg += 1
    return agg


def build(nrow: int, ncol: int, la: np.ndarray, lb: np.ndarray, weight: np.ndarray | None = None,
          coarsest_rows: int = COARSEST_ROWS, omega: float = 0.7, sweeps: int = 1) -> Hierarchy:
    """The levels' structure for a mesh of ``nrow`` rows, ``ncol`` columns and links
    ``la < lb`` (same column, different rows), ``weight`` their stiffness for the aggregation
    (default 1 each). Storage of the values is allocated, not filled (:func:`setup`)."""
    la = np.asarray(la, np.int64)
    lb = np.asarray(lb, np.int64)
    w = np.ones(la.size) if weight is None else np.asarray(weight, float)
    perm = np.lexsort((lb, la)).astype(np.int64)
    la, lb, w = la[perm], lb[perm], w[perm]
    nrows, las, lbs, rmaps, lmaps = [nrow], [la], [lb], [], []
    while nrows[-1] > coarsest_rows and las[-1].size:
        nr = nrows[-1]
        a, b = las[-1], lbs[-1]
        col, ra, rb = a // nr, a % nr, b % nr
        agg = _aggregate(nr, ra, rb, w)
        nc = int(agg.max()) + 1
        if nc >= nr:
            break
        ga, gb = agg[ra], agg[rb]
        lo, hi = np.minimum(ga, gb), np.maximum(ga, gb)
        inside = lo == hi
        key = (col * nc + lo) * nc + hi
        u, inv = np.unique(key[~inside], return_inverse=True)
        lmap = np.full(a.size, -1, np.int64)
        lmap[~inside] = inv
        c_col, c_lo, c_hi = u // (nc * nc), (u // nc) % nc, u % nc
        w = np.bincount(inv, weights=w[~inside], minlength=u.size)
        rmaps.append(agg)
        lmaps.append(lmap)
        nrows.append(nc)
        las.append((c_col * nc + c_lo).astype(np.int64))
        lbs.append((c_col * nc + c_hi).astype(np.int64))
    nrows_a = np.array(nrows, np.int64)
    noff = np.concatenate([[0], np.cumsum(nrows_a * ncol)]).astype(np.int64)
    loff = np.concatenate([[0], np.cumsum([v.size for v in las])]).astype(np.int64)
    roff = np.concatenate([[0], np.cumsum(nrows_a)]).astype(np.int64)
    n_tot, l_tot = int(noff[-1]), int(loff[-1])
    banded = nrows_a[-1] <= max(coarsest_rows, BANDED_COARSEST_MAX)
    last = int(nrows_a[-1]) * ncol if banded else 0
    def cat(vs):
        return np.concatenate(vs).astype(np.int64) if vs else np.zeros(0, np.int64)

    return Hierarchy(
        nrows=nrows_a, noff=noff, loff=loff, roff=roff, la=cat(las), lb=cat(lbs),
        rmap=cat(rmaps), lmap=cat(lmaps), perm=perm, ab=np.zeros((n_tot, 2)), lk=np.zeros(l_tot),
        d=np.zeros(n_tot), sub=np.zeros(n_tot), cb=np.zeros((last, int(nrows_a[-1]) + 1)),
        x=np.zeros(n_tot), rhs=np.zeros(n_tot), tmp=np.zeros(n_tot),
        par=np.array([omega, float(sweeps)]))


@njit(**_JIT)
def _factor(ab, nrow, omega, dinv, sub):
    """Row LDL^T as :func:`fiber.numerics.linalg.sparse.factor_rows`, but ``dinv = omega / pivot``:
    :func:`_solve` then applies ``omega T^-1`` in two passes. Returns -1 or the failing node."""
    n = ab.shape[0]
    for i in range(n):
        if i < nrow:
            di = ab[i, 0]
        else:
            e = ab[i - nrow, 1]
            sub[i] = e * (dinv[i - nrow] / omega)
            di = ab[i, 0] - sub[i] * e
        if not di > 0.0:
            return i
        dinv[i] = omega / di
    return -1


@njit(**_JIT)
def _solve(dinv, sub, nrow, t, x):
    """x += omega T^-1 t (t is overwritten)."""
    n = t.shape[0]
    for i in range(nrow, n):
        t[i] -= sub[i] * t[i - nrow]
    for i in range(n - 1, n - nrow - 1, -1):
        t[i] *= dinv[i]
        x[i] += t[i]
    for i in range(n - nrow - 1, -1, -1):
        t[i] = t[i] * dinv[i] - sub[i + nrow] * t[i + nrow]
        x[i] += t[i]


@njit(**_JIT)
def _apply(dinv, sub, nrow, b, x):
    """x = omega T^-1 b."""
    n = b.shape[0]
    for i in range(min(nrow, n)):
        x[i] = b[i]
    for i in range(nrow, n):
        x[i] = b[i] - sub[i] * x[i - nrow]
    for i in range(n - 1, max(n - nrow, 0) - 1, -1):
        x[i] *= dinv[i]
    for i in range(n - nrow - 1, -1, -1):
        x[i] = x[i] * dinv[i] - sub[i + nrow] * x[i + nrow]


@njit(**_JIT)
def _links(lk, la, lb, x, y, sign):
    for k in range(la.shape[0]):
        a, b = la[k], lb[k]
        v = sign * lk[k]
        y[a] += v * x[b]
        y[b] += v * x[a]


@njit(**_JIT)
def _residual(ab, lk, la, lb, nrow, b, x, t):
    """t = b - M x."""
    n = x.shape[0]
    if n <= nrow:
        for i in range(n):
            t[i] = b[i] - ab[i, 0] * x[i]
    else:
        for i in range(nrow):
            t[i] = b[i] - ab[i, 0] * x[i] - ab[i, 1] * x[i + nrow]
        for i in range(nrow, n - nrow):
            t[i] = (b[i] - ab[i, 0] * x[i] - ab[i, 1] * x[i + nrow]
                    - ab[i - nrow, 1] * x[i - nrow])
        for i in range(n - nrow, n):
            t[i] = b[i] - ab[i, 0] * x[i] - ab[i - nrow, 1] * x[i - nrow]
    _links(lk, la, lb, x, t, -1.0)


@njit(**_JIT)
def matvec(ab, lk, la, lb, nrow, x, y):
    """y = M x in two sweeps (as :func:`fiber.numerics.linalg.sparse.matvec`)."""
    n = x.shape[0]
    if n <= nrow:
        for i in range(n):
            y[i] = ab[i, 0] * x[i]
    else:
        for i in range(nrow):
            y[i] = ab[i, 0] * x[i] + ab[i, 1] * x[i + nrow]
        for i in range(nrow, n - nrow):
            y[i] = ab[i, 0] * x[i] + ab[i, 1] * x[i + nrow] + ab[i - nrow, 1] * x[i - nrow]
        for i in range(n - nrow, n):
            y[i] = ab[i, 0] * x[i] + ab[i - nrow, 1] * x[i - nrow]
    _links(lk, la, lb, x, y, 1.0)


@njit(**_JIT)
def setup(ab, lk, H):
    """Galerkin operators and row factors of all levels for the fine matrix ``(ab, lk)``.
    Returns -1, or a node of level 0 where a factor failed (the matrix is not SPD)."""
    nl = H.nrows.shape[0]
    n0 = ab.shape[0]
    ncol = n0 // H.nrows[0]
    omega = H.par[0]
    for i in range(n0):
        copy_into(ab[i], H.ab[i])
    for k in range(lk.shape[0]):
        H.lk[k] = lk[H.perm[k]]
    for lev in range(nl - 1):
        nr, nc = H.nrows[lev], H.nrows[lev + 1]
        f0, c0 = H.noff[lev], H.noff[lev + 1]
        cab = H.ab[c0:H.noff[lev + 2]]
        cab[:] = 0.0
        clk = H.lk[H.loff[lev + 1]:H.loff[lev + 2]]
        clk[:] = 0.0
        rmap = H.rmap[H.roff[lev]:H.roff[lev + 1]]
        for j in range(ncol):
            for r in range(nr):
                i = f0 + j * nr + r
                c = j * nc + rmap[r]
                cab[c, 0] += H.ab[i, 0]
                cab[c, 1] += H.ab[i, 1]
        for k in range(H.loff[lev], H.loff[lev + 1]):
            t = H.lmap[k]
            if t >= 0:
                clk[t] += H.lk[k]
            else:
                a = H.la[k]
                col, r = a // nr, a % nr
                cab[col * nc + rmap[r], 0] += 2.0 * H.lk[k]
    for lev in range(nl - 1):
        s, e = H.noff[lev], H.noff[lev + 1]
        bad = _factor(H.ab[s:e], H.nrows[lev], omega, H.d[s:e], H.sub[s:e])
        if bad >= 0:
            return bad if lev == 0 else 0
    nr = H.nrows[nl - 1]
    s, e = H.noff[nl - 1], H.noff[nl]
    m = H.cb.shape[0]
    if m == 0:  # coarsest level too wide for a band: rows only (exact without links)
        bad = _factor(H.ab[s:e], nr, 1.0, H.d[s:e], H.sub[s:e])
        if bad >= 0:
            return bad if nl == 1 else 0
        return -1
    # coarsest level: band of width nrows[-1]
    H.cb[:] = 0.0
    for i in range(m):
        H.cb[i, 0] = H.ab[s + i, 0]
        if i + nr < m:
            H.cb[i, nr] = H.ab[s + i, 1]
    for k in range(H.loff[nl - 1], H.loff[nl]):
        a, b = H.la[k], H.lb[k]
        H.cb[a, b - a] += H.lk[k]
    bad = cholesky(H.cb)
    if bad >= 0:
        return bad if nl == 1 else 0
    return -1


@njit(**_JIT)
def _vectors(H, lev, r, z):
    """(solution, right-hand side) of level lev: the caller's z and r on the fine level."""
    if lev == 0:
        return z, r
    return H.x[H.noff[lev]:H.noff[lev + 1]], H.rhs[H.noff[lev]:H.noff[lev + 1]]


@njit(**_JIT)
def vcycle(H, r, z):
    """z = B r, B the V-cycle (damped row-Jacobi smoothing) with :func:`setup`'s levels."""
    nl = H.nrows.shape[0]
    sweeps = int(H.par[1])
    ncol = r.shape[0] // H.nrows[0]
    for lev in range(nl - 1):
        s, e, ls, le = H.noff[lev], H.noff[lev + 1], H.loff[lev], H.loff[lev + 1]
        nr, nc = H.nrows[lev], H.nrows[lev + 1]
        ab, lk, la, lb = H.ab[s:e], H.lk[ls:le], H.la[ls:le], H.lb[ls:le]
        d, sub = H.d[s:e], H.sub[s:e]
        x, b = _vectors(H, lev, r, z)
        t = H.tmp[s:e]
        _apply(d, sub, nr, b, x)
        for _ in range(sweeps):
            _residual(ab, lk, la, lb, nr, b, x, t)
            if _ < sweeps - 1:
                _solve(d, sub, nr, t, x)
        cb = H.rhs[H.noff[lev + 1]:H.noff[lev + 2]]
        cb[:] = 0.0
        rmap = H.rmap[H.roff[lev]:H.roff[lev + 1]]
        for j in range(ncol):
            for rr in range(nr):
                cb[j * nc + rmap[rr]] += t[j * nr + rr]
    s, e = H.noff[nl - 1], H.noff[nl]
    xc, bc = _vectors(H, nl - 1, r, z)
    if H.cb.shape[0]:
        copy_into(bc, xc)
        solve(H.cb, xc)
    else:
        _apply(H.d[s:e], H.sub[s:e], H.nrows[nl - 1], bc, xc)
    for lev in range(nl - 2, -1, -1):
        s, e, ls, le = H.noff[lev], H.noff[lev + 1], H.loff[lev], H.loff[lev + 1]
        nr, nc = H.nrows[lev], H.nrows[lev + 1]
        ab, lk, la, lb = H.ab[s:e], H.lk[ls:le], H.la[ls:le], H.lb[ls:le]
        x, b = _vectors(H, lev, r, z)
        t = H.tmp[s:e]
        xc = H.x[H.noff[lev + 1]:H.noff[lev + 2]]
        rmap = H.rmap[H.roff[lev]:H.roff[lev + 1]]
        for j in range(ncol):
            for rr in range(nr):
                x[j * nr + rr] += xc[j * nc + rmap[rr]]
        for _ in range(sweeps):
            _residual(ab, lk, la, lb, nr, b, x, t)
            _solve(H.d[s:e], H.sub[s:e], nr, t, x)
