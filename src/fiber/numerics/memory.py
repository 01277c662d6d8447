"""What a run needs in memory, checked before any work: the size limit of a fiber is the machine's.

The estimate counts the arrays that grow with the mesh: the integrator's history and matrix
(band storage ``n x (nrow + 1)``, or the ``O(n)`` storage of PCG and the multigrid levels), the
mesh constants and the per-sarcomere result tables, plus what a run's bookkeeping was measured
to add per node (recorded samples, pandas and pyarrow copies while the result is assembled and
written) and the interpreter with its libraries. Calibrated on measured peaks
(benchmarks/scale.py, fixed-end wild type): 0.64 GB at hexagonal 127 x 1000 (163k nodes),
2.86 GB at 1000 x 1000 (1.1 M nodes), where it gives 0.84 and 3.8 GB: an upper bound for large
fibers, the ones the check is for (below ~20k nodes the compiled code dominates: 290-460 MB).
"""

from __future__ import annotations

import math
import os

from fiber.errors import ParameterError
from fiber.mesh import Lattice
from fiber.model.params import Params
from fiber.numerics.linalg import choose

_F8 = 8
BASE_BYTES = 300 * 2 ** 20  # the interpreter with numba, numpy, pandas and pyarrow loaded


def lattice_size(params: Params) -> tuple[int, int]:
    """(rows, candidate pairs) of the cross-section, without building it: exact for the planar
    sheet, the full-hexagon counts (ring of 2 sqrt(3R) perimeter myofibrils) for a bundle."""
    R = params.n_myofibrils
    if params.geometry == "hexagonal":
        perimeter = math.ceil(2 * math.sqrt(3 * R))
        return R + perimeter, 3 * R + 3 * perimeter
    return R + 2, R + 1


def estimate_bytes(params: Params, integrator: str = "default", linear_solver: str = "auto",
                   lattice: Lattice | None = None) -> int:
    """Peak bytes of one run of ``params`` (integrator ``default`` or ``paper``)."""
    nrow, pairs = (lattice.nrow, lattice.n_pairs) if lattice is not None else lattice_size(params)
    R, N = params.n_myofibrils, params.n_sarcomeres
    n = nrow * (N + 1)
    n_links = pairs * (N - 1)
    solver = "banded" if integrator == "paper" else choose(linear_solver, nrow)
    matrix = n * (nrow + 1) if solver == "banded" else n * 8 + n_links
    if solver == "mg":  # the levels: at most 1.5 n nodes of 7 words, links of 5 words
        matrix += int(1.5 * 7 * n) + int(1.5 * 5 * n_links) + 49 * (N + 1)
    state = 12 * n + 8 * R * N          # history, predictor, residual, velocity; CE lengths
    mesh = 3 * nrow * N + 5 * n_links   # p, lambda, linear rest length; links
    tables = 12 * R * N                 # per-sarcomere snapshots and the result's tables
    bookkeeping = 300 * n               # measured: ~2.4 kB per node beyond the arrays above
    return _F8 * (matrix + state + mesh + tables + bookkeeping) + BASE_BYTES


def available_bytes() -> int:
    """Physical memory of this machine."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not on every platform
        return 2 ** 62


def check_fits(params: Params, integrator: str = "default", linear_solver: str = "auto",
               lattice: Lattice | None = None) -> None:
    """Raise :class:`ParameterError` naming the mesh size if the run cannot fit in memory."""
    need = estimate_bytes(params, integrator, linear_solver, lattice)
    have = available_bytes()
    if need > have:
        hint = (" (the paper integrator needs the full band; use the default integrator)"
                if integrator == "paper" else "")
        raise ParameterError(
            f"n_myofibrils = {params.n_myofibrils}, n_sarcomeres = {params.n_sarcomeres} "
            f"({params.geometry}): the run needs about {need / 2**30:.1f} GiB, this machine has "
            f"{have / 2**30:.1f} GiB{hint}; choose a smaller mesh")
