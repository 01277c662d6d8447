"""The banded Cholesky factor and solve of one Newton matrix: the paper sheet's fixed-bandwidth
loops against the general ones, on the same matrix.

    python benchmarks/banded.py [--mesh 10x200] [--repeats 2000]

Builds the wild-type fiber (seed 1) in equilibrium at 3.4 um, assembles the default
integrator's Newton matrix ``A/h + K`` with the CEs fully active (h = 70 us, a step inside a
pop), and times :func:`fiber.numerics.linalg.banded.cholesky` (which takes the fixed-bandwidth copy for
the paper's 12-row sheet) against the general column loop (``_full_columns`` with the
bandwidth as a run-time value) and LAPACK's ``dpbtrf`` through scipy, each on a fresh copy of
the matrix, median of ``--repeats`` calls on one core. Prints one JSON line per method with
microseconds per factor and the largest difference from the general loop's factor.

Measured here (10 x 200, bandwidth 12, 2,412 unknowns, the other core idle): general 180 us,
cholesky 85 us, dpbtrf 84 us (its copy of the matrix included). Since each column is scaled by
the reciprocal of its pivot (one division per column, the factor keeping 1 / L[j, j] in place of
the diagonal; N-7), the factor is bit-identical to the general loop's and to
dpbtrf's, which scales the same way; before, with a division per band entry, cholesky took
109 us and dpbtrf's factor differed from it by ~2e-13. dpbtrf is not used: the loop is as fast,
and the compiled Newton loop would need a binding to scipy's Cython LAPACK to call it.

The solve (forward and back substitution with that factor, on a random right-hand side) is timed
the same way against its general loops (the same split, the bandwidth a run-time value): 44-48 us
against 61-65 us (four runs), bit-identical.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
import numpy as np  # noqa: E402
from numba import njit  # noqa: E402
from records import add_record_option, write_record  # noqa: E402
from scipy.linalg import lapack  # noqa: E402

import fiber  # noqa: E402
from fiber.mesh import build, lattice_of  # noqa: E402
from fiber.numerics.kernels import assemble_implicit  # noqa: E402
from fiber.numerics.linalg.banded import (  # noqa: E402
    _backward,
    _forward,
    _full_columns,
    _last_backward,
    _last_columns,
    _last_forward,
    cholesky,
    solve,
)


def newton_matrix(rows: int, sarcomeres: int) -> np.ndarray:
    params = fiber.Params(n_myofibrils=rows, n_sarcomeres=sarcomeres)
    lattice = lattice_of(params)
    fiber_rng, desmin_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(1).spawn(2))
    mask = fiber.Desmin().mask_for(lattice.pair_distance, sarcomeres, params.placement_sd_links,
                                   desmin_rng, params.placement_columns)
    mesh, init = build(params, mask, 3.4, fiber_rng, lattice)
    x = init.x.T.ravel().copy()
    n_ce = int((mesh.ce_row >= 0).sum()) * mesh.n_elem
    lce = np.tile(init.sl, rows)[:n_ce].copy()
    ab = np.zeros((x.size, mesh.nrow + 1))
    res, dlce = np.zeros(x.size), np.zeros(n_ce)
    assemble_implicit(x, x, init.grips, init.grips, lce.copy(), lce, 7e-5, mesh.p0, np.ones(n_ce),
                      mesh, res, ab, np.zeros(0), False, dlce)
    return ab


@njit
def _general(ab):
    """cholesky() with the bandwidth a run-time value throughout: the general loop."""
    n, bw = ab.shape[0], ab.shape[1] - 1
    full = max(0, n - bw)
    if _full_columns(ab, full, bw) < 0:
        _last_columns(ab, full)


@njit
def _general_solve(ab, b):
    """solve() with the bandwidth a run-time value throughout: the general loops."""
    n, bw = ab.shape[0], ab.shape[1] - 1
    full = max(0, n - bw)
    _forward(ab, b, full, bw)
    _last_forward(ab, b, full)
    _last_backward(ab, b, full)
    _backward(ab, b, full, bw)


def _dpbtrf(ab):
    lapack.dpbtrf(ab.T, lower=1)  # ab.T in Fortran order is LAPACK's lower band storage


def _time(fn, ab0, repeats: int) -> float:
    work = ab0.copy()
    fn(work)
    times = []
    for _ in range(repeats):
        work[:] = ab0
        t0 = time.perf_counter()
        fn(work)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="10x200", help="myofibrils x sarcomeres")
    ap.add_argument("--repeats", type=int, default=2000)
    add_record_option(ap)
    args = ap.parse_args()
    timings = []
    rows, sarcomeres = (int(v) for v in args.mesh.split("x"))
    ab0 = newton_matrix(rows, sarcomeres)
    reference = ab0.copy()
    _general(reference)
    for name, fn in (("general", _general), ("cholesky", cholesky), ("dpbtrf", _dpbtrf)):
        out = ab0.copy()
        if name == "dpbtrf":
            factor, info = lapack.dpbtrf(ab0.T, lower=1)
            out = factor.T.copy()
            out[:, 0] = 1.0 / out[:, 0]  # ours keeps 1 / L[j, j] in place of the diagonal
        else:
            fn(out)
        timings.append(dict(method=name, mesh=args.mesh, unknowns=ab0.shape[0],
                         bandwidth=ab0.shape[1] - 1, us=round(_time(fn, ab0, args.repeats), 1),
                         max_diff=float(np.abs(out - reference).max())))
        print(json.dumps(timings[-1]))
    rhs = np.random.default_rng(1).normal(size=ab0.shape[0])
    expected = rhs.copy()
    _general_solve(reference, expected)
    for name, fn in (("solve (general)", _general_solve), ("solve", solve)):
        out = rhs.copy()
        fn(reference, out)
        timings.append(dict(method=name, mesh=args.mesh, unknowns=ab0.shape[0],
                         bandwidth=ab0.shape[1] - 1,
                         us=round(_time(lambda b, fn=fn: fn(reference, b), rhs, args.repeats), 1),
                         max_diff=float(np.abs(out - expected).max())))
        print(json.dumps(timings[-1]))
    if args.record:
        write_record("banded", args, timings)


if __name__ == "__main__":
    main()
