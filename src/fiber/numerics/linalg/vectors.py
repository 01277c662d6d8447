"""Vector primitives for the compiled loops."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def copy_into(src, dst):
    """``dst[:] = src`` as a loop. Numba compiles an assignment of an array to a slice with a
    shape-mismatch error whose message it formats, ~2.5 s of every cold compile of the step
    loops (`python benchmarks/compile.py`); the compiled loops copy with this instead."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]
