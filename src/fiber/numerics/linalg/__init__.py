"""Linear solvers of the nodal system ``(A/h + K) dx = r``, one module per storage and method.

- :mod:`.banded`: the band of half-width ``nrow`` and an in-place Cholesky; cost
  ``n nrow^2 / 2`` per factor, so it wins while the cross-section has few rows.
- :mod:`.sparse`: only the couplings the mesh has (each node's diagonal, its longitudinal
  neighbour and the desmin links), and the row-block preconditioner (one tridiagonal solve per
  row, linear solver ``pcg``); cost ``O(n)`` per CG iteration, for fibers of many rows.
- :mod:`.multigrid`: a V-cycle that coarsens across the rows (aggregates of neighbouring
  rows, row solves as smoother), the preconditioner of linear solver ``mg``; 6-16 iterations
  whatever the cross-section, where the row blocks need up to ~ the rows across (780 on a
  100-row sheet). As fast as ``pcg`` from 85 rows on and much faster beyond, so ``auto``
  takes it above the band's range; ``pcg`` stays available.
- :mod:`.cg`: the one conjugate gradient loop of both, its preconditioner chosen by the type
  of the bundle it is given, when numba compiles it.

:mod:`.vectors` holds the copy the compiled loops share. :func:`choose` picks a solver by size
(N-7).
"""

from __future__ import annotations

from typing import Literal

LinearSolver = Literal["auto", "banded", "pcg", "mg"]
LINEAR_SOLVERS = ("auto", "banded", "pcg", "mg")

# Rows of the cross-section up to which the band wins (benchmarks/linear_solvers.py, N-7).
BANDED_MAX_ROWS = 24


def choose(name: str, nrow: int) -> str:
    """The solver ``name`` names, ``auto`` resolved by the number of rows."""
    if name not in LINEAR_SOLVERS:
        from fiber.errors import ParameterError
        raise ParameterError(
            f"linear_solver: unknown name {name!r}; allowed: {', '.join(LINEAR_SOLVERS)}")
    if name == "auto":
        return "banded" if nrow <= BANDED_MAX_ROWS else "mg"
    return name
