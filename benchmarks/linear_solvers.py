"""The linear solves of a Newton iteration on real matrices of a run, per size and method.

    python benchmarks/linear_solvers.py dump hexagonal:61x200 planar:100x1000 --dir DIR
    python benchmarks/linear_solvers.py dump hexagonal:1000x1000 --stretched --dir DIR
    python benchmarks/linear_solvers.py bench DIR/*.npz [--methods pcg mg superlu pyamg]

``dump`` runs the default fixed-end protocol (wild type, seed 1) with the ``mg`` solve and
stores the Newton matrix ``A/h + K`` and residual of the state at the end of the passive
stretch and 0.01, 0.1 and 1 s into the activation, in the sparse storage of
:mod:`fiber.numerics.linalg.sparse` (``ab``, ``lk``, ``la``, ``lb``, ``nrow``, ``rhs``). ``bench``
solves each to the integrator's default relative residual 1e-6 and prints one JSON line per
(matrix, method): iterations, setup and solve seconds (best of ``--reps``), the method's
memory (MB: its arrays, or the factor / hierarchy of a library reference) and the achieved
relative residual. Times are CPU seconds of this process (the machine may be shared).
Methods:

- ``pcg``: :func:`fiber.numerics.linalg.cg.cg` with the row-block (tridiagonal) preconditioner,
  :class:`fiber.numerics.linalg.sparse.RowBlocks`;
- ``mg``: the same CG with the V-cycle across the rows,
  :class:`fiber.numerics.linalg.multigrid.Hierarchy` (``mg2``: two smoothing sweeps; ``mgw9``: damping 0.9);
- ``superlu``: scipy's sparse LU (COLAMD), a direct solve, up to ``--direct-max`` unknowns;
- ``pyamg``: pyamg smoothed aggregation as CG preconditioner (if pyamg is importable; it is
  not a dependency: run with a Python that has it), up to ``--amg-max`` unknowns.

Measured (CPU s per solve, best of 2, on a shared 2-core machine; setup included in mg's;
``its`` CG iterations; MB the method's own arrays; ``*`` a stretched state, see
:func:`dump_stretched`)::

    matrix (unknowns)          pcg its/s/MB    mg its/s/MB      SuperLU fact/solve s, MB  pyamg its, setup/solve s
    hex 61x200 passive (17k)    79 0.019  0.8   13 0.0075  3.7    0.20 / 0.008,   48      11, 0.74 / 0.34
    hex 61x200 active 1 s       21 0.0045       7 0.0041          0.20 / 0.008            44, 1.2 / 2.0
    planar 100x1000 passive    780 1.24   4.7   16 0.081  18.9    0.41 / 0.023,  107       9, 2.2 / 0.74
      (102k)   active 1 s       60 0.072        9 0.043           0.39 / 0.022            65, 1.8 / 4.4
    hex 127x1000 passive       202 0.65   7.5   13 0.13   36.2    5.6 / 0.11,    831      12, 4.5 / 1.3
      (163k)   active 1 s       60 0.26         9 0.084           5.2 / 0.11              74, 4.2 / 7.6
    hex 1000x1000* passive     634 31.9   51     10 0.61  255      -                        -
      (1.1M)   active 0.1 s     62 3.76         8 0.61

Also tried, not kept: two smoothing sweeps (mg2: 1-3 fewer iterations, 20-40 % slower),
damping 0.6 / 0.9 (same or worse), coarsest band of 4 or 24 rows (same or worse), an
additive fine level (the row solve plus the coarse correction, no fine residual: 1.5-2x the
iterations for about the same time). SuperLU's solve alone is faster than a V-cycle-CG on
the planar sheet but its factor costs 5 s and 0.8 GB at 163k unknowns of the bundle and
grows faster than n; pyamg's smoothed aggregation needs 44-74 iterations during activation
(point smoothers cannot handle the stiff rows).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # records.py, beside this script
import numpy as np  # noqa: E402
from records import add_record_option, write_record  # noqa: E402


def _wild_type_mesh(case: str):
    """``geometry:RxN`` -> (geometry, R, N, lattice, mesh, initial state) of a wild-type fiber
    at 2.2 um (seed streams fixed), the mesh both dumps start from."""
    import fiber
    from fiber.mesh import build, lattice_of

    geometry, size = case.split(":")
    R, N = (int(v) for v in size.split("x"))
    p = fiber.Params(geometry=geometry, n_myofibrils=R, n_sarcomeres=N)
    lat = lattice_of(p)
    mask = fiber.Desmin().mask_for(lat.pair_distance, N, 200.0, np.random.default_rng(0))
    mesh, init = build(p, mask, 2.2, np.random.default_rng(1), lat)
    return geometry, R, N, lat, mesh, init


def dump(case: str, out: Path, solver: str = "mg") -> list[Path]:
    import fiber
    from fiber.model.protocols import phases
    from fiber.numerics.kernels import activation, assemble_implicit
    from fiber.numerics.solvers import make_integrator

    geometry, R, N, lat, mesh, init = _wild_type_mesh(case)
    n = mesh.nrow * (N + 1)
    plan = phases(fiber.FixedEnd(), N, float(init.sl.mean()))
    s = make_integrator("default", mesh, linear_solver=solver)
    x = init.x.T.ravel().copy()
    lce = np.tile(init.sl, lat.n_myofibrils)
    grips = init.grips.copy()
    t = 0.0
    files = []

    def save(tag, t_act):
        ab, lk, res = np.zeros((n, 2)), np.zeros(mesh.links.a.size), np.zeros(n)
        h = s.h
        pa = 0.0 if t_act is None else activation(s.t + h - t_act, mesh.p0, mesh.tau_act)
        g = s.grips_at(s.t)
        assemble_implicit(s.x.copy(), s.x.copy(), g, g, s.lce.copy(), s.lce.copy(), h, pa,
                          s.capacity, mesh, res, ab, lk, True, np.zeros(s.lce.size))
        f = out / f"{geometry}{R}x{N}_{tag}.npz"
        np.savez(f, ab=ab, lk=lk, la=mesh.links.a, lb=mesh.links.b, k=mesh.links.k,
                 nrow=mesh.nrow, rhs=res, h=h)
        files.append(f)
        print(f, "n", n, "h", h, file=sys.stderr, flush=True)

    for phase in plan:
        t_act = t if phase.stimulation == "start" else None
        s.start_phase(t, x, lce, grips, phase.grip_velocity_um_per_s, t_act)
        if phase.stimulation == "start":
            for tt in (0.01, 0.1, 1.0):
                s.advance_past(t + tt)
                save(f"active{tt}", t_act)
            break
        s.advance_to(t + phase.duration_s)
        save("passive_end", None)
        t, x, lce, grips = s.t, s.x, s.lce, s.grips_at(s.t)
    return files


def dump_stretched(case: str, out: Path, sl_um: float = 3.0,
                   stagger_um: float = 0.05) -> list[Path]:
    """Without a run: the mesh's initial state stretched affinely to mean SL ``sl_um`` (the
    passive end's length, each node offset by a random ``stagger_um``), passive (h = 0.05 s) and 0.1 s into activation
    (h = 0.01 s, CE lengths 10 nm short of their sarcomeres), the residual of a random
    history (all wavelengths, so harder than a run's). For sizes where running to
    the real states costs too long; ``*_stretched*`` in the file name."""
    from fiber.numerics.kernels import activation, assemble_implicit

    geometry, R, N, lat, mesh, init = _wild_type_mesh(case)
    n = mesh.nrow * (N + 1)
    scale = sl_um / float(init.sl.mean())
    # desmin is stiff only when stretched laterally: give the nodes a random stagger
    x = init.x.T.ravel() * scale + stagger_um * np.random.default_rng(3).normal(size=n)
    grips = init.grips * scale
    lengths = np.diff(x.reshape(N + 1, mesh.nrow), axis=0).T  # (nrow, N)
    myo = np.flatnonzero(mesh.ce_row >= 0)
    lce = lengths[myo[np.argsort(mesh.ce_row[myo])]].ravel()  # CE order: myofibril, element
    files = []
    for tag, h, pa, short in (("stretched_passive", 0.05, 0.0, 0.0),
                              ("stretched_active0.1", 0.01, activation(0.1, mesh.p0, mesh.tau_act),
                               0.01)):
        ab, lk, res = np.zeros((n, 2)), np.zeros(mesh.links.a.size), np.zeros(n)
        lc = lce - short
        x_hist = x - 1e-4 * np.random.default_rng(2).normal(size=n)  # a broadband residual
        assemble_implicit(x, x_hist, grips, grips, lc.copy(), lc.copy(), h, pa, np.ones(lc.size),
                          mesh, res, ab, lk, True, np.zeros(lc.size))
        f = out / f"{geometry}{R}x{N}_{tag}.npz"
        np.savez(f, ab=ab, lk=lk, la=mesh.links.a, lb=mesh.links.b, k=mesh.links.k,
                 nrow=mesh.nrow, rhs=res, h=h)
        files.append(f)
        print(f, "n", n, "h", h, file=sys.stderr, flush=True)
    return files


def _csr(z):
    import scipy.sparse as sp
    ab, lk, la, lb, nrow = z["ab"], z["lk"], z["la"], z["lb"], int(z["nrow"])
    n = ab.shape[0]
    i = np.arange(n - nrow)
    up = sp.coo_matrix((np.concatenate([ab[:-nrow, 1], lk]),
                        (np.concatenate([i, la]), np.concatenate([i + nrow, lb]))), shape=(n, n))
    return (sp.diags(ab[:, 0]) + up + up.T).tocsr()


def _best(fn, reps):
    best, out = np.inf, None
    for _ in range(reps):
        t = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t)
    return best, out


def bench(path: Path, methods, reps: int, direct_max: int, amg_max: int) -> list[dict]:
    """Solve one dumped matrix by every method; print and return one row per method."""
    from fiber.numerics.linalg import cg, multigrid, sparse

    rows: list[dict] = []
    z = np.load(path)
    ab, lk, la, lb, nrow, b = z["ab"], z["lk"], z["la"], z["lb"], int(z["nrow"]), z["rhs"]
    n = ab.shape[0]
    bn = np.linalg.norm(b)
    M = None
    base = dict(matrix=path.stem, unknowns=n, nrow=nrow, links=int(la.size))

    def resid(x):
        y = np.zeros(n)
        sparse.matvec(ab, lk, la, lb, nrow, x, y)
        return float(np.linalg.norm(y - b) / bn)

    # each method's closures are timed within its own iteration, so binding the loop's
    # variables late is what is wanted (ruff B023 below)
    for m in methods:
        row = dict(base, method=m)
        work = np.zeros((4, n))
        if m == "pcg":
            blocks = sparse.row_blocks(n)

            def run():
                x = b.copy()
                return x, cg.cg(ab, lk, la, lb, nrow, x, work, 1e-6, 5000, blocks)[0]  # noqa: B023
            run()
            t_setup, _ = _best(lambda: sparse.factor_rows(ab, nrow, blocks.d, blocks.sub), reps)  # noqa: B023
            t_all, (x, it) = _best(run, reps)
            row.update(iterations=it, setup_s=t_setup, solve_s=t_all - t_setup,
                       memory_mb=(work.nbytes + blocks.d.nbytes + blocks.sub.nbytes) / 2**20)
        elif m.startswith("mg"):
            opts = dict(mg=dict(), mg2=dict(sweeps=2), mgw9=dict(omega=0.9), mgw6=dict(omega=0.6),
                        mgc4=dict(coarsest_rows=4), mgc24=dict(coarsest_rows=24))[m]
            t_build, H = _best(lambda: multigrid.build(nrow, n // nrow, la, lb, z["k"], **opts), 1)  # noqa: B023

            def run():
                x = b.copy()
                return x, cg.cg(ab, lk, la, lb, nrow, x, work, 1e-6, 5000, H)[0]  # noqa: B023
            run()
            t_setup, _ = _best(lambda: multigrid.setup(ab, lk, H), reps)  # noqa: B023
            t_all, (x, it) = _best(run, reps)
            mem = work.nbytes + sum(a.nbytes for a in H)
            row.update(iterations=it, setup_s=t_setup, solve_s=t_all - t_setup, build_s=t_build,
                       levels=[int(v) for v in H.nrows], memory_mb=mem / 2**20)
        elif m == "superlu":
            if n > direct_max:
                continue
            import scipy.sparse.linalg as spla
            M = _csr(z) if M is None else M
            t_setup, lu = _best(lambda: spla.splu(M.tocsc()), 1)  # noqa: B023
            t_solve, x = _best(lambda: lu.solve(b), reps)  # noqa: B023
            row.update(iterations=0, setup_s=t_setup, solve_s=t_solve,
                       memory_mb=(lu.L.nnz + lu.U.nnz) * 12 / 2**20)
        elif m == "pyamg":
            if n > amg_max:
                continue
            try:
                import pyamg
            except ImportError:
                continue
            M = _csr(z) if M is None else M
            t_setup, ml = _best(lambda: pyamg.smoothed_aggregation_solver(M), 1)  # noqa: B023
            its = []

            def run():
                its.clear()  # noqa: B023
                return ml.solve(b, tol=1e-6, accel="cg", maxiter=1000, residuals=its)  # noqa: B023
            t_solve, x = _best(run, reps)
            mem = sum(lv.A.nnz * 12 + (lv.P.nnz * 12 if hasattr(lv, "P") else 0)
                      for lv in ml.levels)
            row.update(iterations=len(its) - 1, setup_s=t_setup, solve_s=t_solve,
                       memory_mb=mem / 2**20)
        else:
            raise SystemExit(f"unknown method {m}")
        row["relative_residual"] = resid(x)
        for k in ("setup_s", "solve_s", "build_s"):
            if k in row:
                row[k] = round(row[k], 5)
        row["memory_mb"] = round(row["memory_mb"], 2)
        print(json.dumps(row), flush=True)
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("cases", nargs="+", help="geometry:MYOFIBRILSxSARCOMERES")
    d.add_argument("--dir", default="matrices")
    d.add_argument("--solver", default="mg")
    d.add_argument("--stretched", action="store_true",
                   help="no run: the initial state stretched to 3 um (see dump_stretched)")
    bn = sub.add_parser("bench")
    bn.add_argument("files", nargs="+")
    bn.add_argument("--methods", nargs="+", default=["pcg", "mg", "mg2", "superlu", "pyamg"])
    bn.add_argument("--reps", type=int, default=3)
    bn.add_argument("--direct-max", type=int, default=200_000)
    bn.add_argument("--amg-max", type=int, default=2_000_000)
    add_record_option(bn)
    args = ap.parse_args()
    if args.cmd == "dump":
        out = Path(args.dir)
        out.mkdir(parents=True, exist_ok=True)
        for c in args.cases:
            dump_stretched(c, out) if args.stretched else dump(c, out, args.solver)
    else:
        rows = [row for f in args.files
                for row in bench(Path(f), args.methods, args.reps, args.direct_max, args.amg_max)]
        if args.record:
            write_record("linear_solvers", args, rows)


if __name__ == "__main__":
    main()
