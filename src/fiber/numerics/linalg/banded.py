"""Symmetric positive-definite banded systems: in-place Cholesky and solve (compiled).

Storage is the transpose of LAPACK's lower band form, ``ab[i, d] = M[i + d, i]`` for
``d = 0..bw``, so the inner loops run over contiguous memory. The factor keeps L's band below
the diagonal there and, in place of the diagonal, its reciprocal ``ab[j, 0] = 1 / L[j, j]``: one
division per column instead of one per band entry, and none in the solve, whose substitutions
then chain multiplications only (N-7). The nodal
matrices of the mesh (viscosity / h plus stiffness) are SPD with bandwidth = rows per column,
so factorisation costs n * bw^2 / 2 and needs no pivoting.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def add_spring(ab, a, b, k):
    """Add the stencil of a spring of stiffness k between unknowns a and b (a != b)."""
    if a > b:
        a, b = b, a
    ab[a, 0] += k
    ab[b, 0] += k
    ab[a, b - a] -= k


# The paper's sheet (10 myofibrils and 2 ECM rows) has bandwidth 12. Its factor runs through a
# copy of the column loop compiled with the bandwidth as a constant, which lets the compiler
# unroll the band's short loops: ~190 -> ~110 us per factor at 10 x 200, the same arithmetic in
# the same order (bit-identical; benchmarks/banded.py). Other widths take the general loop.
PAPER_BANDWIDTH = 12


@njit(cache=True, nogil=True)
def cholesky(ab):
    """Factor in place (lower band of L). Returns -1 on success, else the failing column."""
    n, bw = ab.shape[0], ab.shape[1] - 1
    full = max(0, n - bw)  # columns with a whole band below them
    if bw == PAPER_BANDWIDTH:
        bad = _full_columns(ab, full, PAPER_BANDWIDTH)
    else:
        bad = _full_columns(ab, full, bw)
    if bad >= 0:
        return bad
    return _last_columns(ab, full)


@njit(cache=True, nogil=True)
def _full_columns(ab, stop, bw):
    """Factor columns 0..stop-1, each of which has all ``bw`` band entries below it."""
    for j in range(stop):
        d = ab[j, 0]
        if not d > 0.0:
            return j
        inv = 1.0 / np.sqrt(d)
        ab[j, 0] = inv
        for i in range(1, bw + 1):
            ab[j, i] *= inv
        for k in range(1, bw + 1):
            lk = ab[j, k]
            for i in range(k, bw + 1):
                ab[j + k, i - k] -= ab[j, i] * lk
    return -1


@njit(cache=True, nogil=True)
def _last_columns(ab, start):
    """Factor columns start..n-1, where the band is cut by the matrix end.

    The same column step as :func:`_full_columns` with the band's length ``n - 1 - j`` instead
    of ``bw``: kept apart so that the full columns' trip counts are the constant the compiler
    unrolls (a shared ``min(bw, n - 1 - j)`` would hide it)."""
    n = ab.shape[0]
    for j in range(start, n):
        d = ab[j, 0]
        if not d > 0.0:
            return j
        inv = 1.0 / np.sqrt(d)
        ab[j, 0] = inv
        m = n - 1 - j
        for i in range(1, m + 1):
            ab[j, i] *= inv
        for k in range(1, m + 1):
            lk = ab[j, k]
            for i in range(k, m + 1):
                ab[j + k, i - k] -= ab[j, i] * lk
    return -1


@njit(cache=True, nogil=True)
def solve(ab, b):
    """Solve L L^T x = b in place in ``b`` with the factor from :func:`cholesky`.

    Split like the factor: the columns with a whole band run through loops compiled with the
    paper's bandwidth as a constant, the columns cut by the matrix end apart (the same
    operations in the same order: bit-identical to one general loop; 45 instead of 62 us at
    10 x 200, benchmarks/banded.py)."""
    n, bw = ab.shape[0], ab.shape[1] - 1
    full = max(0, n - bw)
    if bw == PAPER_BANDWIDTH:
        _forward(ab, b, full, PAPER_BANDWIDTH)
    else:
        _forward(ab, b, full, bw)
    _last_forward(ab, b, full)
    _last_backward(ab, b, full)
    if bw == PAPER_BANDWIDTH:
        _backward(ab, b, full, PAPER_BANDWIDTH)
    else:
        _backward(ab, b, full, bw)


@njit(cache=True, nogil=True)
def _forward(ab, b, stop, bw):
    """Forward substitution through columns 0..stop-1 (each with ``bw`` entries below)."""
    for j in range(stop):
        b[j] *= ab[j, 0]
        bj = b[j]
        for i in range(1, bw + 1):
            b[j + i] -= ab[j, i] * bj


@njit(cache=True, nogil=True)
def _last_forward(ab, b, start):
    """:func:`_forward` through columns start..n-1, whose band the matrix end cuts."""
    n = ab.shape[0]
    for j in range(start, n):
        b[j] *= ab[j, 0]
        bj = b[j]
        for i in range(1, n - j):
            b[j + i] -= ab[j, i] * bj


@njit(cache=True, nogil=True)
def _last_backward(ab, b, start):
    """:func:`_backward` through columns n-1..start, whose band the matrix end cuts."""
    n = ab.shape[0]
    for j in range(n - 1, start - 1, -1):
        s = b[j]
        for i in range(1, n - j):
            s -= ab[j, i] * b[j + i]
        b[j] = s * ab[j, 0]


@njit(cache=True, nogil=True)
def _backward(ab, b, stop, bw):
    """Back substitution through columns stop-1..0 (each with ``bw`` entries below)."""
    for j in range(stop - 1, -1, -1):
        s = b[j]
        for i in range(1, bw + 1):
            s -= ab[j, i] * b[j + i]
        b[j] = s * ab[j, 0]
